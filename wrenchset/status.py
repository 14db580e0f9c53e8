"""The outcome codes of wrenchset, defined once, and the enums built from them.

Every per-pose status that a result carries (:class:`~wrenchset.distribution.DistributionStatus`,
:class:`~wrenchset.distribution.native.NativeStatus`, :class:`~wrenchset.cables.StaticsStatus`,
:class:`~wrenchset.aws.MarginStatus`) takes its numbers from the plain integers below, and so
does every compiled kernel that writes a status (numba reads a module's integers when it compiles:
they are constants of the kernel).  One outcome has one number whatever computes it
(``INVALID`` is 4 for the statics, the distribution and the margin), and one number means one
outcome.  The per-cable :class:`~wrenchset.bounds.BoundCode`, why the feasible chord force of a
cable is empty, is a vocabulary of its own (``BOUND_*``).

The enums print as their labels: ``str(DistributionStatus.INFEASIBLE)`` is ``infeasible``, the
text that results and the command line write.
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np

__all__ = ["BOUND_CROSSING", "BOUND_SAG", "BOUND_VALIDITY", "BOUND_WEIGHT", "BOUND_ZERO_CHORD", "EMPTY", "FLAT",
           "INFEASIBLE", "INFEASIBLE_BOUNDS", "INVALID", "NON_FINITE_POSE", "NON_FINITE_WRENCH", "NOT_CONVERGED", "OK",
           "OPTIMAL", "POSE_CODES", "PoseStatus", "SAG_LIMIT", "SINGULAR", "SLACK", "SOLVER_ERROR", "StatusCode",
           "labels_of"]

# --------------------------------------------------------------------------- reasons shared by every result
#: the reason of a pose with a non-finite position or orientation (status INVALID).
NON_FINITE_POSE = "the pose has a non-finite value"
#: the reason of a pose whose external wrench is not finite (status INVALID).
NON_FINITE_WRENCH = "the external wrench has a non-finite value (a payload or wrench too large for float64?)"

# --------------------------------------------------------------------------- per-pose outcomes
#: the pose was solved: a taut statics, an optimal distribution, a margin of a full-dimensional AWS.
OK = 0
#: the distribution's name of :data:`OK`.
OPTIMAL = OK
#: no cable forces within the bounds (and the user's constraints) balance the wrench.
INFEASIBLE = 1
#: the wrench matrix is rank-deficient, or the objective does not determine the forces.
SINGULAR = 2
#: the solver failed (iteration cap, numerical trouble, a solution that is not finite or does not balance).
SOLVER_ERROR = 3
#: the pose or its external wrench has a non-finite value (or, for the statics, an unsound solution).
INVALID = 4
#: a distribution with a cable at the sag limit of the model as its lower bound.
SAG_LIMIT = 5
#: infeasible because some cable has no feasible force at all (the native solver tells it apart).
INFEASIBLE_BOUNDS = 6
#: the statics needs some cable to push (or a heavy cable at zero force).
SLACK = 7
#: the catenary Newton iteration did not reach its tolerance.
NOT_CONVERGED = 8
#: the AWS is empty (some cable has no feasible force): margin -inf.
EMPTY = 9
#: the AWS is flat (rank-deficient W_u): the margin from the exact polytope.
FLAT = 10

#: every per-pose outcome code by its name.
POSE_CODES: dict[str, int] = {
    "OK": OK, "OPTIMAL": OPTIMAL, "INFEASIBLE": INFEASIBLE, "SINGULAR": SINGULAR, "SOLVER_ERROR": SOLVER_ERROR,
    "INVALID": INVALID, "SAG_LIMIT": SAG_LIMIT, "INFEASIBLE_BOUNDS": INFEASIBLE_BOUNDS, "SLACK": SLACK,
    "NOT_CONVERGED": NOT_CONVERGED, "EMPTY": EMPTY, "FLAT": FLAT,
}

# --------------------------------------------------------------------------- per-cable bound codes
# Why the feasible chord force of one cable is empty; OK (0) where it is not.
#: tension.max cannot even carry the cable's own weight at this pose.
BOUND_WEIGHT = 1
#: the force the minimal tension needs exceeds the one the maximal tension allows.
BOUND_CROSSING = 2
#: the validity criterion of Eq 13 asks for more than tension.max allows.
BOUND_VALIDITY = 3
#: the attachment point lies on the anchor (zero chord).
BOUND_ZERO_CHORD = 4
#: the sag limit of the model (``cable.max_sag_ratio``) needs more force than tension.max allows.
BOUND_SAG = 5

# format types that ask for a number: ``f"{status:d}"`` still writes the code
_NUMERIC_FORMATS = frozenset("bcdoxXneEfFgG%")


class StatusCode(IntEnum):
    """An integer code that prints as its label (``str(code)``, ``format(code)``, ``f"{code}"``)."""

    @property
    def label(self) -> str:
        """The code as written in results and on the command line (``not-converged``)."""
        return self.name.lower().replace("_", "-")

    def __str__(self) -> str:
        return self.label

    def __format__(self, spec: str) -> str:
        if spec and spec[-1] in _NUMERIC_FORMATS:
            return int.__format__(int(self), spec)
        return format(self.label, spec)


class PoseStatus(StatusCode):
    """A per-pose outcome stored as a small integer in result arrays; its values are :data:`POSE_CODES`."""


def labels_of(enum: type[StatusCode], codes) -> np.ndarray:
    """The labels of an array of ``enum``'s codes, an array of ``str`` of its shape.

    Raises
    ------
    ValueError
        Some code is not one of ``enum``'s (the first such code is named).
    """
    codes = np.asarray(codes, dtype=np.int64)
    size = max(int(s) for s in enum) + 1
    table = np.array([enum(c).label if c in enum._value2member_map_ else "" for c in range(size)])
    known = table != ""
    if codes.size and not (codes.min() >= 0 and codes.max() < size and known[codes].all()):
        inside = (codes >= 0) & (codes < size)
        bad = codes[~inside] if not inside.all() else codes[~known[codes]]
        raise ValueError(f"{int(bad.flat[0])} is not a {enum.__name__} code")
    return table[codes]
