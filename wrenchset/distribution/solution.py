"""The result of a tension distribution, the same for every backend."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import status as codes
from .._json import finite_or_none
from ..cables.parabolic import parabolic_state
from ..cables.stretch import unstrained_length
from ..statics import equilibrium_residual
from ..status import PoseStatus
from ..tolerances import tol

__all__ = ["DistributionResult", "DistributionStatus", "mark_sag_limit", "sag_limited"]


class DistributionStatus(PoseStatus):
    """Outcome of the distribution at one pose."""

    OPTIMAL = codes.OPTIMAL
    #: no cable forces within the bounds (and the user's constraints) balance the wrench.
    INFEASIBLE = codes.INFEASIBLE
    #: the wrench matrix is rank-deficient, or the objective does not determine the forces.
    SINGULAR = codes.SINGULAR
    #: the solver failed (iteration cap, numerical trouble, a solution that is not finite or does
    #: not balance the platform to ``tol.residual_accept``); see the reason.
    SOLVER_ERROR = codes.SOLVER_ERROR
    #: the pose or its external wrench has a non-finite value: nothing was solved.
    INVALID = codes.INVALID
    #: a distribution was found, but some cable is at the sag limit of the model
    #: (``cable.max_sag_ratio``, :mod:`wrenchset.bounds`) as its lower bound: the forces depend on
    #: where the model is cut off, not on the robot.  The forces are reported; the reason names the cable.
    SAG_LIMIT = codes.SAG_LIMIT



#: the reason of an infeasible pose whose bounds are not empty and that has no user constraints.
OUTSIDE_AWS = "wrench outside the available set"
OUTSIDE_CONSTRAINED = "no cable forces within the bounds and the user constraints balance the wrench"
#: the reason of a pose at the sag limit, formatted with the cable and the ratio.
AT_SAG_LIMIT = ("cable {}: at the sag limit of the parabolic model (cable.max_sag_ratio) as its lower bound: the "
                "forces depend on where the model is cut off; raise tension.min to keep the cables taut")


@dataclass(frozen=True, eq=False)
class DistributionResult:
    """Tension distributions at P poses (every array has the poses first).

    Attributes
    ----------
    objective, solver : str
    status : ndarray (P,) int8
        :class:`DistributionStatus` codes.
    reason : ndarray (P,) object
        Why a pose is not optimal ("" where it is): the cable with empty
        bounds, "wrench outside the available set", ...
    chord_force : ndarray (P, m)
        [N] t = tau_x / cos(beta_0).
    tau_x, tau_z : ndarray (P, m)
        [N] cable force at B_i in the cable plane (Eq 17).
    tension_a, tension_b, tension_max : ndarray (P, m)
        [N] end tensions and maximal tension (Eq 27).
    length : ndarray (P, m)
        [m] parabolic arc length (Section V.D).
    unstrained_length : ndarray (P, m)
        [m] unstrained length with EA (the length to pay out; NaN without EA).
    active : ndarray (P, m) int8
        -1 at the lower bound, +1 at the upper bound, 0 free.
    residual : ndarray (P,)
        Relative equilibrium residual of Eq 22.
    solve_time : ndarray (P,)
        [s] solver time per pose (a batch solve's time shared evenly).
    iterations : ndarray (P,) int
        Solver iterations (-1 where the solver does not say).
    validity_ratio : ndarray (P, m)
        tau_x / (rho g L), Eq 13.
    """

    objective: str
    solver: str
    status: np.ndarray
    reason: np.ndarray
    chord_force: np.ndarray
    tau_x: np.ndarray
    tau_z: np.ndarray
    tension_a: np.ndarray
    tension_b: np.ndarray
    tension_max: np.ndarray
    length: np.ndarray
    unstrained_length: np.ndarray
    active: np.ndarray
    residual: np.ndarray
    solve_time: np.ndarray
    iterations: np.ndarray
    validity_ratio: np.ndarray
    check: Any = field(default=None)

    def __len__(self) -> int:
        return self.status.shape[0]

    @property
    def optimal(self) -> np.ndarray:
        """(P,) True where a distribution was found."""
        return self.status == DistributionStatus.OPTIMAL

    @property
    def has_forces(self) -> np.ndarray:
        """(P,) True where the pose has balancing chord forces within its bounds: ``optimal``, or
        ``sag-limit`` (optimal with a cable at the sag limit of the model, its forces kept).
        """
        return (self.status == DistributionStatus.OPTIMAL) | (self.status == DistributionStatus.SAG_LIMIT)

    @classmethod
    def from_chord_forces(cls, problem, chord_force, status, reason, solve_time, *, solver: str, active=None,
                          residual=None, iterations=None, chords=None) -> DistributionResult:
        """Complete a backend's chord forces (P, m) into a result.

        ``chords`` = (L, cos beta_0, sin beta_0) (P, m) when the backend has
        them (else the problem's geometry is used); ``active`` and
        ``residual`` are derived from the bounds and Eq 22 when not given.
        Non-optimal poses get NaN forces.
        """
        robot = problem.robot
        P = len(problem)
        status = np.asarray(status, dtype=np.int8)
        ok = status == DistributionStatus.OPTIMAL
        t = np.where(ok[:, None], chord_force, np.nan)
        if chords is None:
            g = problem.geometry
            with np.errstate(divide="ignore", invalid="ignore"):
                chords = (g.length, g.cos_beta, g.sin_beta)
        L, c, s = chords
        w = robot.weight_per_length
        state = parabolic_state(t, L, c, s, w)
        if active is None:
            active = _active_bounds(t, problem.bounds)
        active = np.where(ok[:, None], active, 0).astype(np.int8)
        if residual is None:
            residual = np.full(P, np.nan)
            if ok.any():
                residual[ok] = equilibrium_residual(problem.chord_matrix[ok], t[ok], problem.cable_wrench[ok],
                                                    problem.wrench[ok])
        residual = np.where(ok, residual, np.nan)
        l0 = unstrained_length(state.length, state.tau_x, state.tau_z, w, robot.axial_stiffness)
        its = np.full(P, -1, dtype=np.int64) if iterations is None else np.asarray(iterations, dtype=np.int64)
        return cls(problem.objective, solver, status, np.asarray(reason, dtype=object), t, state.tau_x, state.tau_z,
                   state.tension_a, state.tension_b, state.tension_max, state.length, l0, active, residual,
                   np.broadcast_to(np.asarray(solve_time, dtype=float), (P,)).copy(), its, state.validity_ratio)

    @classmethod
    def from_states(cls, problem, state, unstrained, status, reason, solve_time, *, solver: str, active, residual,
                    iterations) -> DistributionResult:
        """A result from cable states computed by the backend (:class:`~wrenchset.cables.base.CableState`
        (P, m), NaN where the pose is not optimal) and the unstrained lengths (P, m).
        """
        P = len(problem)
        return cls(problem.objective, solver, np.asarray(status, dtype=np.int8), np.asarray(reason, dtype=object),
                   state.chord_force, state.tau_x, state.tau_z, state.tension_a, state.tension_b, state.tension_max,
                   state.length, unstrained, np.asarray(active, dtype=np.int8), residual,
                   np.full(P, float(solve_time)), np.asarray(iterations, dtype=np.int64), state.validity_ratio)

    def expanded(self, rows: np.ndarray, reason: np.ndarray) -> DistributionResult:
        """The result of the poses ``rows`` (P,) bool spread over all P poses: the others get
        status ``invalid``, their ``reason`` (P,), NaN values and no active bound.
        """
        P = rows.shape[0]
        fields = {}
        for key in self.__dataclass_fields__:
            value = getattr(self, key)
            if isinstance(value, np.ndarray) and value.ndim >= 1 and value.shape[0] == len(self):
                fill = {"f": np.nan, "O": ""}.get(value.dtype.kind, -1 if key == "iterations" else 0)
                full = np.full((P,) + value.shape[1:], fill, dtype=value.dtype)
                full[rows] = value
                value = full
            fields[key] = value
        fields["status"][~rows] = DistributionStatus.INVALID
        fields["reason"][~rows] = reason[~rows]
        fields["solve_time"][~rows] = 0.0
        return DistributionResult(**fields)

    def with_check(self, check) -> DistributionResult:
        """The same result carrying an a-posteriori model check."""
        fields = {k: getattr(self, k) for k in self.__dataclass_fields__}
        fields["check"] = check
        return DistributionResult(**fields)

    def to_records(self) -> list[dict[str, Any]]:
        """One JSON-ready mapping per pose (NaN becomes None)."""
        out = []
        for p in range(len(self)):
            rec: dict[str, Any] = {"status": DistributionStatus(int(self.status[p])).label}
            if self.status[p] != DistributionStatus.OPTIMAL:
                rec["reason"] = str(self.reason[p])
            for key in ("tau_x", "tau_z", "tension_max", "length", "unstrained_length"):
                rec[key] = finite_or_none(getattr(self, key)[p])
            rec["active"] = self.active[p].tolist()
            rec["residual"] = finite_or_none(self.residual[p])
            rec["solve_time"] = float(self.solve_time[p])
            if self.check is not None:
                rec["check"] = self.check.record(p)
            out.append(rec)
        return out


def sag_limited(robot, length: np.ndarray, upper: np.ndarray, chord_force: np.ndarray,
                active: np.ndarray) -> np.ndarray:
    """(P, m) bool: the cables at their lower bound (``active`` -1) whose chord force (P, m) [N]
    is the sag limit of the model, t = rho g L / (8 max_sag_ratio), for chords of ``length``
    (P, m) [m], to the tolerance of the reported active set (``tol.distribution_active`` of the
    upper bound ``upper`` (P, m) [N]).
    """
    from ..bounds import sag_factor

    w = robot.weight_per_length
    limit = sag_factor(robot.max_sag_ratio) * w * length
    slack = tol.distribution_active * np.maximum(np.abs(np.where(np.isfinite(upper), upper, 1.0)), 1.0)
    with np.errstate(invalid="ignore"):
        return (active == -1) & (w > 0) & (limit > 0) & (chord_force <= limit + slack)


def mark_sag_limit(problem, result: DistributionResult) -> DistributionResult:
    """``result`` with status ``sag-limit`` where an optimal pose has a cable at its lower bound
    and that bound is the sag limit of the model (t = rho g L / (8 max_sag_ratio), the robot
    file's ``cable.max_sag_ratio``): the distribution then depends on where the model is cut off.

    The forces stay as they are; the reason names the first such cable.
    """
    from ..bounds import sag_factor

    robot = problem.robot
    w = robot.weight_per_length
    candidates = result.optimal & (result.active[:, w > 0] == -1).any(axis=1)
    rows = np.flatnonzero(candidates) if sag_factor(robot.max_sag_ratio) > 0 else np.zeros(0, dtype=int)
    if rows.size == 0:
        return result
    # the problem's own geometry and bounds, which the solve computed already
    at = sag_limited(robot, problem.geometry.length[rows], problem.bounds.t_hi[rows], result.chord_force[rows],
                     result.active[rows])
    hit = at.any(axis=1)
    if not hit.any():
        return result
    status, reason = result.status.copy(), result.reason.copy()
    for p, row in zip(rows[hit], at[hit], strict=True):
        i = int(np.flatnonzero(row)[0])
        status[p] = DistributionStatus.SAG_LIMIT
        reason[p] = AT_SAG_LIMIT.format(i)
    fields = {k: getattr(result, k) for k in result.__dataclass_fields__}
    fields.update(status=status, reason=reason)
    return type(result)(**fields)


def _active_bounds(t: np.ndarray, bounds) -> np.ndarray:
    """-1 / +1 where t is within ``tol.distribution_active`` (relative) of a bound."""
    scale = np.maximum(np.abs(bounds.t_hi), 1.0)
    with np.errstate(invalid="ignore"):
        lower = t - bounds.t_lo <= tol.distribution_active * scale
        upper = bounds.t_hi - t <= tol.distribution_active * scale
    return np.where(lower, -1, np.where(upper, 1, 0)).astype(np.int8)
