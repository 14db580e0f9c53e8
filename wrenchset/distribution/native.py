"""The native tension-distribution solver: exact, compiled, batched over poses.

For a robot with m >= n cables, at each pose, it finds the chord forces t
(tau_x = t cos(beta_0), Eq 17) that balance the platform, Eq 22 in the chord
basis,

    W_u t = f_e - f_cab,        W_u = W_x diag(cos beta_0),

within the bounds ``t_lo <= t <= t_hi`` that the tension limits give
(:func:`wrenchset.bounds.chord_force_bounds`), and minimise

* ``min-norm``: sum_i w_i (tau_x,i - ref_i)^2 = sum_i w_i (c_i t_i - ref_i)^2,
  with c_i = cos(beta_0,i).  Written in t, the Hessian is diag(w c^2) and
  the gradient 2 w c (c t - ref): no division by c, so a vertical cable
  (c = 0, where tau_x = 0 whatever t) enters with zero curvature and the
  equilibrium fixes its t.  ``ref`` defaults to the middle of the bounds of
  tau_x (the lower bound where the upper one is infinite);
* ``min-sum``: sum_i tau_x,i = sum_i c_i t_i (an LP).

W_u, f_cab and the bounds are computed inside the compiled kernel from the
robot arrays (:func:`wrenchset.pose_core.pose_chords`,
:func:`wrenchset.pose_core.columns_into`, :func:`wrenchset.bounds.cable_bounds_into`,
:func:`wrenchset.pose_core.balance_residual`),
so that nothing of size (P, n, m) is ever stored.  The optimisation itself is
in :mod:`wrenchset.distribution._kernels`: a null-space reduction to m - n
unknowns (for a group of poses at once), then the dual active-set method of Goldfarb and Idnani (QP) or a
feasibility projection followed by a primal simplex pass (LP).  The result is
the optimum that the KKT conditions define (to rounding) or the verdict
"infeasible"; a degenerate pose gets the status ``singular``.

Entry points
------------
:func:`solve_native`
    A batch of poses: one call, all cores (chunks of poses handed to
    numba's number of threads by :func:`wrenchset.parallel.run_chunks`, the
    compiled :func:`_solve_block` releasing the GIL, with per-chunk work
    arrays).
:class:`PoseSolver`
    One pose per call with a few microseconds of overhead, for planning code.
"""

from __future__ import annotations

from dataclasses import dataclass
import numpy as np

from .._jit import bound_call, njit

from ..bounds import BoundCode, cable_bounds_into, model_limits
from ..cables.base import CableState
from ..cables.parabolic import state_from, store_state
from ..exceptions import DistributionError
from ..parallel import chunk_size, run_chunks
from ..poses import Poses, as_poses, real_array
from ..robot import Robot
from ..status import NON_FINITE_POSE, NON_FINITE_WRENCH, PoseStatus
from ..pose_core import balance_residual, columns_into, pose_chords
from ..statics import external_wrench
from ..tolerances import tol
from . import _kernels as K
from .solution import AT_SAG_LIMIT, unstrained_one

__all__ = ["NATIVE_OBJECTIVES", "SPECIALIZE_BATCH", "NativeStatus", "NativeSolution", "PoseSolver", "solve_native"]

#: Objectives of the native solver and their kernel codes.
NATIVE_OBJECTIVES: dict[str, int] = {"min-norm": 0, "min-sum": 1}

_MIN_NORM = 0

#: From this many poses a batch runs, by default, the kernel compiled for the robot's m as well as
#: its n: on the shipped 8-cable robot it saved 0.06 to 0.1 us per pose on two cores (2.85 to 2.91
#: against 2.25 to 2.47 million poses/s, side by side, in three runs), so that above this size a
#: call gains more than the 0.03 s of loading that kernel from numba's cache.
SPECIALIZE_BATCH = 500_000

#: Poses whose eliminations run together in the batch kernel, the innermost index of its group arrays
#: (on the shipped 8-cable robot 64 was the fastest of 16, 32, 64, 128 and 256: see docs/distribution.md).
LANES = 64


class NativeStatus(PoseStatus):
    """Outcome of the native solver at one pose."""

    OPTIMAL = K.OPTIMAL
    #: a cable has no feasible force (``code`` is its :class:`~wrenchset.bounds.BoundCode`).
    INFEASIBLE_BOUNDS = K.INFEASIBLE_BOUNDS
    #: every cable has feasible forces but no combination of them balances the wrench.
    INFEASIBLE = K.INFEASIBLE
    #: W_u is rank-deficient (code 1), or min-norm does not determine the forces of
    #: vertical cables whose columns are dependent (code 2).
    SINGULAR = K.SINGULAR
    #: iteration cap reached (code 1), an unbounded LP direction (code 2), or a solution that is
    #: not finite or does not balance the platform to ``tol.residual_accept`` (code 3).
    SOLVER_ERROR = K.SOLVER_ERROR
    #: the pose (code 1) or its external wrench (code 2) has a non-finite value.
    INVALID = K.INVALID
    #: a distribution, with a cable (``cable``) at its lower bound where that bound is the sag
    #: limit of the model (:mod:`wrenchset.bounds`): the forces are written, as at an optimum.
    SAG_LIMIT = K.SAG_LIMIT

    @property
    def label(self) -> str:
        return "infeasible" if self.name.startswith("INFEASIBLE") else self.name.lower().replace("_", "-")


_ZERO_CHORD = int(BoundCode.ZERO_CHORD)
_BAD_INPUT = -1
_RANK_DEFICIENT = 1
_UNDETERMINED_VERTICAL = 2
_ITERATION_CAP = 1
_UNBOUNDED = 2
_UNSOUND = 3
_BAD_POSE = 1
_BAD_WRENCH = 2


