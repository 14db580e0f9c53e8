"""The planning API: a tension solver built once, called at every trajectory point."""

from __future__ import annotations

import numpy as np

from ..exceptions import DistributionError
from ..robot import Robot
from .backends import POSE_BACKENDS, get_backend
from .objectives import check_objective
from .problem import distribution_problem
from .solution import DistributionResult, DistributionStatus

__all__ = ["TensionSolver"]


class TensionSolver:
    """Tension distributions of one robot and objective, one pose per call.

    Everything that does not change from pose to pose is prepared here: the
    compiled native kernel with its buffers (W_x, f_cab and the bounds are
    then built inside the compiled call), or the DPP cvxpy problem, or the
    qpsolvers backend.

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
        self._payload = robot.payload_min if payload is None else float(payload)
        name, _, option = solver.partition(":")
        self._native = None
        if name == "native":
            from .backends.native_backend import STATUS_OF_NATIVE, check_native
            from .native import PoseSolver

            check_native(objective, False)
            self._native = PoseSolver(robot, objective, weights=weights, reference=reference, validity=validity,
                                      payload=self._payload)
            self._status_of = [int(s) for s in STATUS_OF_NATIVE]
            self.tau_x = self._native.tau_x
            self.chord_force = self._native.chord_force
            self.active = self._native.active
        else:
            if name not in POSE_BACKENDS:
                raise DistributionError(f"solver {solver!r} has no one-pose solver for planning")
            self._backend = POSE_BACKENDS[name](robot, objective, 0, 0, option or None)
            self._backend.last = None
            self.tau_x = np.full(robot.m, np.nan)
            self.chord_force = np.full(robot.m, np.nan)
            self.active = np.zeros(robot.m, dtype=np.int8)
        self._status = DistributionStatus.OPTIMAL

    @property
    def status(self) -> DistributionStatus:
        """Status of the last :meth:`solve`."""
        return DistributionStatus(self._status)

    def solve(self, pose, wrench=None, payload: float | None = None) -> int:
        """Distribution at one pose; returns its :class:`DistributionStatus` code.

        Parameters
        ----------
        pose : array_like (3,) or (6,)
            [m, rad] x, y, z and optionally roll, pitch, yaw.  A float64
            ndarray of 6 is the fastest.
        wrench : array_like (6,) or (n,), optional
            [N, N m] wrench applied at O_B besides gravity.
        payload : float, optional
            [kg] change the payload from this call on.
        """
        if payload is not None and payload != self._payload:
            self._set_payload(payload)
        if self._native is not None:
            self._status = self._status_of[self._native.solve(pose, wrench)]
            return self._status
        p = np.asarray(pose, dtype=float).ravel()
        if p.shape not in ((3,), (6,)):
            raise DistributionError(f"pose: expected 3 or 6 numbers (x, y, z [, roll, pitch, yaw]), got {pose!r}")
        result = self._solve_each(p[None, :3], p[None, 3:] if p.shape == (6,) else None, wrench)
        self.tau_x[:] = result.tau_x[0]
        self.chord_force[:] = result.chord_force[0]
        self.active[:] = result.active[0]
        self._status = int(result.status[0])
        return self._status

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
            from . import solve_problem

            problem = distribution_problem(self.robot, poses, rpy, payload=mp, wrench=wrenches, **self._options)
            return solve_problem(problem, self.solver)
        return self._solve_each(poses, rpy, wrenches, mp)

    def _solve_each(self, position, rpy, wrench, payload=None) -> DistributionResult:
        from .backends.per_pose import solve_each_pose

        problem = distribution_problem(self.robot, position, rpy, payload=self._payload if payload is None else payload,
                                       wrench=wrench, **self._options)
        return solve_each_pose(problem, self._backend, self._backend.name, initvals=self._backend.last)

    def _set_payload(self, payload: float) -> None:
        mp = float(payload)
        if not (np.isfinite(mp) and mp >= 0):
            raise DistributionError(f"payload: expected a mass >= 0 [kg], got {payload!r}")
        self._payload = mp
        if self._native is not None:
            self._native.set_payload(mp)
