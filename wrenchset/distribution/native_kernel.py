"""The batch kernel of the native tension-distribution solver, and the outcomes it writes.

For a robot with m >= n cables, at each pose, :func:`solve_block` finds the
chord forces t (tau_x = t cos(beta_0), Eq 17) that balance the platform,
Eq 22 in the chord basis,

    W_u t = f_e - f_cab,        W_u = W_x diag(cos beta_0),

within the bounds ``t_lo <= t <= t_hi`` that the tension limits give
(:func:`wrenchset.bounds.chord_force_bounds`), and minimises

* ``min-norm``: sum_i w_i (tau_x,i - ref_i)^2 = sum_i w_i (c_i t_i - ref_i)^2,
  with c_i = cos(beta_0,i).  Written in t, the Hessian is diag(w c^2) and
  the gradient 2 w c (c t - ref): no division by c, so a vertical cable
  (c = 0, where tau_x = 0 whatever t) enters with zero curvature and the
  equilibrium fixes its t.  ``ref`` defaults to the middle of the bounds of
  tau_x (the lower bound where the upper one is infinite);
* ``min-sum``: sum_i tau_x,i = sum_i c_i t_i (an LP).

W_u, f_cab and the bounds are computed inside the kernel from the robot
arrays (:func:`wrenchset.pose_core.pose_chords`,
:func:`wrenchset.pose_core.columns_into`, :func:`wrenchset.bounds.cable_bounds_into`,
:func:`wrenchset.pose_core.balance_residual`), so that nothing of size
(P, n, m) is ever stored.  The optimisation itself is in
:mod:`wrenchset.distribution._kernels`: a null-space reduction to m - n
unknowns (for a group of poses at once), then the dual active-set method of
Goldfarb and Idnani (QP) or a feasibility projection followed by a primal
simplex pass (LP).  The result is the optimum that the KKT conditions define
(to rounding) or the verdict "infeasible"; a degenerate pose gets the status
``singular``.  The work arrays are those of
:mod:`wrenchset.distribution.native_layout`.

:func:`wrenchset.distribution.native.solve_native` runs this kernel over a
batch, :class:`wrenchset.distribution.native_pose.PoseSolver` over one pose.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from ..bounds import BoundCode, cable_bounds_into
from ..cables.parabolic import store_state
from ..cables.stretch import unstrained_one
from ..pose_core import balance_residual, columns_into_inlined, pose_chords
from ..status import NON_FINITE_POSE, NON_FINITE_WRENCH, PoseStatus
from ..tolerances import tol
from . import _kernels as K
from .native_layout import view, work_arrays
from .solution import AT_SAG_LIMIT

__all__ = ["BAD_INPUT", "BAD_POSE", "BAD_WRENCH", "LANES", "MIN_NORM", "NativeStatus", "reason_of", "solve_block",
           "solve_one_block", "unconstrained_minimum"]

#: Kernel code of the min-norm objective (min-sum is 1).
MIN_NORM = 0

#: Poses whose eliminations run together in the batch kernel, the innermost index of its group arrays.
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
        """The printed label: both infeasible outcomes print as ``infeasible``."""
        return "infeasible" if self.name.startswith("INFEASIBLE") else self.name.lower().replace("_", "-")


# the ``code`` that goes with a status (see NativeStatus)
_ZERO_CHORD = int(BoundCode.ZERO_CHORD)
_RANK_DEFICIENT = 1
_UNDETERMINED_VERTICAL = 2
_ITERATION_CAP = 1
_UNBOUNDED = 2
_UNSOUND = 3
#: codes of status INVALID: the pose, or its external wrench, has a non-finite value
BAD_POSE, BAD_WRENCH = 1, 2
#: what the one-pose entry returns, writing nothing, for a non-finite pose or wrench
BAD_INPUT = -1



def reason_of(status: int, code: int, cable: int) -> str:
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
        return NON_FINITE_POSE if code == BAD_POSE else NON_FINITE_WRENCH
    if st == NativeStatus.SAG_LIMIT:
        return AT_SAG_LIMIT.format(cable)
    return ""


# The chords inlined here, as the columns are (pose_core.columns_into_inlined): the kernel compiled for the
# robot's m and n then sees the sizes of their loops.
_pose_chords = njit(pose_chords, inline="always")


@njit
def _fail(p, st, cd, cb, it, outputs, extras) -> None:
    """Record pose ``p`` without a distribution in the ``outputs`` and ``extras`` of :func:`solve_block`:
    its status ``st``, code ``cd``, cable ``cb`` and iterations ``it``, NaN forces and states, no
    active bound.
    """
    t_out, tau_out, status, code, cable, active_out, iterations, residual = outputs
    state, slack = extras[3], extras[4]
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
def solve_block(first, last, position, rpy, fe, weight, com, cables, limits, rows, objective, weights, ref, tols,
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
    of the bounds.  ``work`` is None for a batch, whose work arrays are
    allocated here for :data:`LANES` poses a group
    (:func:`~wrenchset.distribution.native_layout.work_arrays`), or the
    same arrays for one lane, as views of the caller's buffers
    (:func:`~wrenchset.distribution.native_layout.carve_work`).  The chord
    lengths, cos and sin of beta_0 are also written to ``length``,
    ``cos_beta`` and ``sin_beta`` when these have P rows, and the cable
    states at the optimum to ``state`` (9, P, m; the fields of
    :func:`wrenchset.cables.parabolic.store_state`) and the unstrained
    lengths for the axial stiffnesses ``ea`` (m,) [N] to ``slack`` (P, m)
    when these have P columns / rows (NaN where EA is not finite).

    ``sizes`` = (m_token, n_token, lane_token): each a tuple of m (n, lanes)
    zeros, whose length numba compiles in as a constant, or empty, and the
    size is read at run time (the batch reads the lanes at run time: the
    compiler vectorises loops of unknown trip count, and unrolls fixed ones).
    With m and n, every loop over cables and DOF has a fixed trip count (see
    :func:`~wrenchset.distribution.native.solve_native`'s ``specialize``),
    and the work arrays have shapes the compiler sees.

    The poses go in groups of as many as the work arrays have lanes
    (:data:`LANES` in a batch, one for the one-pose entry): the balance
    pose by pose, the bounds of the group's cables in one call, the
    elimination of the whole group at once, the reduced QP pose by pose, and
    the residuals of the group at once.  The elimination and the residual
    are chains of dependent operations whose latency one pose cannot hide;
    run on a group, with the poses as the innermost index, they are
    vectorised and the poses fill each other's waits; the results are those
    of the same elimination run pose by pose, to the bit.

    The work arrays are bound to local names once and the pose solve is
    written out in the loop rather than called: numba counts a reference on
    every array a function binds, an atomic operation per array and per pose
    that costs as much as the geometry and the bounds together.  For the same
    reason the group's arrays are indexed by lane rather than sliced into
    views.
    """
    anchors, attachments, w, tension_min, tension_max, ea = cables
    m_token, n_token, lane_token = sizes
    m = len(m_token) if len(m_token) > 0 else anchors.shape[0]
    n = len(n_token) if len(n_token) > 0 else rows.shape[0]
    pw, gw = work_arrays(m, n, LANES) if work is None else work
    lanes = len(lane_token) if len(lane_token) > 0 else gw.ratio.shape[0]
    R3, arm, chord, W, rhs, fcab, L, c, s = pw.R3, pw.arm, pw.chord, pw.W, pw.rhs, pw.fcab, pw.L, pw.c, pw.s
    lo, hi, h, g, Z, t0, G, a = pw.lo, pw.hi, pw.h, pw.g, pw.Z, pw.t0, pw.G, pw.a
    J, Rg, y, t, dv, z, r, u = pw.J, pw.Rg, pw.y, pw.t, pw.dv, pw.z, pw.r, pw.u
    active, in_set, pos, ang = pw.active, pw.in_set, pw.pos, pw.ang
    U, b, perm, X, ratio, big, factor, pivot, mask = gw.U, gw.b, gw.perm, gw.X, gw.ratio, gw.big, gw.factor, \
        gw.pivot, gw.mask
    W_l, rhs_l, fe_l, t_l, lane_res = gw.W_l, gw.rhs_l, gw.fe_l, gw.t_l, gw.lane_res
    bounds_l, cable_l, bcode_l = gw.bounds_l, gw.cable_l, gw.bcode_l
    for i in range(m):
        for l in range(lanes):
            cable_l[0, i, l] = w[i]
            cable_l[1, i, l] = tension_min[i]
            cable_l[2, i, l] = tension_max[i]
    # the bounds of a group in one call, its m L cables as flat arrays: a loop long enough to vectorise
    cables_of_group = m * lanes
    flat = (cables_of_group,)
    lo_f, hi_f = view(bounds_l, 0, flat), view(bounds_l, cables_of_group, flat)
    c_f, s_f, L_f = (view(bounds_l, 2 * cables_of_group, flat), view(bounds_l, 3 * cables_of_group, flat),
                     view(bounds_l, 4 * cables_of_group, flat))
    w_f, tension_min_f, tension_max_f = (view(cable_l, 0, flat), view(cable_l, cables_of_group, flat),
                                         view(cable_l, 2 * cables_of_group, flat))
    bcode_f = view(bcode_l, 0, flat)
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
                _fail(p, K.INFEASIBLE_BOUNDS, _ZERO_CHORD, zero, 0, outputs, extras)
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
            columns_into_inlined(arm, chord, w, rows, W, fcab, L, c, s)
            for k in range(n):
                rhs[k] -= fcab[k]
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
        cable_bounds_into(L_f, c_f, s_f, w_f, tension_min_f, tension_max_f, limits, lo_f, hi_f, bcode_f)
        for lane in range(count):
            p = group + lane
            if status[p] != K.OPTIMAL:
                continue
            for i in range(m):
                if bcode_l[i, lane] != 0:
                    _fail(p, K.INFEASIBLE_BOUNDS, int(bcode_l[i, lane]), i, 0, outputs, extras)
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
                _fail(p, K.SINGULAR, _RANK_DEFICIENT, -1, 0, outputs, extras)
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
            min_norm = objective == MIN_NORM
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
                    _fail(p, K.SINGULAR, _UNDETERMINED_VERTICAL, -1, 0, outputs, extras)
                    continue
                unconstrained_minimum(J, a, y)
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
                _fail(p, st, cd, -1, iters, outputs, extras)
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
                _fail(p, K.SOLVER_ERROR, _UNSOUND, -1, iters, outputs, extras)
        balance_residual(W_l, t_l, rhs_l, fe_l, lane_res, lanes)
        for lane in range(count):
            p = group + lane
            if status[p] == K.OPTIMAL or status[p] == K.SAG_LIMIT:
                if lane_res[0, lane] <= accept:
                    residual[p] = lane_res[0, lane]
                else:  # a solution that does not balance the platform is none
                    _fail(p, K.SOLVER_ERROR, _UNSOUND, -1, int(iterations[p]), outputs, extras)


#: the same code inlined into the one-pose entry point, where a call would bind its work arrays again at
#: every planning solve
solve_one_block = njit(solve_block, inline="always")


@njit(inline="always")
def unconstrained_minimum(J, a, y) -> None:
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
    LP's descent direction, whose projection lies on or near the optimal face.
    """
    d = a.shape[0]
    norm = 0.0
    for k in range(d):
        norm += a[k] * a[k]
    norm = np.sqrt(norm)
    for k in range(d):
        y[k] = -radius * a[k] / norm if norm > 0.0 else 0.0
        for l in range(d):
            J[k, l] = 1.0 if k == l else 0.0