# --------------------------------------------------------------------------- kernel
@njit(inline="always")
def _work_arrays(m, n, lanes):
    """The work arrays of the pose solve for m cables and n DOF (d = m - n), whose eliminations run
    ``lanes`` poses at a time (:func:`~wrenchset.distribution._kernels.null_space`).

    Of one pose: R3 (3, 3), arm, chord (m, 3), W (n, m), rhs (n,), L, c, s,
    lo, hi, h, g (m,), Z (m, d), t0 (m,), G (d, d), a (d,), J, Rg (d, d),
    y (d,), t (m,), dv, z, r (d,), u (d + 1,), active (d + 1,) int64,
    in_set (2 m,) int8, pos, ang (3,).  Of a group of poses, one per lane:
    U (n, m, L), b (n, L), perm (m, L) int64,
    X (n, d + 1, L), ratio, big, factor (L,), pivot (L,) int64, mask (m, L)
    for the elimination; W_l (n, m, L), rhs_l, fe_l (n, L), t_l (m, L) and
    lane (2, L) for the residuals (:func:`wrenchset.pose_core.balance_residual`);
    bounds_l (5, m, L): lo, hi, cos, sin and length, with cable_l (3, m, L)
    (rho g, tension_min and tension_max repeated over the lanes) and
    bcode_l (m, L) int8 for the bounds of the group
    (:func:`wrenchset.bounds.cable_bounds_into` on them as arrays of m L
    cables).

    Allocated each on its own with the sizes given, so that where m and n
    are compile-time constants the compiler sees every shape.  The group's
    arrays are zeroed: a lane that holds no pose computes on zeros or on an
    earlier pose's data (NaN included), and what it computes is never read.
    """
    d = m - n
    pose = (np.empty((3, 3)), np.empty((m, 3)), np.empty((m, 3)), np.empty((n, m)), np.empty(n), np.empty(m),
            np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.empty((m, d)),
            np.empty(m), np.empty((d, d)), np.empty(d), np.empty((d, d)), np.empty((d, d)), np.empty(d), np.empty(m),
            np.empty(d), np.empty(d), np.empty(d), np.empty(d + 1), np.empty(d + 1, dtype=np.int64),
            np.zeros(2 * m, dtype=np.int8), np.empty(3), np.empty(3))
    group = (np.zeros((n, m, lanes)), np.zeros((n, lanes)), np.zeros((m, lanes), dtype=np.int64),
             np.zeros((n, d + 1, lanes)), np.zeros(lanes), np.zeros(lanes), np.zeros(lanes),
             np.zeros(lanes, dtype=np.int64), np.zeros((m, lanes)), np.zeros((n, m, lanes)), np.zeros((n, lanes)),
             np.zeros((n, lanes)), np.zeros((m, lanes)), np.zeros((2, lanes)), np.zeros((5, m, lanes)),
             np.zeros((3, m, lanes)), np.zeros((m, lanes), dtype=np.int8))
    return pose, group


@njit(inline="always")
def _take(buf, start, size):
    return buf[start:start + size], start + size


# The per-pose front end inlined here, where the kernel compiled for the robot's m and n sees the sizes
# of its loops (as a call it would not): 12 % of the batch's CPU time on the shipped 8-cable robot.
_pose_chords, _columns_into = njit(pose_chords, inline="always"), njit(columns_into, inline="always")
_residual = balance_residual


@njit
def _fail(p, st, cd, cb, it, status, code, cable, iterations, residual, t_out, tau_out, active_out, state,
          slack) -> None:
    """Record a pose without a distribution: its status, NaN forces and states, no active bound."""
    status[p] = st
    code[p] = cd
    cable[p] = cb
    iterations[p] = it
    residual[p] = np.nan
    for i in range(t_out.shape[1]):
        t_out[p, i] = np.nan
        tau_out[p, i] = np.nan
        active_out[p, i] = 0
    if state.shape[1] > 0:
        for i in range(t_out.shape[1]):
            slack[p, i] = np.nan
            for f in range(state.shape[0]):
                state[f, p, i] = np.nan


