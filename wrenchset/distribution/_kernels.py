"""Compiled active-set solvers for small QPs and LPs with box-bounded variables.

The tension distribution of one pose is

    minimise    1/2 t^T diag(h) t + g^T t
    subject to  W t = r,   lo <= t <= hi,

with W of size n x m, m - n small.  Everything here works in the null space of
W: with a solution t0 and a basis Z (m x d, d = m - n) of ker W from Gaussian
elimination with column pivoting (n basic cables, the d others free), every
t = t0 + Z y, and the problem becomes a d-dimensional one with the 2 m
inequality constraints

    Z_i y >= lo_i - t0_i    (lower bound of cable i, constraint 2 i)
   -Z_i y >= t0_i - hi_i    (upper bound of cable i, constraint 2 i + 1).

* The strictly convex QP is solved by the dual active-set method of Goldfarb
  and Idnani (Math. Programming 27, 1983): it starts from the unconstrained
  minimum, adds the most violated bound at each step and ends either at the
  optimum or with a certificate that no t satisfies the bounds.
* The LP (``h = 0``) first projects a far point of the descent direction onto
  the feasible polytope with the same dual method (which settles feasibility),
  then finishes with a primal active-set pass, the simplex method for
  d-dimensional LPs, using Bland's rule so that degenerate vertices cannot
  cycle.

Both keep the factorisation J^T N_A = [R; 0] of the active normals N_A
(J = L^-T for G = L L^T, orthogonal for the LP), updated by Givens rotations.
Every routine writes into caller-owned scratch arrays and allocates nothing, and
is inlined into its caller (``inline="always"``): a call would count a
reference on each array it binds, and would hide from the compiler the sizes
of the work arrays, which the specialised pose solve knows at compile time.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit

# the outcome codes of the solvers (the ``status`` of :mod:`wrenchset.distribution.native`)
from ..status import INFEASIBLE, INFEASIBLE_BOUNDS, INVALID, OPTIMAL, SAG_LIMIT, SINGULAR, SOLVER_ERROR  # noqa: F401

# Relative size under which a vector is numerically zero against its scale.
_TINY = 1e-13


@njit(inline="always")
def null_space(U, b, perm, X, ratio, big, factor, pivot, mask, lanes) -> None:
    """Solutions of ``W t = r`` and bases of ker W at a group of poses, one per lane.

    Gaussian elimination on W (n x m) with column pivoting (the LU
    factorisation of W^T with partial pivoting) picks n basic cables B and
    leaves the d = m - n others free: with W P = [B N], every solution is
    t = P ([B^-1 r; 0] + [-B^-1 N; I] y), y being the forces of the free
    cables.  Row k's pivot is its largest entry among the cables not yet
    basic (the first of equal ones), and the free cables come in increasing
    order.

    For lane l, on entry ``U[:, :, l]`` holds W and ``b[:, l]`` holds r (both
    overwritten).  On return ``perm[:, l]`` lists the basic cables, in pivot
    order, then the free ones; ``X[:, 0, l]`` = B^-1 r and ``X[:, 1:, l]`` =
    -B^-1 N (:func:`scatter_null_space` makes t0 and Z of them); and
    ``ratio[l]`` is the Hadamard ratio of the basis, |det B| / prod_k
    ||W_k,:|| in [0, 1] (zero: W is rank-deficient; X is then undefined).
    ``big``, ``factor`` (L,), ``pivot`` (L,) int64 and ``mask`` (m, L) are
    scratch; ``lanes`` is L (a compile-time constant for a single pose).

    The lanes are the innermost index of every array and every lane goes
    through the same operations, so that the compiler vectorises the loops
    over lanes.  The pivot chain of one pose is a sequence of dependent
    searches, divisions and products whose latency a pose alone cannot
    hide; the poses of a group fill each other's waits.  The columns stay in
    place (a basic cable is masked out of the later searches and every row
    update runs over all m columns), so that no store goes to an address
    known only at run time.
    """
    n, m = U.shape[0], U.shape[1]
    d = m - n
    for l in range(lanes):
        ratio[l] = 1.0  # the product of the squared row norms, then its inverse square root
    for k in range(n):
        for l in range(lanes):
            big[l] = 0.0
        for i in range(m):
            for l in range(lanes):
                big[l] += U[k, i, l] * U[k, i, l]
        for l in range(lanes):
            ratio[l] *= big[l]
    for l in range(lanes):
        ratio[l] = 1.0 / np.sqrt(ratio[l])  # inf for a zero row, whose zero pivot then zeroes it
    for j in range(m):
        for l in range(lanes):
            mask[j, l] = 1.0
    for k in range(n):
        for l in range(lanes):
            big[l] = 0.0
            pivot[l] = 0
        for j in range(m):
            for l in range(lanes):
                a = abs(U[k, j, l]) * mask[j, l]
                take = a > big[l]
                big[l] = a if take else big[l]
                pivot[l] = j if take else pivot[l]
        for l in range(lanes):
            ratio[l] = ratio[l] * big[l] if big[l] > 0.0 else 0.0
            mask[pivot[l], l] = 0.0
            perm[k, l] = pivot[l]
            factor[l] = 1.0 / U[k, pivot[l], l]
        for i in range(k + 1, n):
            for l in range(lanes):
                big[l] = U[i, pivot[l], l] * factor[l]
            for j in range(m):
                for l in range(lanes):
                    U[i, j, l] -= big[l] * U[k, j, l]
            for l in range(lanes):
                b[i, l] -= big[l] * b[k, l]
    for l in range(lanes):
        free = n
        for j in range(m):
            # free < m: a lane with a zero pivot (ratio 0) may have chosen the same cable twice
            if mask[j, l] != 0.0 and free < m:
                perm[free, l] = j
                free += 1
    # B^-1 [r, -N] by back substitution on U, triangular in the columns perm[:n]
    for k in range(n):
        for l in range(lanes):
            X[k, 0, l] = b[k, l]
        for j in range(d):
            for l in range(lanes):
                X[k, j + 1, l] = -U[k, perm[n + j, l], l]
    for k in range(n - 1, -1, -1):
        for l in range(lanes):
            factor[l] = 1.0 / U[k, perm[k, l], l]
        for i in range(k + 1, n):
            for l in range(lanes):
                big[l] = U[k, perm[i, l], l]
            for j in range(d + 1):
                for l in range(lanes):
                    X[k, j, l] -= big[l] * X[i, j, l]
        for j in range(d + 1):
            for l in range(lanes):
                X[k, j, l] *= factor[l]


@njit(inline="always")
def scatter_null_space(perm, X, l, Z, t0) -> None:
    """t0 (m,) and Z (m, d) of lane ``l`` of :func:`null_space`: a solution of
    W t = r and a basis of ker W, every solution being t0 + Z y.
    """
    m, d = Z.shape
    n = m - d
    for k in range(n):
        t0[perm[k, l]] = X[k, 0, l]
        for j in range(d):
            Z[perm[k, l], j] = X[k, j + 1, l]
    for k in range(d):
        t0[perm[n + k, l]] = 0.0
        for j in range(d):
            Z[perm[n + k, l], j] = 1.0 if j == k else 0.0


@njit(inline="always")
def reduced_objective(Z, t0, h, g, G, a) -> None:
    """G = Z^T diag(h) Z and a = Z^T (h t0 + g): the objective in y."""
    m, d = Z.shape
    for k in range(d):
        acc = 0.0
        for i in range(m):
            acc += Z[i, k] * (h[i] * t0[i] + g[i])
        a[k] = acc
        for l in range(k + 1):
            acc = 0.0
            for i in range(m):
                acc += Z[i, k] * h[i] * Z[i, l]
            G[k, l] = acc
            G[l, k] = acc


@njit(inline="always")
def inverse_cholesky(G, J, pivot_rtol) -> bool:
    """J = L^-T for G = L L^T (d x d), L written into the lower triangle of G.

    Returns False when a pivot is below ``pivot_rtol`` times the largest
    diagonal entry: G is singular for the purpose of the solve.
    """
    d = G.shape[0]
    big = 0.0
    for k in range(d):
        big = max(big, G[k, k])
    floor = pivot_rtol * big
    for j in range(d):
        acc = G[j, j]
        for k in range(j):
            acc -= G[j, k] * G[j, k]
        if not acc > floor:
            return False
        G[j, j] = np.sqrt(acc)
        for i in range(j + 1, d):
            acc = G[i, j]
            for k in range(j):
                acc -= G[i, k] * G[j, k]
            G[i, j] = acc / G[j, j]
    # L^T J = I column by column (J upper triangular)
    for j in range(d):
        for i in range(d - 1, -1, -1):
            acc = 1.0 if i == j else 0.0
            for k in range(i + 1, d):
                acc -= G[k, i] * J[k, j]
            J[i, j] = acc / G[i, i]
    return True


@njit(inline="always")
def _forces(Z, t0, y, t) -> None:
    """t = t0 + Z y."""
    m, d = Z.shape
    for i in range(m):
        acc = t0[i]
        for k in range(d):
            acc += Z[i, k] * y[k]
        t[i] = acc


@njit(inline="always")
def _normal_in_j(Z, J, j, dv) -> None:
    """dv = J^T n_j for constraint j (n_j = +-Z_i)."""
    d = J.shape[0]
    i = j >> 1
    sign = 1.0 if (j & 1) == 0 else -1.0
    for k in range(d):
        acc = 0.0
        for l in range(d):
            acc += J[l, k] * Z[i, l]
        dv[k] = sign * acc


@njit(inline="always")
def _rotate_columns(J, k, cs, sn) -> None:
    for l in range(J.shape[0]):
        x, y = J[l, k], J[l, k + 1]
        J[l, k] = cs * x + sn * y
        J[l, k + 1] = cs * y - sn * x


@njit(inline="always")
def _add_active(J, R, dv, q) -> None:
    """Append the constraint whose J^T n is ``dv`` as active column q."""
    d = J.shape[0]
    for k in range(d - 1, q, -1):
        b = dv[k]
        if b == 0.0:
            continue
        a = dv[k - 1]
        rad = np.hypot(a, b)
        cs, sn = a / rad, b / rad
        dv[k - 1] = rad
        dv[k] = 0.0
        _rotate_columns(J, k - 1, cs, sn)
    for k in range(q + 1):
        R[k, q] = dv[k]


@njit(inline="always")
def _drop_active(J, R, active, u, in_set, k, q) -> None:
    """Remove active column k of q, restoring R to triangular form."""
    in_set[active[k]] = 0
    for j in range(k, q - 1):
        active[j] = active[j + 1]
        u[j] = u[j + 1]
        for i in range(j + 2):
            R[i, j] = R[i, j + 1]
    for j in range(k, q - 1):
        a, b = R[j, j], R[j + 1, j]
        if b == 0.0:
            continue
        rad = np.hypot(a, b)
        cs, sn = a / rad, b / rad
        for col in range(j, q - 1):
            x, y = R[j, col], R[j + 1, col]
            R[j, col] = cs * x + sn * y
            R[j + 1, col] = cs * y - sn * x
        R[j + 1, j] = 0.0
        _rotate_columns(J, j, cs, sn)


@njit(inline="always")
def dual_active_set(Z, t0, lo, hi, J, R, y, t, dv, z, r, u, active, in_set, feas_tol, max_iter):
    """Goldfarb-Idnani from the unconstrained minimum y (with its J = L^-T).

    Returns ``(status, q, iterations)``: OPTIMAL with the q active
    constraints in ``active[:q]`` and their multipliers in ``u[:q]``,
    INFEASIBLE when a violated bound cannot be satisfied together with the
    active ones (no t satisfies the bounds), or SOLVER_ERROR at the iteration
    cap.  A bound counts as violated when its slack is below ``-feas_tol``
    [N].  ``t`` ends as t0 + Z y.
    """
    m, d = Z.shape
    for j in range(2 * m):
        in_set[j] = 0
    q = 0
    it = 0
    while True:
        _forces(Z, t0, y, t)
        p = -1
        worst = -feas_tol
        for i in range(m):
            below = t[i] - lo[i]
            if below < worst and in_set[2 * i] == 0:
                worst = below
                p = 2 * i
            above = hi[i] - t[i]
            if above < worst and in_set[2 * i + 1] == 0:
                worst = above
                p = 2 * i + 1
        if p < 0:
            return OPTIMAL, q, it
        slack_p = worst
        u_p = 0.0
        while True:
            it += 1
            if it > max_iter:
                return SOLVER_ERROR, q, it
            _normal_in_j(Z, J, p, dv)
            free2 = 0.0
            total2 = 0.0
            for k in range(d):
                total2 += dv[k] * dv[k]
                if k >= q:
                    free2 += dv[k] * dv[k]
            for l in range(d):
                acc = 0.0
                for k in range(q, d):
                    acc += J[l, k] * dv[k]
                z[l] = acc
            for k in range(q - 1, -1, -1):
                acc = dv[k]
                for j in range(k + 1, q):
                    acc -= R[k, j] * r[j]
                r[k] = acc / R[k, k]
            step_dual = np.inf
            drop = -1
            for k in range(q):
                if r[k] > 0.0 and u[k] / r[k] < step_dual:
                    step_dual, drop = u[k] / r[k], k
            full = free2 > _TINY * _TINY * total2
            step_primal = -slack_p / free2 if full else np.inf
            if not full and drop < 0:
                return INFEASIBLE, q, it
            step = min(step_dual, step_primal)
            for k in range(q):
                u[k] -= step * r[k]
            u_p += step
            if full:
                for l in range(d):
                    y[l] += step * z[l]
                slack_p += step * free2
            if full and step_primal <= step_dual:
                _add_active(J, R, dv, q)
                active[q] = p
                u[q] = u_p
                in_set[p] = 1
                q += 1
                break
            _drop_active(J, R, active, u, in_set, drop, q)
            q -= 1


@njit
def primal_lp_pass(Z, t0, lo, hi, a, J, R, y, t, dv, z, r, u, active, in_set, q, max_iter):
    """Minimise a^T y from the feasible y with active set ``active[:q]`` and
    orthogonal J (J^T N_A = [R; 0]), moving along the projected descent
    direction to the blocking bound and, where the projected gradient
    vanishes, releasing the active bound of smallest index among those with a
    negative multiplier (Bland's rule: no cycling at degenerate vertices).

    Returns ``(status, q, iterations)``; SOLVER_ERROR for an unbounded
    direction (impossible with finite lower bounds and a cost >= 0) or at the
    iteration cap.
    """
    m, d = Z.shape
    anorm2 = 0.0
    for k in range(d):
        anorm2 += a[k] * a[k]
    lam_floor = -_TINY * np.sqrt(anorm2)
    it = 0
    while True:
        it += 1
        if it > max_iter:
            return SOLVER_ERROR, q, it
        _forces(Z, t0, y, t)
        for k in range(d):
            acc = 0.0
            for l in range(d):
                acc += J[l, k] * a[l]
            dv[k] = acc  # J^T a
        free2 = 0.0
        for k in range(q, d):
            free2 += dv[k] * dv[k]
        if free2 > _TINY * _TINY * anorm2:
            for l in range(d):
                acc = 0.0
                for k in range(q, d):
                    acc -= J[l, k] * dv[k]
                z[l] = acc
            best = np.inf
            block = -1
            for i in range(m):
                rate = 0.0
                for k in range(d):
                    rate += Z[i, k] * z[k]
                if rate < 0.0 and in_set[2 * i] == 0:
                    step = max(t[i] - lo[i], 0.0) / -rate
                    if step < best:
                        best, block = step, 2 * i
                elif rate > 0.0 and in_set[2 * i + 1] == 0:
                    step = max(hi[i] - t[i], 0.0) / rate
                    if step < best:
                        best, block = step, 2 * i + 1
            if block < 0:
                return SOLVER_ERROR, q, it
            for l in range(d):
                y[l] += best * z[l]
            _normal_in_j(Z, J, block, dv)
            _add_active(J, R, dv, q)
            active[q] = block
            u[q] = 0.0
            in_set[block] = 1
            q += 1
            continue
        for k in range(q - 1, -1, -1):
            acc = dv[k]
            for j in range(k + 1, q):
                acc -= R[k, j] * r[j]
            r[k] = acc / R[k, k]
        drop = -1
        for k in range(q):
            u[k] = r[k]
            if r[k] < lam_floor and (drop < 0 or active[k] < active[drop]):
                drop = k
        if drop < 0:
            _forces(Z, t0, y, t)
            return OPTIMAL, q, it
        _drop_active(J, R, active, u, in_set, drop, q)
        q -= 1
