"""The native tension-distribution solver: exact, compiled, batched over poses.

:func:`solve_native` runs the batch kernel
(:func:`wrenchset.distribution.native_kernel.solve_block`, which documents the
problem and the method) over P poses: one call, all cores (chunks of poses
handed to numba's number of threads by :func:`wrenchset.parallel.run_chunks`,
the compiled kernel releasing the GIL, with per-chunk work buffers).
:class:`PoseSolver` (:mod:`wrenchset.distribution.native_pose`) solves one
pose per call with a few microseconds of overhead, for planning code.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..bounds import model_limits, validity_factor
from ..cables.base import CableState
from ..cables.parabolic import state_from
from ..exceptions import DistributionError
from ..parallel import chunk_size, run_chunks
from ..poses import Poses, as_poses, real_array
from ..robot import Robot
from ..statics import external_wrench
from .native_kernel import BAD_POSE, BAD_WRENCH, LANES, NativeStatus, reason_of, solve_block
from .native_pose import NATIVE_OBJECTIVES, PoseSolver, objective_code, robot_arrays, tolerances
from .validation import check_redundant, min_norm_reference, min_norm_weights

__all__ = ["LANES", "NATIVE_OBJECTIVES", "SPECIALIZE_BATCH", "NativeSolution", "NativeStatus", "PoseSolver",
           "solve_native"]

#: From this many poses a batch runs, by default, the kernel compiled for the robot's m as well as
#: its n: on the shipped 8-cable robot it saves about 0.1 us per pose on two cores
#: (``benchmarks/bench_distribution.py`` times both), so that above this size a call gains more than
#: the 0.03 s of loading that kernel from numba's cache.
SPECIALIZE_BATCH = 500_000


@dataclass(frozen=True, eq=False)
class NativeSolution:
    """Tension distributions of the native solver at P poses.

    Attributes
    ----------
    objective : str
    chord_force : ndarray (P, m)
        [N] t_i; NaN where the pose is not optimal.
    tau_x : ndarray (P, m)
        [N] horizontal cable forces, t_i cos(beta_0,i) (the paper's tau_x).
    status : ndarray (P,) int8
        :class:`NativeStatus` codes.
    code : ndarray (P,) int8
        For INFEASIBLE_BOUNDS the :class:`~wrenchset.bounds.BoundCode` of the
        cable; for SINGULAR and SOLVER_ERROR the sub-case (see
        :class:`NativeStatus`); else 0.
    cable : ndarray (P,) int16
        The cable with empty bounds (INFEASIBLE_BOUNDS), else -1.
    active : ndarray (P, m) int8
        -1 / 0 / +1: the cable's force is at its lower bound / strictly
        inside / at its upper bound (the active set of the optimum).
    iterations : ndarray (P,) int16
        Active-set steps.
    residual : ndarray (P,)
        |W_u t + f_cab - f_e|_inf over the largest term of the balance.
    length, cos_beta, sin_beta : ndarray (P, m) or None
        Chord length L [m], cos and sin of beta_0, when asked for.
    state : CableState or None
        The parabolic cables at the optimum (tau_z, end and maximal
        tensions, arc length, validity ratio, sag), when asked for; NaN
        where the pose is not optimal.
    unstrained_length : ndarray (P, m) or None
        [m] With ``state``: the unstrained length of each elastic cable that
        has that arc length (NaN without EA).
    """

    objective: str
    chord_force: np.ndarray
    tau_x: np.ndarray
    status: np.ndarray
    code: np.ndarray
    cable: np.ndarray
    active: np.ndarray
    iterations: np.ndarray
    residual: np.ndarray
    length: np.ndarray | None = None
    cos_beta: np.ndarray | None = None
    sin_beta: np.ndarray | None = None
    state: CableState | None = None
    unstrained_length: np.ndarray | None = None

    @property
    def optimal(self) -> np.ndarray:
        """(P,) True where the distribution was found."""
        return self.status == NativeStatus.OPTIMAL

    def reason(self, p: int) -> str:
        """Why pose ``p`` has no distribution ("" when it has one)."""
        return reason_of(int(self.status[p]), int(self.code[p]), int(self.cable[p]))

    def reasons(self) -> np.ndarray:
        """(P,) object: :meth:`reason` of every pose, built once per distinct outcome."""
        out = np.full(self.status.shape[0], "", dtype=object)
        bad = np.flatnonzero(self.status != NativeStatus.OPTIMAL)
        if bad.size:
            keys = np.stack([self.status[bad], self.code[bad], self.cable[bad]], axis=1).astype(np.int64)
            distinct, which = np.unique(keys, axis=0, return_inverse=True)
            texts = np.array([reason_of(*map(int, key)) for key in distinct], dtype=object)
            out[bad] = texts[which.ravel()]
        return out


def _size_tokens(robot: Robot, specialize: bool) -> tuple[tuple[int, ...], ...]:
    """Tuples whose lengths the kernel compiles in as m and n (an empty one leaves the size to run
    time), and the lanes, read at run time.

    n is always compiled in: it is 3 or 6, so that this costs at most two
    compilations for every robot.
    """
    return ((0,) * robot.m if specialize else (), (0,) * robot.n, ())


def solve_native(robot: Robot, poses: Poses, external: np.ndarray | None = None, *, objective: str = "min-norm",
                 weights=None, reference=None, validity: bool | float = False, geometry: bool = False,
                 states: bool = False, specialize: bool | None = None, block: int | None = None) -> NativeSolution:
    """Exact tension distributions at a batch of poses (Eq 22 with bounds).

    Parameters
    ----------
    robot
        A robot with m >= n cables.
    poses
        P poses (:class:`~wrenchset.poses.Poses`, or anything
        :func:`~wrenchset.poses.as_poses` accepts).
    external : array_like (P, n) or (n,), optional
        [N, N m] the wrench f_e at O_B (:func:`wrenchset.statics.external_wrench`);
        default the gravity of the platform with the minimal payload.
    objective : {"min-norm", "min-sum"}
        sum_i w_i (tau_x,i - ref_i)^2, or sum_i tau_x,i.
    weights : float or array_like (m,), optional
        w_i > 0 of min-norm (default 1).
    reference : array_like (m,) or (P, m), optional
        [N] ref_i of min-norm, on tau_x; default (or NaN) the middle of each
        cable's bounds on tau_x (its lower bound where tension.max is
        infinite).
    validity : bool or float
        Also impose Eq 13, tau_x >= k rho g L (``True``: k = 1; a number: k).
    geometry : bool
        Also return the chord lengths and the cos and sin of beta_0 (P, m).
    states : bool
        Also return the cable states at the optimum and the unstrained
        lengths, computed in the same pass over the poses.
    specialize : bool, optional
        Run a kernel compiled for this robot's number of cables m as well as
        its DOF n (which is always compiled in), so that every loop over
        cables has a fixed trip count: faster, with the same results to the
        bit (``benchmarks/bench_distribution.py`` times both).  Each new m is
        compiled once, and then loaded from numba's disk cache in about
        0.03 s.  Default: on for batches of at least :data:`SPECIALIZE_BATCH`
        poses.
    block : int, optional
        Poses per work item handed to a thread (default: eight items per
        thread, but none smaller than 256 or larger than 16,384 poses).

    Returns
    -------
    NativeSolution
        Per pose, never raising for a bad pose: chord forces, tau_x, status,
        active bounds, iterations and residual.  A pose or external wrench
        with a non-finite value gets status ``INVALID``; a pose is
        ``OPTIMAL`` (or ``SAG_LIMIT``) only with finite forces (and states)
        whose relative residual is at most ``tol.residual_accept``, else
        ``SOLVER_ERROR`` (code 3), all checked in the kernel.

    Raises
    ------
    DistributionError
        Fewer cables than DOF, an objective this solver does not handle, or
        an argument of the wrong shape or with bad values.
    """
    check_redundant(robot)
    code = objective_code(objective)
    poses = as_poses(poses)
    P, m, n = len(poses), robot.m, robot.n
    fe = external_wrench(robot, poses) if external is None else real_array(external, "external", DistributionError)
    if fe.shape == (n,):
        fe = np.broadcast_to(fe, (P, n))
    if fe.shape != (P, n):
        raise DistributionError(f"external: expected shape ({P}, {n}) or ({n},), got {fe.shape}")
    # one reduction each for the usual case; rows only when some value is not finite
    all_valid = bool(np.isfinite(poses.position).all() and np.isfinite(poses.rpy).all() and np.isfinite(fe).all())
    if not all_valid:  # the kernel computes the others; these get their status after it
        finite_pose, finite_fe = poses.finite, np.isfinite(fe).all(axis=1)
        fe = np.where((finite_pose & finite_fe)[:, None], fe, 0.0)
    if block is not None and (isinstance(block, bool) or not isinstance(block, (int, np.integer)) or block < 1):
        raise DistributionError(f"block: expected a whole number of poses >= 1, got {block!r}")
    geo = (P, m) if geometry else (0, m)
    state = np.empty((9, P if states else 0, m))
    slack = np.empty((P, m) if states else (0, m))
    # with states, the chord forces and tau_x are written once, as rows of the state
    t_out, tau_out = (state[8], state[0]) if states else (np.empty((P, m)), np.empty((P, m)))
    out = NativeSolution(objective, t_out, tau_out, np.empty(P, dtype=np.int8), np.empty(P, dtype=np.int8),
                         np.empty(P, dtype=np.int16), np.empty((P, m), dtype=np.int8), np.empty(P, dtype=np.int16),
                         np.empty(P), np.empty(geo), np.empty(geo), np.empty(geo))
    position, rpy, fe = (np.ascontiguousarray(x) for x in (poses.position, poses.rpy, fe))
    cables = (*robot_arrays(robot), np.ascontiguousarray(robot.axial_stiffness, dtype=float))
    rows, weight_of = np.array(robot.wrench_rows, dtype=np.int64), min_norm_weights(robot, weights)
    k = model_limits(robot, validity_factor(validity))
    specialize = P >= SPECIALIZE_BATCH if specialize is None else bool(specialize)
    ref, tols = min_norm_reference(robot, reference, P), tolerances()
    sizes, com = _size_tokens(robot, specialize), np.zeros(3)
    outputs = (out.chord_force, out.tau_x, out.status, out.code, out.cable, out.active, out.iterations, out.residual)
    extras = (out.length, out.cos_beta, out.sin_beta, state, slack)

    def solve_span(first: int, last: int) -> None:
        solve_block(first, last, position, rpy, fe, 0.0, com, cables, k, rows, code, weight_of, ref, tols, None,
                    outputs, extras, sizes)

    run_chunks(solve_span, P, chunk_size(P) if block is None else int(block))
    if not all_valid:
        _invalid(out, state, slack, finite_pose, finite_fe)
    return NativeSolution(objective, out.chord_force, out.tau_x, out.status, out.code, out.cable, out.active,
                          out.iterations, out.residual, *((out.length, out.cos_beta, out.sin_beta) if geometry else
                                                         (None, None, None)),
                          state_from(state) if states else None, slack if states else None)


def _invalid(out: NativeSolution, state: np.ndarray, slack: np.ndarray, finite_pose: np.ndarray,
             finite_fe: np.ndarray) -> None:
    """Status ``INVALID`` (code 1: the pose, 2: its wrench) and NaN values where the pose or its
    external wrench (P,) bool is not finite (the kernel ran them on a zero wrench).
    """
    failed = [(~finite_pose, NativeStatus.INVALID, BAD_POSE),
              (finite_pose & ~finite_fe, NativeStatus.INVALID, BAD_WRENCH)]
    for rows, status, code in failed:
        if not rows.any():
            continue
        out.status[rows], out.code[rows], out.cable[rows], out.residual[rows] = status, code, -1, np.nan
        out.chord_force[rows] = out.tau_x[rows] = np.nan
        out.active[rows] = 0
        if state.shape[1]:
            state[:, rows] = np.nan
            slack[rows] = np.nan