@njit(nogil=True)
def _solve_block(first, last, position, rpy, fe, weight, com, cables, limits, rows, objective, weights, ref, tols,
                 work, outputs, extras, sizes):
    """Distributions at poses ``first`` to ``last - 1``, written into the (P, ...) outputs.

    ``limits`` = (k, q): the lower limits of the model on the chord forces
    (:func:`wrenchset.bounds.model_limits`).

    ``cables`` = (anchors, attachments, rho g, tension_min, tension_max, EA),
    ``tols`` = (feasibility, pivot, singular, iteration cap, accepted residual), ``outputs`` =
    (t, tau_x, status, code, cable, active, iterations, residual) and
    ``extras`` = (length, cos_beta, sin_beta, state, slack): grouped so that
    the call has few enough arguments to be inlined (a call of more than 30
    arguments goes through a tuple, which numba cannot inline).

    ``fe`` (P, n) is the external wrench at O_B; ``weight`` [N] >= 0 adds the
    gravity of platform and payload, ``[0, 0, -weight]`` at ``Q com``, to it.
    ``ref`` (1 or P, m) is the min-norm reference of tau_x, NaN for the middle
    of the bounds.  ``work`` is the tuple of :func:`_work_arrays`, or None
    to allocate it here.  The chord lengths, cos and sin of beta_0 are also
    written to ``length``,
    ``cos_beta`` and ``sin_beta`` when these have P rows, and the cable
    states at the optimum to ``state`` (9, P, m; the fields of
    :func:`wrenchset.cables.parabolic.store_state`) and the unstrained
    lengths for the axial stiffnesses ``ea`` (m,) [N] to ``slack`` (P, m)
    when these have P columns / rows (NaN where EA is not finite).

    ``sizes`` = (m_token, n_token, lane_token): each a tuple of m (n, lanes)
    zeros, whose length numba compiles in as a constant, or empty, and the
    size is read from the arrays (the batch reads the lanes at run time: the
    compiler vectorises loops of unknown trip count, and unrolls fixed ones).
    With m and n, every loop over cables and DOF has a fixed trip count (see
    :func:`solve_native`'s ``specialize``); the work arrays, allocated here
    with those sizes, have shapes the compiler sees.

    The poses go in groups of as many as the work arrays have lanes
    (:data:`LANES` in a batch, one for :func:`solve_pose_into`): the balance
    pose by pose, the bounds of the group's cables in one call, the
    elimination of the whole group at once, the reduced QP pose by pose, and
    the residuals of the group at once.  The elimination and the residual
    are chains of dependent operations whose latency one pose cannot hide;
    run on a group, with the poses as the innermost index, they are
    vectorised and the poses fill each other's waits (on the shipped 8-cable
    robot, one thread, m compiled in, the pose solve went from 836 to 656 ns;
    the results are those of the same elimination run pose by pose, to the
    bit).

    The work arrays are unpacked once and the pose solve is written out in the
    loop rather than called: numba counts a reference on every array a
    function binds, an atomic operation per array and per pose that cost as
    much as the geometry and the bounds together.  For the same reason the
    group's arrays are indexed by lane rather than sliced into views.
    """
    anchors, attachments, w, tmin, tmax, ea = cables
    m_token, n_token, lane_token = sizes
    m = len(m_token) if len(m_token) > 0 else anchors.shape[0]
    n = len(n_token) if len(n_token) > 0 else rows.shape[0]
    S = _work_arrays(m, n, LANES) if work is None else work
    ((R3, arm, chord, W, rhs, L, c, s, lo, hi, h, g, Z, t0, G, a, J, Rg, y, t, dv, z, r, u, active, in_set,
      pos, ang), (U, b, perm, X, ratio, big, factor, pivot, mask, W_l, rhs_l, fe_l, t_l, lane_res, bounds_l, cable_l,
                  bcode_l)) = S
    lanes = len(lane_token) if len(lane_token) > 0 else ratio.shape[0]
    for i in range(m):
        for l in range(lanes):
            cable_l[0, i, l] = w[i]
            cable_l[1, i, l] = tmin[i]
            cable_l[2, i, l] = tmax[i]
    # the bounds of a group in one call, its m L cables as flat arrays: a loop long enough to vectorise
    cables_of_group = m * lanes
    lo_f, hi_f = bounds_l[0].reshape(cables_of_group), bounds_l[1].reshape(cables_of_group)
    c_f, s_f, L_f = (bounds_l[2].reshape(cables_of_group), bounds_l[3].reshape(cables_of_group),
                     bounds_l[4].reshape(cables_of_group))
    w_f, tmin_f, tmax_f = (cable_l[0].reshape(cables_of_group), cable_l[1].reshape(cables_of_group),
                           cable_l[2].reshape(cables_of_group))
    bcode_f = bcode_l.reshape(cables_of_group)
    feas_rtol, pivot_rtol, singular_tol, max_iter, accept = tols
    sag_q = limits[1]
    t_out, tau_out, status, code, cable, active_out, iterations, residual = outputs
    length, cos_beta, sin_beta, state, slack = extras
    geometry = length.shape[0] > 0
    for group in range(first, last, lanes):
        count = min(lanes, last - group)
        # the balance pose by pose, then the bounds of the group: a pose that fails here gets its
        # status, and what the group computes in its lane is not read
        for lane in range(count):
            p = group + lane
            status[p] = K.OPTIMAL
            for k in range(3):
                pos[k] = position[p, k]
                ang[k] = rpy[p, k]
            _pose_chords(pos, ang, anchors, attachments, R3, arm, chord)
            zero = -1
            for i in range(m):
                if chord[i, 0] == 0.0 and chord[i, 1] == 0.0 and chord[i, 2] == 0.0:
                    zero = i
                    break
            if zero >= 0:
                _fail(p, K.INFEASIBLE_BOUNDS, _ZERO_CHORD, zero, 0, status, code, cable, iterations, residual,
                      t_out, tau_out, active_out, state, slack)
                if geometry:
                    for i in range(m):
                        length[p, i] = cos_beta[p, i] = sin_beta[p, i] = np.nan
                continue
            for k in range(n):
                rhs[k] = fe[p, k]
            if weight != 0.0:
                # [0, 0, -weight] at arm Q com: moment (arm_y F_z, -arm_x F_z, 0)
                ax = R3[0, 0] * com[0] + R3[0, 1] * com[1] + R3[0, 2] * com[2]
                ay = R3[1, 0] * com[0] + R3[1, 1] * com[1] + R3[1, 2] * com[2]
                for k in range(n):
                    row = rows[k]
                    if row == 2:
                        rhs[k] -= weight
                    elif row == 3:
                        rhs[k] -= ay * weight
                    elif row == 4:
                        rhs[k] += ax * weight
            _columns_into(arm, chord, w, rows, W, rhs, L, c, s)
            if geometry:
                for i in range(m):
                    length[p, i] = L[i]
                    cos_beta[p, i] = c[i]
                    sin_beta[p, i] = s[i]
            for k in range(n):
                rhs_l[k, lane] = rhs[k]
                fe_l[k, lane] = fe[p, k]
                for i in range(m):
                    W_l[k, i, lane] = W[k, i]
            for i in range(m):
                bounds_l[2, i, lane] = c[i]
                bounds_l[3, i, lane] = s[i]
                bounds_l[4, i, lane] = L[i]
        cable_bounds_into(L_f, c_f, s_f, w_f, tmin_f, tmax_f, limits, lo_f, hi_f, bcode_f)
        for lane in range(count):
            p = group + lane
            if status[p] != K.OPTIMAL:
                continue
            for i in range(m):
                if bcode_l[i, lane] != 0:
                    _fail(p, K.INFEASIBLE_BOUNDS, int(bcode_l[i, lane]), i, 0, status, code, cable, iterations, residual,
                          t_out, tau_out, active_out, state, slack)
                    break
        for k in range(n):
            for l in range(lanes):
                b[k, l] = rhs_l[k, l]
            for i in range(m):
                for l in range(lanes):
                    U[k, i, l] = W_l[k, i, l]
        K.null_space(U, b, perm, X, ratio, big, factor, pivot, mask, lanes)
        for lane in range(count):
            p = group + lane
            if status[p] != K.OPTIMAL:
                continue
            if not ratio[lane] >= singular_tol:
                _fail(p, K.SINGULAR, _RANK_DEFICIENT, -1, 0, status, code, cable, iterations, residual, t_out,
                      tau_out, active_out, state, slack)
                continue
            K.scatter_null_space(perm, X, lane, Z, t0)
            for i in range(m):
                lo[i] = bounds_l[0, i, lane]
                hi[i] = bounds_l[1, i, lane]
                c[i] = bounds_l[2, i, lane]
            scale = 0.0
            for i in range(m):
                scale = max(scale, abs(t0[i]), lo[i])
                if hi[i] < np.inf:
                    scale = max(scale, hi[i])
            feas_tol = feas_rtol * scale
            q_ref = p % ref.shape[0]
            # one call site per solver routine: each is inlined once (see _kernels' notes)
            min_norm = objective == _MIN_NORM
            for i in range(m):
                if min_norm:
                    target = ref[q_ref, i]
                    if target != target:  # NaN: the middle of the bounds of tau_x
                        target = c[i] * (0.5 * (lo[i] + hi[i]) if hi[i] < np.inf else lo[i])
                    h[i] = weights[i] * c[i] * c[i]
                    g[i] = -weights[i] * c[i] * target
                else:
                    h[i] = 0.0
                    g[i] = c[i]
            K.reduced_objective(Z, t0, h, g, G, a)
            if min_norm:
                if not K.inverse_cholesky(G, J, pivot_rtol):
                    _fail(p, K.SINGULAR, _UNDETERMINED_VERTICAL, -1, 0, status, code, cable, iterations, residual,
                          t_out, tau_out, active_out, state, slack)
                    continue
                _unconstrained_minimum(J, a, y)
            else:
                _far_point(a, 4.0 * np.sqrt(m) * scale, J, y)
            st, q, iters = K.dual_active_set(Z, t0, lo, hi, J, Rg, y, t, dv, z, r, u, active, in_set, feas_tol,
                                             max_iter)
            if not min_norm and st == K.OPTIMAL:
                st, q, more = K.primal_lp_pass(Z, t0, lo, hi, a, J, Rg, y, t, dv, z, r, u, active, in_set, q,
                                               max_iter)
                iters += more
            if st != K.OPTIMAL:
                cd = 0 if st == K.INFEASIBLE else (_ITERATION_CAP if iters > max_iter else _UNBOUNDED)
                _fail(p, st, cd, -1, iters, status, code, cable, iterations, residual, t_out, tau_out, active_out,
                      state, slack)
                continue
            # the first cable at its lower bound where that bound is the sag limit of the model: the
            # bound's own expression (bounds.cable_bounds_into), so that equality is exact
            at_limit = -1
            for k in range(q):
                j = active[k] >> 1
                if ((active[k] & 1) == 0 and at_limit < 0 and sag_q > 0.0 and w[j] > 0.0
                        and lo[j] <= sag_q * w[j] * bounds_l[4, j, lane]):
                    at_limit = j
            status[p] = K.OPTIMAL if at_limit < 0 else K.SAG_LIMIT
            code[p] = 0
            cable[p] = at_limit
            iterations[p] = iters
            sound = True
            for i in range(m):
                t_out[p, i] = t[i]
                tau_out[p, i] = t[i] * c[i]
                active_out[p, i] = 0
                t_l[i, lane] = t[i]
                sound &= abs(t[i]) < np.inf
            for k in range(q):
                active_out[p, active[k] >> 1] = -1 if (active[k] & 1) == 0 else 1
            if state.shape[1] > 0:
                for i in range(m):
                    store_state(state, p, i, t[i], c[i], bounds_l[3, i, lane], bounds_l[4, i, lane], w[i], w[i])
                    slack[p, i] = (unstrained_one(state[2, p, i], state[0, p, i], state[1, p, i], w[i], ea[i])
                                   if ea[i] < np.inf else np.nan)
                    for f in range(6):  # tau_x, tau_z, length, T_A, T_B, T_max
                        sound &= abs(state[f, p, i]) < np.inf
            if not sound:
                _fail(p, K.SOLVER_ERROR, _UNSOUND, -1, iters, status, code, cable, iterations, residual, t_out,
                      tau_out, active_out, state, slack)
        _residual(W_l, t_l, rhs_l, fe_l, lane_res, lanes)
        for lane in range(count):
            p = group + lane
            if status[p] == K.OPTIMAL or status[p] == K.SAG_LIMIT:
                if lane_res[0, lane] <= accept:
                    residual[p] = lane_res[0, lane]
                else:  # a solution that does not balance the platform is none
                    _fail(p, K.SOLVER_ERROR, _UNSOUND, -1, iterations[p], status, code, cable, iterations, residual,
                          t_out, tau_out, active_out, state, slack)


