"""The planning API: a tension solver built once, called at every trajectory point."""

from __future__ import annotations

import numpy as np

from ..bounds import BoundCode, sag_factor, tension_bounds
from ..exceptions import DistributionError
from ..geometry import chord_geometry
from ..poses import as_poses
from ..robot import Robot
from ..statics import require_in_plane
from ..tolerances import tol
from .backends import POSE_BACKENDS, get_backend
from .backends.per_pose import UNBALANCED
from .objectives import check_objective
from .problem import distribution_problem, objective_terms
from .solution import AT_SAG_LIMIT, OUTSIDE_AWS, DistributionResult, DistributionStatus, sag_limited

__all__ = ["TensionSolver"]

_OPTIMAL, _INFEASIBLE, _SOLVER_ERROR = (int(s) for s in (DistributionStatus.OPTIMAL, DistributionStatus.INFEASIBLE,
                                                         DistributionStatus.SOLVER_ERROR))


class TensionSolver:
    """Tension distributions of one robot and objective, one pose per call.

    Everything that does not change from pose to pose is prepared here: the
    compiled native kernel with its buffers (W_x, f_cab and the bounds are
    then built inside the compiled call); or, for ``cvxpy`` and
    ``qpsolvers``, the robot's arrays, the objective's constants, the buffers
    of one pose's program (:class:`~wrenchset.distribution.pose_data.PoseData`)
    and the solver's matrices or the DPP cvxpy problem.  A :meth:`solve` then
    builds the pose's W_u, f_e - f_cab, bounds and program in one compiled
    call, writes them into the solver's matrices in place and calls the
    solver: it costs about what the solver costs (``benchmarks/bench_planning.py``).
    It gives the program of :func:`~wrenchset.distribution.distribute` with
    the same solver, so the same solutions to the solver's tolerance.

    Parameters
    ----------
    robot
        A robot with at least as many cables as DOF.
    objective : {"min-norm", "min-sum", "min-max"}
        (``min-max`` needs ``cvxpy`` or ``qpsolvers:SOLVER``.)
    solver : str
        ``"native"`` (default), ``"cvxpy[:SOLVER]"`` or ``"qpsolvers:SOLVER"``.
    validity : bool or float
        Impose Eq 13, tau_x >= k rho g L (True: k = 1).
    weights, reference : optional
        min-norm weights (m,) and reference on tau_x (m,) [N].
    payload : float, optional
        [kg] the payload carried from the start (default the robot's minimum).

    Attributes
    ----------
    tau_x, chord_force : ndarray (m,)
        [N] the last solution (NaN unless its status is optimal); these
        buffers are overwritten by the next :meth:`solve`: copy what you keep.
    active : ndarray (m,) int8
        -1 / 0 / +1: at the lower bound, free, at the upper bound.
    status : DistributionStatus
        Of the last :meth:`solve`.
    reason : str
        Why the last pose has no distribution ("" when it has one).
    residual : float
        Relative equilibrium residual of the last solution (NaN unless
        optimal).

    Raises
    ------
    DistributionError
        Unknown objective or solver, a solver that does not handle the
        objective, options of the wrong shape or value, a negative payload.

    Examples
    --------
    See ``docs/distribution.md``.
    """

    def __init__(self, robot: Robot, objective: str = "min-norm", solver: str = "native", *,
                 validity: bool | float = False, weights=None, reference=None, payload: float | None = None):
        check_objective(objective)
        get_backend(solver)  # validates the name and imports the backend
        self.robot = robot
        self.objective = objective
        self.solver = solver
        self._options = {"objective": objective, "weights": weights, "reference": reference, "validity": validity}
        self._payload = _checked_payload(robot.payload_min if payload is None else payload)
        name, _, option = solver.partition(":")
        self._native = None
        self._message = ""
        self._planar = robot.motion == "planar"
        self._sag_q = sag_factor(robot.max_sag_ratio)
        if name == "native":
            from .backends.native_backend import STATUS_OF_NATIVE, check_native
            from .native_pose import PoseSolver

            check_native(objective, False)
            self._native = PoseSolver(robot, objective, weights=weights, reference=reference, validity=validity,
                                      payload=self._payload)
            self._status_of = [int(s) for s in STATUS_OF_NATIVE]
            self.tau_x = self._native.tau_x
            self.chord_force = self._native.chord_force
            self.active = self._native.active
        else:
            from .backends.per_pose import prepared_solve
            from .pose_data import PoseData

            if name not in POSE_BACKENDS:
                raise DistributionError(f"solver {solver!r} has no one-pose solver for planning")
            wt, ref, k = objective_terms(robot, objective, weights, reference, validity)
            self._backend = POSE_BACKENDS[name](robot, objective, 0, 0, option or None)
            self._backend.last = None
            self._data = PoseData(robot, objective, wt, ref[0], k, self._payload)
            self._solve_program = prepared_solve(self._backend, self._data)
            self._out = np.full((2, robot.m), np.nan)
            self.chord_force = self._out[0]
            self.tau_x = self._out[1]
            self.active = np.zeros(robot.m, dtype=np.int8)
            self._residual = np.nan
        self._status: int = DistributionStatus.OPTIMAL

    @property
    def status(self) -> DistributionStatus:
        """Status of the last :meth:`solve`."""
        return DistributionStatus(self._status)

    @property
    def residual(self) -> float:
        """Relative equilibrium residual of the last :meth:`solve` (NaN unless optimal)."""
        if self._native is not None:
            return float(self._native.info[4])
        return float(self._residual)

    @property
    def reason(self) -> str:
        """Why the last :meth:`solve` found no distribution ("" when it found one)."""
        if self._native is not None:
            from .native_kernel import NativeStatus, reason_of

            info = self._native.info
            if int(info[0]) == NativeStatus.INFEASIBLE:
                return OUTSIDE_AWS
            return reason_of(int(info[0]), int(info[1]), int(info[2]))
        return self._message

    def solve(self, pose, wrench=None, payload: float | None = None) -> int:
        """Distribution at one pose; returns its :class:`DistributionStatus` code.

        Parameters
        ----------
        pose : array_like (3,) or (6,)
            [m, rad] x, y, z and optionally roll, pitch, yaw.  A writable
            float64 ndarray of 6 is the fastest.
        wrench : array_like (6,) or (n,), optional
            [N, N m] wrench applied at O_B besides gravity.
        payload : float, optional
            [kg] change the payload from this call on.

        Raises
        ------
        PoseError, DistributionError
            A pose or a wrench of the wrong size or with a non-finite value,
            a negative payload, a pose of a planar robot off its plane
            (:func:`~wrenchset.statics.require_in_plane`).  A pose without a
            distribution does not raise: it gets its status and
            :attr:`reason`; one with a cable at the sag limit of the model
            gets ``sag-limit``, as in the batch.
        """
        if payload is not None and payload != self._payload:
            self._set_payload(payload)
        if self._planar:
            p = np.asarray(pose, dtype=float).ravel()
            require_in_plane(self.robot, as_poses(p[:3], p[3:6] if p.shape[0] == 6 else None))
        if self._native is not None:
            self._status = self._status_of[self._native.solve(pose, wrench)]  # the kernel tells sag-limit
            return self._status
        data = self._data
        status = data.build(pose, wrench)
        message = ""
        if status == _OPTIMAL:
            status, u, _, message = self._solve_program(self._backend.last)
            if status == _OPTIMAL:
                residual = self._residual = data.finish(u, self._out, self.active)
                if residual <= tol.residual_accept and np.isfinite(self._out).all():
                    self._backend.last = u
                    self._status = _OPTIMAL
                    self._message = ""
                    # some cable at its lower bound (-1 is the byte 0xff of the int8 buffer): a quick test
                    if self._sag_q > 0.0 and b"\xff" in self.active.tobytes():
                        self._check_sag_limit(pose)
                    return self._status
                status, message = _SOLVER_ERROR, UNBALANCED.format(residual)
            elif status == _INFEASIBLE:
                message = OUTSIDE_AWS
        elif status == _INFEASIBLE:
            i = int(np.flatnonzero(data.code)[0])
            message = f"cable {i}: {BoundCode(int(data.code[i])).message}"
        else:
            message = "the wrench matrix is rank-deficient at this pose"
        self._out[:] = np.nan
        self.active[:] = 0
        self._residual = np.nan
        self._status = int(status)
        self._message = message
        return self._status

    def _check_sag_limit(self, pose) -> None:
        """Status ``sag-limit`` when a cable at its lower bound is at the sag limit of the model
        (:func:`~wrenchset.distribution.solution.sag_limited`, as the batch).
        """
        p = np.asarray(pose, dtype=float).ravel()
        geometry = chord_geometry(self.robot, as_poses(p[:3], p[3:6] if p.shape[0] == 6 else None))
        upper = tension_bounds(self.robot, geometry).t_hi
        at = sag_limited(self.robot, geometry.length, upper, self.chord_force[None], self.active[None])[0]
        if at.any():
            self._status = int(DistributionStatus.SAG_LIMIT)
            self._message = AT_SAG_LIMIT.format(int(np.flatnonzero(at)[0]))

    def solve_trajectory(self, poses, wrenches=None, rpy=None, payload=None) -> DistributionResult:
        """Distributions along a trajectory of P poses, in order.

        The per-pose backends start each pose from the previous solution
        (warm start, where the solver takes an initial guess); the native
        solver runs the whole batch in one compiled call.

        Parameters
        ----------
        poses
            P poses (:func:`~wrenchset.poses.as_poses`: positions (P, 3) with
            ``rpy``, or a :class:`~wrenchset.poses.Poses`).
        wrenches : (6,), (n,), (P, 6) or (P, n), optional
            [N, N m] wrenches applied at O_B besides gravity.
        payload : float or (P,), optional
            [kg] default: the solver's current payload.
        """
        mp = self._payload if payload is None else payload
        if self._native is not None:
            from .solve import solve_problem

            problem = distribution_problem(self.robot, poses, rpy, payload=mp, wrench=wrenches, **self._options)
            return solve_problem(problem, self.solver)
        return self._solve_each(poses, rpy, wrenches, mp)

    def _solve_each(self, position, rpy, wrench, payload=None) -> DistributionResult:
        from .backends.per_pose import solve_each_pose
        from .solve import solve_valid

        problem = distribution_problem(self.robot, position, rpy, payload=self._payload if payload is None else payload,
                                       wrench=wrench, **self._options)
        name = self._backend.name
        return solve_valid(problem, lambda sub: solve_each_pose(sub, self._backend, name,
                                                                initvals=self._backend.last), name)

    def _set_payload(self, payload: float) -> None:
        mp = _checked_payload(payload)
        self._payload = mp
        if self._native is not None:
            self._native.set_payload(mp)
        else:
            self._data.set_payload(mp)


def _checked_payload(payload) -> float:
    """[kg] ``payload`` as a float, or a DistributionError unless it is a finite mass >= 0."""
    try:
        mp = float(payload)
    except (TypeError, ValueError):
        mp = np.nan
    if not (np.isfinite(mp) and mp >= 0):
        raise DistributionError(f"payload: expected a mass >= 0 [kg], got {payload!r}")
    return mp
