"""The interface every cable model implements, and the results they share."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from ..status import PoseStatus

if TYPE_CHECKING:  # pragma: no cover
    from ..poses import Poses
    from ..robot import Robot

__all__ = ["CableState", "CableModel", "StaticsResult", "StaticsStatus"]


class StaticsStatus(PoseStatus):
    """Outcome of the statics of one pose."""

    OK = 0
    #: some tau_x < 0: a cable would have to push.
    SLACK = 1
    #: the wrench matrix is singular at this pose.
    SINGULAR = 2
    #: the catenary Newton iteration did not reach its tolerance.
    NOT_CONVERGED = 3



@dataclass(frozen=True, eq=False)
class CableState:
    """Forces and lengths of m cables at P poses; every array is (P, m).

    Attributes
    ----------
    tau_x, tau_z : ndarray
        [N] horizontal and vertical components, in the cable plane frame, of
        the force the platform applies to the cable at B_i.
    tension_a, tension_b : ndarray
        [N] tension at the anchor A_i and at the attachment B_i.
    tension_max : ndarray
        [N] the larger of the two: the maximal tension along the cable.
    length : ndarray
        [m] cable length: the chord (massless), the arc length (parabolic,
        inextensible catenary) or the unstrained length (elastic catenary).
    validity_ratio : ndarray
        tau_x / (rho g L), Eq 13: the parabolic model holds where it is >= 1.
    sag : ndarray
        [m] mid-span sag of the parabolic profile, Eq 11 (negative: below the
        chord); NaN for models that do not define it.
    chord_force : ndarray
        [N] the parabolic model's chord force t = tau_x / cos(beta_0) (the
        tension for massless cables); NaN for the catenary models.
    """

    tau_x: np.ndarray
    tau_z: np.ndarray
    tension_a: np.ndarray
    tension_b: np.ndarray
    tension_max: np.ndarray
    length: np.ndarray
    validity_ratio: np.ndarray
    sag: np.ndarray
    chord_force: np.ndarray

    def take(self, index) -> "CableState":
        """The same fields restricted to some poses."""
        return CableState(**{k: getattr(self, k)[index] for k in self.__dataclass_fields__})


@dataclass(frozen=True, eq=False)
class StaticsResult:
    """Statics of a robot with as many cables as DOF, at P poses.

    Attributes
    ----------
    model : str
        Name of the cable model.
    poses : Poses
    external_wrench : ndarray (P, n)
        [N, N m] the wrench f_e applied to the platform at O_B.
    status : ndarray (P,) of int8
        :class:`StaticsStatus` codes.
    cables : CableState
    residual : ndarray (P,)
        Relative residual of the solution.  Linear models: the equilibrium
        residual |W_x tau_x + f_cab - f_e|_inf (Eq 22) over the largest term
        of the balance.  Catenary models: the largest of the endpoint errors
        |B_x - span| / L, |B_z - rise| / L (Eqs 1-2 or docs/conventions.md) and the
        equilibrium error |W_1 tau_x + W_3 tau_z - f_e|_inf (Eq 7) over the
        pose's force scale.  NaN for a singular pose.
    iterations : ndarray (P,) of int
        Newton iterations (zero for the linear models).
    """

    model: str
    poses: "Poses"
    external_wrench: np.ndarray
    status: np.ndarray
    cables: CableState
    residual: np.ndarray
    iterations: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))

    @property
    def ok(self) -> np.ndarray:
        """(P,) True where the statics has a taut solution."""
        return self.status == StaticsStatus.OK

    def status_labels(self) -> list[str]:
        """The status of each pose as text (``ok``, ``slack``, ...)."""
        names = [s.label for s in StaticsStatus]
        return [names[s] for s in self.status.tolist()]

    def to_records(self) -> list[dict[str, Any]]:
        """One JSON-ready mapping per pose (SI units; NaN and inf become None)."""
        c = self.cables
        # Nested lists per field, built once: no numpy scalar handled per value.
        fields = {k: _plain(getattr(c, k)) for k in RECORD_FIELDS}
        residual = _plain(self.residual)
        positions, rpys = self.poses.position.tolist(), self.poses.rpy.tolist()
        records = []
        for p, label in enumerate(self.status_labels()):
            rows = zip(*(fields[k][p] for k in RECORD_FIELDS))
            records.append({
                "position": positions[p],
                "rpy": rpys[p],
                "status": label,
                "residual": residual[p],
                "cables": [dict(zip(RECORD_FIELDS, row)) for row in rows],
            })
        return records


#: the per-cable fields of :meth:`StaticsResult.to_records`, in order.
RECORD_FIELDS = ("tau_x", "tau_z", "tension_a", "tension_b", "tension_max", "length", "validity_ratio")


def _plain(a: np.ndarray) -> list:
    """``a.tolist()`` with None where a value is NaN or infinite."""
    a = np.asarray(a, dtype=float)
    return np.where(np.isfinite(a), a, None).tolist()


class CableModel(ABC):
    """A model of a heavy cable between an anchor and the platform.

    A model computes the statics of robots with as many cables as degrees of
    freedom (:meth:`square_statics`).  Models are stateless; get one with
    :func:`wrenchset.cables.get_model`.
    """

    #: the name used on the command line and in results.
    name: ClassVar[str]

    @abstractmethod
    def square_statics(self, robot: "Robot", poses: "Poses", external_wrench: np.ndarray) -> StaticsResult:
        """Statics of an m = n robot at every pose.

        Parameters
        ----------
        robot
            A robot with ``robot.m == robot.n``.
        poses
            P poses.
        external_wrench
            (P, n) wrench applied to the platform at O_B [N, N m].
        """

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name!r}>"