#: the same code inlined into the one-pose entry point, where a call with its work arrays costs about
#: 1 us of the 5 us of a planning solve
_solve_one_block = njit(_solve_block, inline="always")


@njit(inline="always")
def _unconstrained_minimum(J, a, y) -> None:
    """y = -G^-1 a = -J J^T a."""
    d = J.shape[0]
    for l in range(d):
        acc = 0.0
        for k in range(d):
            jta = 0.0
            for i in range(d):
                jta += J[i, k] * a[i]
            acc += J[l, k] * jta
        y[l] = -acc


@njit(inline="always")
def _far_point(a, radius, J, y) -> None:
    """J = I and y = -radius a / |a|: a point beyond the feasible set along the
    LP's descent direction, whose projection lies on or near the optimal face."""
    d = a.shape[0]
    norm = 0.0
    for k in range(d):
        norm += a[k] * a[k]
    norm = np.sqrt(norm)
    for k in range(d):
        y[k] = -radius * a[k] / norm if norm > 0.0 else 0.0
        for l in range(d):
            J[k, l] = 1.0 if k == l else 0.0


_WEIGHT = -9  # index in the packed model of the weight [N], the one entry that changes after packing


def pack_model(robot: Robot, objective: int, weights: np.ndarray, reference: np.ndarray, validity_k: float,
               weight: float) -> np.ndarray:
    """Everything :func:`solve_pose_into` needs of a robot, in one float64 array.

    Layout: anchors (3m), attachments (3m), rho g (m), tension_min (m),
    tension_max (m), min-norm weights (m) and reference (m) [N, NaN: middle
    of the bounds], centre of mass (3), then weight [N], validity k,
    objective code, the tolerances feasibility, pivot, singular, iteration
    cap, the sag factor q (:func:`wrenchset.bounds.model_limits`) and the
    accepted residual.
    """
    anchors, attachments, w, tmin, tmax = _robot_arrays(robot)
    feas, pivot, singular, max_iter, accept = _tolerances()
    k, q = model_limits(robot, validity_k)
    return np.concatenate([anchors.ravel(), attachments.ravel(), w, tmin, tmax, weights, reference,
                           np.asarray(robot.center_of_mass, dtype=float),
                           [weight, k, objective, feas, pivot, singular, max_iter, q, accept]])


