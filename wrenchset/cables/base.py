"""The interface every cable model implements, and the results they share."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from .. import status as codes
from .._json import finite_or_none
from ..status import NON_FINITE_POSE, NON_FINITE_WRENCH, PoseStatus, labels_of

if TYPE_CHECKING:  # pragma: no cover
    from ..poses import Poses
    from ..robot import Robot

__all__ = ["CableState", "CableModel", "StaticsResult", "StaticsStatus", "finish_statics"]


class StaticsStatus(PoseStatus):
    """Outcome of the statics of one pose."""

    OK = codes.OK
    #: some tau_x < 0: a cable would have to push.
    SLACK = codes.SLACK
    #: the wrench matrix is singular at this pose.
    SINGULAR = codes.SINGULAR
    #: the catenary Newton iteration did not reach its tolerance.
    NOT_CONVERGED = codes.NOT_CONVERGED
    #: the pose or its external wrench has a non-finite value, or the solution is not finite or
    #: does not satisfy the equations to the accepted tolerance (see the reason).
    INVALID = codes.INVALID

#: the reasons of the statuses, as :attr:`StaticsResult.reason` gives them.
SINGULAR_REASON = "the wrench matrix is singular at this pose"
SLACK_REASON = "cable {}: it would have to push, or carry no force while it has weight (slack)"
SLACK_AT_ZERO = "the catenary solution has a cable at zero horizontal force (slack)"
NOT_CONVERGED_REASON = "Newton's method stopped at a relative residual of {:.3g}, above tol.newton_accept = {:g}"
UNSOUND_REASON = ("the solution is not finite or does not satisfy the equations (relative residual {:.3g}, "
                  "accepted up to {:g})")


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

    def take(self, index) -> CableState:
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
    reason : ndarray (P,) of object
        Why a pose is not ``ok`` ("" where it is).

    A pose is ``ok`` only with finite cable values whose residual is at
    most ``tol.residual_accept`` (linear models) or ``tol.newton_accept``
    (catenaries).  A pose that is not ``ok`` has NaN cable values and
    residual, except a ``slack`` pose of the linear models, which keeps the
    exact solution of Eq 26 that shows which cable would push, and a
    ``not-converged`` pose, which keeps the residual Newton stopped at.
    """

    model: str
    poses: Poses
    external_wrench: np.ndarray
    status: np.ndarray
    cables: CableState
    residual: np.ndarray
    iterations: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    reason: np.ndarray = None  # type: ignore[assignment]  # no reasons given: __post_init__ fills in ""

    def __post_init__(self) -> None:
        if self.reason is None:
            object.__setattr__(self, "reason", np.full(self.status.shape[0], "", dtype=object))

    @property
    def ok(self) -> np.ndarray:
        """(P,) True where the statics has a taut solution."""
        return self.status == StaticsStatus.OK

    def status_labels(self) -> list[str]:
        """The status of each pose as text (``ok``, ``slack``, ...)."""
        return labels_of(StaticsStatus, self.status).tolist()

    def to_records(self) -> list[dict[str, Any]]:
        """One JSON-ready mapping per pose (SI units; NaN and inf become None)."""
        c = self.cables
        # Nested lists per field, built once: no numpy scalar handled per value.
        fields = {k: finite_or_none(np.asarray(getattr(c, k), dtype=float)) for k in RECORD_FIELDS}
        residual = finite_or_none(np.asarray(self.residual, dtype=float))
        positions, rpys = self.poses.position.tolist(), self.poses.rpy.tolist()
        records = []
        for p, label in enumerate(self.status_labels()):
            rows = zip(*(fields[k][p] for k in RECORD_FIELDS), strict=True)
            record = {"position": positions[p], "rpy": rpys[p], "status": label}
            if label != "ok":
                record["reason"] = str(self.reason[p])
            record["residual"] = residual[p]
            record["cables"] = [dict(zip(RECORD_FIELDS, row, strict=True)) for row in rows]
            records.append(record)
        return records


#: the per-cable fields of :meth:`StaticsResult.to_records`, in order.
RECORD_FIELDS = ("tau_x", "tau_z", "tension_a", "tension_b", "tension_max", "length", "validity_ratio")


def finish_statics(model: str, poses: Poses, external_wrench: np.ndarray, status: np.ndarray, cables: CableState,
                   residual: np.ndarray, iterations: np.ndarray, accept: float, keep_slack: bool) -> StaticsResult:
    """The :class:`StaticsResult` of a model's raw solution, checked the same way for every model.

    ``ok`` stays only where every cable value is finite and the residual is
    at most ``accept``; a pose or external wrench with a non-finite value,
    or an ``ok`` pose that fails that check, becomes ``invalid``.  Every
    pose that is not ``ok`` gets NaN cable values and residual (``slack``
    poses keep theirs when ``keep_slack``: the linear models' exact
    solution; ``not-converged`` poses keep the residual Newton stopped at)
    and its reason.  ``status``, the arrays of ``cables`` and
    ``residual`` are changed in place.
    """
    P = status.shape[0]
    reason = np.full(P, "", dtype=object)
    values = (cables.tau_x, cables.tau_z, cables.tension_a, cables.tension_b, cables.tension_max, cables.length)
    with np.errstate(invalid="ignore"):
        finite = np.logical_and.reduce([np.isfinite(v).all(axis=1) for v in values])
        unsound = (status == StaticsStatus.OK) & ~(finite & (residual <= accept))
    for p in np.flatnonzero(unsound):
        reason[p] = UNSOUND_REASON.format(residual[p], accept)
    status[unsound] = StaticsStatus.INVALID
    finite_pose = poses.finite
    bad_wrench = finite_pose & ~np.isfinite(external_wrench).all(axis=1)
    status[~finite_pose | bad_wrench] = StaticsStatus.INVALID
    reason[~finite_pose] = NON_FINITE_POSE
    reason[bad_wrench] = NON_FINITE_WRENCH
    reason[status == StaticsStatus.SINGULAR] = SINGULAR_REASON
    for p in np.flatnonzero(status == StaticsStatus.SLACK):
        force = cables.chord_force[p] if keep_slack else cables.tau_x[p]
        weak = np.flatnonzero(~(force > 0.0))
        reason[p] = SLACK_REASON.format(int(weak[0])) if keep_slack and weak.size else SLACK_AT_ZERO
    for p in np.flatnonzero(status == StaticsStatus.NOT_CONVERGED):
        reason[p] = NOT_CONVERGED_REASON.format(residual[p], accept)
    failed = status != StaticsStatus.OK
    if keep_slack:
        failed &= status != StaticsStatus.SLACK
    if failed.any():
        for key in cables.__dataclass_fields__:
            getattr(cables, key)[failed] = np.nan
        residual[failed & (status != StaticsStatus.NOT_CONVERGED)] = np.nan
    return StaticsResult(model, poses, external_wrench, status, cables, residual, iterations, reason)


class CableModel(ABC):
    """A model of a heavy cable between an anchor and the platform.

    A model computes the statics of robots with as many cables as degrees of
    freedom (:meth:`square_statics`).  Models are stateless; get one with
    :func:`wrenchset.cables.get_model`.
    """

    #: the name used on the command line and in results.
    name: ClassVar[str]
    #: poses :func:`wrenchset.solve_statics` gives the model at a time, or None for all at once (a
    #: model whose kernel writes only its result; a chunk would only add the copy into the whole)
    batch_chunk: ClassVar[int | None] = None

    @abstractmethod
    def square_statics(self, robot: Robot, poses: Poses, external_wrench: np.ndarray) -> StaticsResult:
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