@njit(inline="always")
def model_arrays(model, m):
    """The arrays of a model packed by :func:`pack_model` for m cables, as views: anchors and
    attachments (m, 3), rho g, tension_min, tension_max, weights, reference (m,), centre of mass
    (3,), and the offset of its tail (weight, validity k, objective code, tolerances).
    :func:`solve_pose_into` writes the same out, for speed."""
    o = 0
    anchors, o = _take(model, o, 3 * m)
    attachments, o = _take(model, o, 3 * m)
    w, o = _take(model, o, m)
    tmin, o = _take(model, o, m)
    tmax, o = _take(model, o, m)
    weights, o = _take(model, o, m)
    ref, o = _take(model, o, m)
    com, o = _take(model, o, 3)
    return anchors.reshape((m, 3)), attachments.reshape((m, 3)), w, tmin, tmax, weights, ref, com, o


def pose_work(m: int, n: int) -> tuple[np.ndarray, ...]:
    """Work arrays of :func:`solve_pose_into`: three buffers (float64, int64, int8) that
    :func:`_carve_work` cuts into the arrays of :func:`_work_arrays` for one lane, and the one-pose
    outputs.  A few buffers rather than some forty arrays, because each array passed from Python
    costs the call its unboxing."""
    room = 64 * (m + 1) ** 2  # more than the arrays take; _carve_work then says how much they do
    carve = getattr(_carve_work, "py_func", _carve_work)
    floats, ints, bytes_ = carve(np.zeros(room), np.zeros(room, dtype=np.int64), np.zeros(room, dtype=np.int8), m,
                                 n)[1]
    return (np.zeros(floats), np.zeros(ints, dtype=np.int64), np.zeros(bytes_, dtype=np.int8),
            np.zeros(2, dtype=np.int8), np.zeros(2, dtype=np.int16), np.zeros(1))


@njit(inline="always")
def _carve_work(f, i, b, m, n):
    """The arrays of ``_work_arrays(m, n, 1)``, the same shapes in the same nested tuples, as views
    of the buffers f (float64), i (int64) and b (int8).  Returns (arrays, (floats, ints, bytes)
    used)."""
    d = m - n
    fo = io = bo = 0
    R3, fo = _take(f, fo, 9)
    arm, fo = _take(f, fo, 3 * m)
    chord, fo = _take(f, fo, 3 * m)
    W, fo = _take(f, fo, n * m)
    rhs, fo = _take(f, fo, n)
    L, fo = _take(f, fo, m)
    c, fo = _take(f, fo, m)
    s, fo = _take(f, fo, m)
    lo, fo = _take(f, fo, m)
    hi, fo = _take(f, fo, m)
    h, fo = _take(f, fo, m)
    g, fo = _take(f, fo, m)
    Z, fo = _take(f, fo, m * d)
    t0, fo = _take(f, fo, m)
    G, fo = _take(f, fo, d * d)
    a, fo = _take(f, fo, d)
    J, fo = _take(f, fo, d * d)
    Rg, fo = _take(f, fo, d * d)
    y, fo = _take(f, fo, d)
    t, fo = _take(f, fo, m)
    dv, fo = _take(f, fo, d)
    z, fo = _take(f, fo, d)
    r, fo = _take(f, fo, d)
    u, fo = _take(f, fo, d + 1)
    active, io = _take(i, io, d + 1)
    in_set, bo = _take(b, bo, 2 * m)
    pos, fo = _take(f, fo, 3)
    ang, fo = _take(f, fo, 3)
    U, fo = _take(f, fo, n * m)
    rhs_b, fo = _take(f, fo, n)
    perm, io = _take(i, io, m)
    X, fo = _take(f, fo, n * (d + 1))
    ratio, fo = _take(f, fo, 1)
    big, fo = _take(f, fo, 1)
    factor, fo = _take(f, fo, 1)
    pivot, io = _take(i, io, 1)
    mask, fo = _take(f, fo, m)
    W_l, fo = _take(f, fo, n * m)
    rhs_l, fo = _take(f, fo, n)
    fe_l, fo = _take(f, fo, n)
    t_l, fo = _take(f, fo, m)
    lane_res, fo = _take(f, fo, 2)
    bounds_l, fo = _take(f, fo, 5 * m)
    cable_l, fo = _take(f, fo, 3 * m)
    bcode_l, bo = _take(b, bo, m)
    pose = (R3.reshape((3, 3)), arm.reshape((m, 3)), chord.reshape((m, 3)), W.reshape((n, m)), rhs, L, c, s, lo, hi,
            h, g, Z.reshape((m, d)), t0, G.reshape((d, d)), a, J.reshape((d, d)), Rg.reshape((d, d)), y, t, dv, z, r,
            u, active, in_set, pos, ang)
    group = (U.reshape((n, m, 1)), rhs_b.reshape((n, 1)), perm.reshape((m, 1)), X.reshape((n, d + 1, 1)), ratio, big,
             factor, pivot, mask.reshape((m, 1)), W_l.reshape((n, m, 1)), rhs_l.reshape((n, 1)), fe_l.reshape((n, 1)),
             t_l.reshape((m, 1)), lane_res.reshape((2, 1)), bounds_l.reshape((5, m, 1)), cable_l.reshape((3, m, 1)),
             bcode_l.reshape((m, 1)))
    return (pose, group), (fo, io, bo)


@njit
def solve_pose_into(pose, wrench, model, rows, work, out, active, info):
    """The single-pose entry point for planning code: compiled, allocation-free.

    Parameters
    ----------
    pose : float64 (6,)
        [m, rad] x, y, z, roll, pitch, yaw of the platform.
    wrench : float64 (n,)
        [N, N m] wrench applied at O_B besides gravity, the robot's rows of
        [F; M] (:attr:`~wrenchset.robot.Robot.wrench_rows`).
    model : float64 (11 m + 12,)
        The robot, objective and tolerances, from :func:`pack_model`; the
        gravity of platform and payload, ``[0, 0, -weight]`` at ``Q com``, is
        added to ``wrench``.
    rows : int64 (n,)
        The robot's wrench rows.
    work : tuple
        Work arrays from :func:`pose_work`, allocated once and reused.
    out : float64 (2, m)
        Receives the chord forces t [N] (row 0) and tau_x [N] (row 1); NaN
        unless the status is optimal.
    active : int8 (m,)
        Receives -1 / 0 / +1: at the lower bound / free / at the upper bound.
    info : float64 (5,)
        Receives status, code, cable, iterations and the relative residual.

    Returns
    -------
    int
        The status, a :class:`NativeStatus` code, or -1 (nothing written)
        when the pose or the wrench has a non-finite value.
    """
    for k in range(6):
        if not np.isfinite(pose[k]):
            return _BAD_INPUT
    for k in range(wrench.shape[0]):
        if not np.isfinite(wrench[k]):
            return _BAD_INPUT
    m = out.shape[1]
    n = rows.shape[0]
    # model_arrays written out: its tuple of views costs 0.2 us of this 5 us call
    o = 0
    anchors, o = _take(model, o, 3 * m)
    attachments, o = _take(model, o, 3 * m)
    w, o = _take(model, o, m)
    tmin, o = _take(model, o, m)
    tmax, o = _take(model, o, m)
    weights, o = _take(model, o, m)
    ref, o = _take(model, o, m)
    com, o = _take(model, o, 3)
    anchors, attachments = anchors.reshape((m, 3)), attachments.reshape((m, 3))
    weight, objective, feas, pivot, singular, max_iter = (model[o], model[o + 2], model[o + 3], model[o + 4],
                                                          model[o + 5], model[o + 6])
    limits = (model[o + 1], model[o + 7])
    fbuf, ibuf, bbuf, codes, counts, residual = work
    S = _carve_work(fbuf, ibuf, bbuf, m, n)[0]
    status, code, cable, iterations = codes[0:1], codes[1:2], counts[0:1], counts[1:2]
    no_geometry, no_state = residual[:0].reshape((0, m)), residual[:0].reshape((9, 0, m))
    _solve_one_block(0, 1, pose[:3].reshape((1, 3)), pose[3:].reshape((1, 3)), wrench.reshape((1, n)), weight, com,
                     (anchors, attachments, w, tmin, tmax, w), limits, rows,
                     int(objective), weights, ref.reshape((1, m)),
                     (feas, pivot, singular, int(max_iter), model[o + 8]),
                     S,
                     (out[0].reshape((1, m)), out[1].reshape((1, m)), status, code, cable, active.reshape((1, m)),
                      iterations, residual), (no_geometry, no_geometry, no_geometry, no_state, no_geometry),
                     ((), (), (0,)))
    info[0] = status[0]
    info[1] = code[0]
    info[2] = cable[0]
    info[3] = iterations[0]
    info[4] = residual[0]
    return status[0]


# --------------------------------------------------------------------------- Python API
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
        return _reason_of(int(self.status[p]), int(self.code[p]), int(self.cable[p]))

    def reasons(self) -> np.ndarray:
        """(P,) object: :meth:`reason` of every pose, built once per distinct outcome."""
        out = np.full(self.status.shape[0], "", dtype=object)
        bad = np.flatnonzero(self.status != NativeStatus.OPTIMAL)
        if bad.size:
            keys = np.stack([self.status[bad], self.code[bad], self.cable[bad]], axis=1).astype(np.int64)
            distinct, which = np.unique(keys, axis=0, return_inverse=True)
            texts = np.array([_reason_of(*map(int, key)) for key in distinct], dtype=object)
            out[bad] = texts[which.ravel()]
        return out


def _reason_of(status: int, code: int, cable: int) -> str:
    """Why a pose with this native status, code and cable has no distribution."""
    st = NativeStatus(status)
    if st == NativeStatus.INFEASIBLE_BOUNDS:
        return f"cable {cable}: {BoundCode(code).message}"
    if st == NativeStatus.INFEASIBLE:
        return "no cable forces within the bounds balance the wrench"
    if st == NativeStatus.SINGULAR:
        return ("the wrench matrix is rank-deficient at this pose" if code == _RANK_DEFICIENT else
                "min-norm does not determine the forces of vertical cables with dependent columns")
    if st == NativeStatus.SOLVER_ERROR:
        if code == _UNSOUND:
            return (f"the solution is not finite or does not balance the platform (relative residual above "
                    f"tol.residual_accept = {tol.residual_accept:g})")
        return "active-set iteration cap reached" if code == _ITERATION_CAP else "unbounded LP direction"
    if st == NativeStatus.INVALID:
        return NON_FINITE_POSE if code == _BAD_POSE else NON_FINITE_WRENCH
    if st == NativeStatus.SAG_LIMIT:
        return AT_SAG_LIMIT.format(cable)
    return ""


def _objective_code(objective: str) -> int:
    try:
        return NATIVE_OBJECTIVES[objective]
    except KeyError:
        raise DistributionError(f"the native solver handles objective {' or '.join(map(repr, NATIVE_OBJECTIVES))}, "
                         f"not {objective!r}: use solver='cvxpy' or 'qpsolvers:...' for it") from None


def _weights(robot: Robot, weights) -> np.ndarray:
    if weights is None:
        return np.ones(robot.m)
    wt = np.asarray(weights, dtype=float)
    wt = np.broadcast_to(wt, (robot.m,)).copy() if wt.ndim == 0 else wt
    if wt.shape != (robot.m,):
        raise DistributionError(f"weights: expected a number or {robot.m} values (one per cable), got shape {wt.shape}")
    if not np.all(np.isfinite(wt) & (wt > 0)):
        raise DistributionError("weights: every weight must be finite and > 0")
    return np.ascontiguousarray(wt)


def _reference(robot: Robot, reference, P: int) -> np.ndarray:
    if reference is None:
        return np.full((1, robot.m), np.nan)
    ref = np.asarray(reference, dtype=float)
    ref = ref[None, :] if ref.ndim == 1 else ref
    if ref.ndim != 2 or ref.shape[1] != robot.m or ref.shape[0] not in (1, P):
        raise DistributionError(f"reference: expected shape ({robot.m},) or ({P}, {robot.m}) [N of tau_x], "
                        f"got {np.shape(reference)}")
    if np.isinf(ref).any():
        raise DistributionError("reference: infinite value (NaN stands for the middle of the bounds)")
    return np.ascontiguousarray(ref)


def _check_robot(robot: Robot) -> None:
    if robot.m < robot.n:
        raise DistributionError(f"{robot.name} has {robot.m} cables for {robot.n} DOF: a tension distribution needs "
                         "at least as many cables as degrees of freedom")


def _validity_k(validity: bool | float) -> float:
    k = 1.0 if validity is True else float(validity or 0.0)
    if not np.isfinite(k) or k < 0:
        raise DistributionError(f"validity: expected True, False or a factor k >= 0 of Eq 13, got {validity!r}")
    return k


def _robot_arrays(robot: Robot):
    return (np.ascontiguousarray(robot.anchors, dtype=float), np.ascontiguousarray(robot.attachments, dtype=float),
            np.ascontiguousarray(robot.weight_per_length, dtype=float),
            np.ascontiguousarray(robot.tension_min, dtype=float),
            np.ascontiguousarray(robot.tension_max, dtype=float))


def _tolerances():
    return float(tol.distribution_feasibility), float(tol.distribution_pivot), float(tol.singular), \
        int(tol.distribution_max_iter), float(tol.residual_accept)


def _size_tokens(robot: Robot, specialize: bool) -> tuple[tuple[int, ...], tuple[int, ...], tuple[int, ...]]:
    """Tuples whose lengths the kernel compiles in as m and n; an empty one leaves the size to run time.

    n is always compiled in: it is 3 or 6, so that this costs at most two
    compilations, and it made the batch a few per cent faster (1.95 against
    1.83 million poses/s side by side on the shipped 8-cable robot, measured
    before the poses were grouped).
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
        cables has a fixed trip count: 18 to 28 % more poses per second on
        the shipped 8-cable robot in three runs of
        ``benchmarks/bench_distribution.py`` (which times both), the same
        results to the bit.  Each new m is compiled once, in about 15 s, and then
        loaded from numba's disk cache in about 0.03 s.  Default: on for
        batches of at least :data:`SPECIALIZE_BATCH` poses.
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
    _check_robot(robot)
    code = _objective_code(objective)
    poses = as_poses(poses)
    P, m, n = len(poses), robot.m, robot.n
    fe = external_wrench(robot, poses) if external is None else real_array(external, "external", DistributionError)
    if fe.shape == (n,):
        fe = np.broadcast_to(fe, (P, n))
    if fe.shape != (P, n):
        raise DistributionError(f"external: expected shape ({P}, {n}) or ({n},), got {np.shape(external)}")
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
    cables = (*_robot_arrays(robot), np.ascontiguousarray(robot.axial_stiffness, dtype=float))
    rows, weight_of = np.array(robot.wrench_rows, dtype=np.int64), _weights(robot, weights)
    k = model_limits(robot, _validity_k(validity))
    specialize = P >= SPECIALIZE_BATCH if specialize is None else bool(specialize)
    ref, tols, sizes, com = _reference(robot, reference, P), _tolerances(), _size_tokens(robot, specialize), np.zeros(3)
    outputs = (out.chord_force, out.tau_x, out.status, out.code, out.cable, out.active, out.iterations, out.residual)
    extras = (out.length, out.cos_beta, out.sin_beta, state, slack)

    def solve_span(first: int, last: int) -> None:
        _solve_block(first, last, position, rpy, fe, 0.0, com, cables, k, rows, code, weight_of, ref, tols, None,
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
    external wrench (P,) bool is not finite (the kernel ran them on a zero wrench)."""
    failed = [(~finite_pose, NativeStatus.INVALID, _BAD_POSE),
              (finite_pose & ~finite_fe, NativeStatus.INVALID, _BAD_WRENCH)]
    for rows, status, code in failed:
        if not rows.any():
            continue
        out.status[rows], out.code[rows], out.cable[rows], out.residual[rows] = status, code, -1, np.nan
        out.chord_force[rows] = out.tau_x[rows] = np.nan
        out.active[rows] = 0
        if state.shape[1]:
            state[:, rows] = np.nan
            slack[rows] = np.nan


class PoseSolver:
    """The native distribution at one pose per call, with little overhead.

    Built once for a robot and an objective; each :meth:`solve` runs the
    compiled single-pose kernel :func:`solve_pose_into` (W_u, f_cab and the
    bounds included) and writes into buffers owned by the object:
    ``chord_force`` and ``tau_x`` (m,) [N], ``active`` (m,) int8 and
    ``info`` (status, code, cable, iterations, residual).  They are
    overwritten by the next call: copy what you keep.

    Parameters
    ----------
    robot
        A robot with m >= n cables.
    objective, weights, validity
        As in :func:`solve_native`.
    reference : array_like (m,), optional
        [N] min-norm reference on tau_x (default the middle of the bounds).
    payload : float, optional
        [kg] payload carried at the centre of mass (default the robot's
        minimal payload); change it with :meth:`set_payload`.

    Examples
    --------
    >>> solver = PoseSolver(robot)                        # doctest: +SKIP
    >>> solver.solve(np.array([0., 0., 10., 0., 0., 0.]))  # doctest: +SKIP
    0
    >>> solver.tau_x                                       # doctest: +SKIP
    """

    def __init__(self, robot: Robot, objective: str = "min-norm", *, weights=None, reference=None,
                 validity: bool | float = False, payload: float | None = None):
        _check_robot(robot)
        self.robot = robot
        self.objective = objective
        m, n = robot.m, robot.n
        ref = _reference(robot, reference, 1)[0].copy()
        self._out = np.empty((2, m))
        self.chord_force = self._out[0]
        self.tau_x = self._out[1]
        self.active = np.zeros(m, dtype=np.int8)
        self.info = np.zeros(5)
        self._zero_wrench = np.zeros(n)
        self._pose = np.zeros(6)
        self._rows = list(robot.wrench_rows)
        self._model = pack_model(robot, _objective_code(objective), _weights(robot, weights), ref,
                                 _validity_k(validity), 0.0)
        self._args = (self._model, np.array(robot.wrench_rows, dtype=np.int64), pose_work(m, n), self._out,
                      self.active, self.info)
        self.set_payload(robot.payload_min if payload is None else payload)
        self._call = self._compiled_call()

    def _compiled_call(self):
        """The compiled :func:`solve_pose_into` for this object's argument types, called
        without numba's type dispatch (a float64 C-contiguous pose and wrench: see
        :meth:`_as_pose` and :meth:`_as_wrench`)."""
        return bound_call(solve_pose_into, (self._pose, self._zero_wrench, *self._args))

    def set_payload(self, payload: float) -> None:
        """[kg] the payload carried from the next :meth:`solve` on."""
        mp = float(real_array(payload, "payload", DistributionError)) if np.ndim(payload) == 0 else np.nan
        if not (np.isfinite(mp) and mp >= 0):
            raise DistributionError(f"payload: expected a mass >= 0 [kg], got {payload!r}")
        self._model[_WEIGHT] = (self.robot.mass + mp) * self.robot.gravity

    def solve(self, pose: np.ndarray, wrench: np.ndarray | None = None) -> int:
        """Distribution at one pose; returns the :class:`NativeStatus` code.

        Parameters
        ----------
        pose : ndarray (6,) or (3,)
            [m, rad] x, y, z and optionally roll, pitch, yaw (float64).
        wrench : ndarray (6,) or (n,), optional
            [N, N m] wrench applied at O_B besides gravity.
        """
        pose = self._as_pose(pose)
        w = self._zero_wrench if wrench is None else self._as_wrench(wrench)
        status = self._call(pose, w, *self._args)
        if status < 0:
            raise DistributionError(f"pose {pose.tolist()} or wrench {w.tolist()}: non-finite value")
        return status

    @property
    def status(self) -> NativeStatus:
        """Status of the last :meth:`solve`."""
        return NativeStatus(int(self.info[0]))

    def _as_pose(self, pose) -> np.ndarray:
        if (type(pose) is np.ndarray and pose.shape == (6,) and pose.dtype == np.float64
                and pose.flags.c_contiguous and pose.flags.writeable):
            return pose  # the compiled call checks that it is finite
        p = np.asarray(pose, dtype=float).ravel()
        if p.shape not in ((3,), (6,)):
            raise DistributionError(f"pose: expected 3 or 6 finite numbers (x, y, z [, roll, pitch, yaw]), got {pose!r}")
        self._pose[:] = 0.0
        self._pose[: p.shape[0]] = p
        return self._pose

    def _as_wrench(self, wrench) -> np.ndarray:
        n = self.robot.n
        w = np.asarray(wrench, dtype=float)
        if w.shape == (6,) and n != 6:
            w = w[self._rows]
        if w.shape != (n,):
            raise DistributionError(f"wrench: expected 6 or {n} finite numbers [N, N m], got {wrench!r}")
        return np.require(w, np.float64, ("C", "W"))  # the types the compiled call was bound to
