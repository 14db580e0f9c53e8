"""One pose's distribution problem, built by one compiled call into buffers made once.

The general-purpose backends (cvxpy, qpsolvers) solve a QP/LP per pose
(:class:`~wrenchset.distribution.objectives.PoseProgram`).  Built through the
batched numpy API (:meth:`~wrenchset.distribution.problem.DistributionProblem.program`)
one pose's data costs hundreds of microseconds of array set-up, far more
than a small dense solver such as DAQP takes to solve it.  :class:`PoseData`
builds the same program with :func:`pose_program_into`, one compiled call
that runs the per-pose kernels shared by the batched paths
(:func:`~wrenchset.pose_core.pose_chords`, :func:`~wrenchset.pose_core.columns_into`,
:func:`~wrenchset.bounds.cable_bounds_into`) and writes W_u, f_e - f_cab,
the chord-force bounds, cos(beta_0) and the scaled program into buffers
allocated once; :func:`pose_solution_into` turns the solver's answer into
chord forces, tau_x, the active bounds and the equilibrium residual.

The arithmetic is that of the batched path (the scale, the objective's
terms, the rank test of :func:`~wrenchset.distribution.backends.per_pose.rank_ratio`,
the residual of :func:`~wrenchset.statics.equilibrium_residual`, the active
bounds of the result), so the two give the same program up to rounding.
"""

from __future__ import annotations

import numpy as np

from .._jit import bound_call, njit
from ..bounds import cable_bounds_into
from ..exceptions import DistributionError, PoseError
from ..pose_core import columns_into, finite_pose_and_wrench, pose_chords
from ..robot import Robot
from ..status import INFEASIBLE, OK, OPTIMAL, SINGULAR
from ..tolerances import tol
from .native_layout import TAIL, model_arrays, tail_index, take
from .native_pose import pack_model
from .objectives import OBJECTIVES, PoseProgram

__all__ = ["PoseData", "pose_program_into", "pose_solution_into"]

#: what the build of a pose returns: the DistributionStatus it has if it goes no further (an empty
#: bound, a singular W_u), OPTIMAL when it is ready for the solver, or -1 (a bad argument)
READY, EMPTY_BOUNDS, BAD_INPUT = OPTIMAL, INFEASIBLE, -1


@njit
def _hadamard_ratio(W, gram):
    """sqrt(det(W W^T)) / prod_r |W[r]| of W (n, m), in [0, 1]; ``gram`` (n, n) is scratch.

    The determinant by Gaussian elimination with partial pivoting, as LAPACK's
    LU behind ``np.linalg.det`` in
    :func:`~wrenchset.distribution.backends.per_pose.rank_ratio`.
    """
    n, m = W.shape
    norms = 1.0
    for r in range(n):
        for k in range(r + 1):
            acc = 0.0
            for i in range(m):
                acc += W[r, i] * W[k, i]
            gram[r, k] = acc
            gram[k, r] = acc
        norms *= np.sqrt(gram[r, r])
    if not norms > 0.0:
        return 0.0
    det = 1.0
    for k in range(n):
        piv = k
        big = abs(gram[k, k])
        for r in range(k + 1, n):
            if abs(gram[r, k]) > big:
                big = abs(gram[r, k])
                piv = r
        if big == 0.0:
            return 0.0
        if piv != k:
            det = -det
            for j in range(n):
                gram[k, j], gram[piv, j] = gram[piv, j], gram[k, j]
        det *= gram[k, k]
        inv = 1.0 / gram[k, k]
        for r in range(k + 1, n):
            f = gram[r, k] * inv
            for j in range(k + 1, n):
                gram[r, j] -= f * gram[k, j]
    return np.sqrt(max(det, 0.0)) / norms


def data_size(m: int, n: int) -> int:
    """Length of the ``data`` buffer of :func:`pose_program_into` for m cables and n DOF."""
    return n * m + m * m + 4 * n + 8 * m + 1


@njit
def _views(data, m, n):
    """The arrays of the ``data`` buffer of :func:`pose_program_into`, as views (see its layout).

    Plain slices, so that the Python function (``py_func``) gives numpy the same views.
    """
    o_rhs = n * m
    o_fe = o_rhs + n
    o_c = o_fe + n
    o_lo_t = o_c + m
    o_hi_t = o_lo_t + m
    o_H = o_hi_t + m
    o_P = o_H + m * m
    o_q = o_P + m
    o_lo = o_q + m
    o_hi = o_lo + m + n  # after lo, the n entries of -1e30
    o_b = o_hi + m
    W, rhs, fe, c = data[:o_rhs], data[o_rhs:o_fe], data[o_fe:o_c], data[o_c:o_lo_t]
    t_lo, t_hi, H, hess = data[o_lo_t:o_hi_t], data[o_hi_t:o_H], data[o_H:o_P], data[o_P:o_q]
    grad, lo, hi, b = data[o_q:o_lo], data[o_lo:o_lo + m], data[o_hi:o_b], data[o_b:o_b + n]
    return W.reshape((n, m)), rhs, fe, c, t_lo, t_hi, H.reshape((m, m)), hess, grad, lo, hi, b


@njit(nogil=True)
def pose_program_into(pose, wrench, model, rows, work, data, code):
    """The QP/LP of one pose, written into ``data``; returns what to do with it.

    Parameters
    ----------
    pose : float64 (6,)
        [m, rad] x, y, z, roll, pitch, yaw.
    wrench : float64 (n,)
        [N, N m] wrench applied at O_B besides gravity, in the robot's rows.
    model : float64 (7 m + 7,)
        Anchors (3m), attachments (3m), rho g (m), tension_min, tension_max,
        min-norm weights and reference (m each; NaN: the middle of the
        bounds), centre of mass (3), then the weight of platform and payload
        [N], validity k, objective (index in
        :data:`~wrenchset.distribution.objectives.OBJECTIVES`) and the
        singular tolerance.
    rows : int64 (n,)
        The robot's wrench rows.
    work : float64 (9 + 8 m + n^2,)
        Scratch: R, arm, chord, L, sin(beta_0) and the Gram matrix of W_u.
    data : float64 (:func:`data_size`,)
        Receives, in order: W_u (n, m), f_e - f_cab (n,) and f_e (n,)
        [N, N m], cos(beta_0) (m,), t_lo and t_hi (m,) [N], then the program
        in u = t / scale (:class:`~wrenchset.distribution.objectives.PoseProgram`):
        the dense Hessian (m, m), its diagonal P and q (m,), lo (m,), n
        entries left as they are (-1e30 in :class:`PoseData`), hi (m,), b
        (n,), and last the scale [N].  lo, -1e30, hi, b in a row are DAQP's
        lower and upper bounds of the box and the equalities.
    code : int8 (m,)
        Receives each cable's :class:`~wrenchset.bounds.BoundCode`.

    Returns
    -------
    int
        0: the program is ready for the solver; 1: some cable has empty
        bounds (``code``); 2: W_u is rank-deficient; -1: the pose or the
        wrench has a non-finite value (nothing written).
    """
    if not finite_pose_and_wrench(pose, wrench):
        return BAD_INPUT
    m, n = code.shape[0], rows.shape[0]
    anchors, attachments, w, tension_min, tension_max, weights, ref, com, o = model_arrays(model, m)
    weight, objective, singular_tol = model[o + TAIL.weight], model[o + TAIL.objective], model[o + TAIL.singular]
    limits = (model[o + TAIL.validity_k], model[o + TAIL.sag_q])
    o = 0
    R, o = take(work, o, 9)
    arm, o = take(work, o, 3 * m)
    chord, o = take(work, o, 3 * m)
    L, o = take(work, o, m)
    s, o = take(work, o, m)
    gram, o = take(work, o, n * n)
    fcab, o = take(work, o, n)
    W, rhs, fe, c, t_lo, t_hi, H, hess, grad, lo, hi, b = _views(data, m, n)
    R2, arm2, chord2 = R.reshape((3, 3)), arm.reshape((m, 3)), chord.reshape((m, 3))
    pose_chords(pose[:3], pose[3:], anchors, attachments, R2, arm2, chord2)
    # f_e as external_wrench makes it: [0, 0, -weight] at Q com, then the applied wrench
    fz = -weight
    ax = R2[0, 0] * com[0] + R2[0, 1] * com[1] + R2[0, 2] * com[2]
    ay = R2[1, 0] * com[0] + R2[1, 1] * com[1] + R2[1, 2] * com[2]
    for k in range(n):
        row = rows[k]
        g = fz if row == 2 else (ay * fz if row == 3 else (-ax * fz if row == 4 else 0.0))
        fe[k] = g + wrench[k]
    columns_into(arm2, chord2, w, rows, W, fcab, L, c, s)
    for k in range(n):
        rhs[k] = fe[k] - fcab[k]
    cable_bounds_into(L, c, s, w, tension_min, tension_max, limits, t_lo, t_hi, code)
    for i in range(m):
        if code[i] != OK:
            return EMPTY_BOUNDS
    if not _hadamard_ratio(W, gram.reshape((n, n))) >= singular_tol:
        return SINGULAR
    # the force unit of the solver's variables, as DistributionProblem.program chooses it
    scale = 1.0
    for k in range(n):
        scale = max(scale, abs(rhs[k]))
    for i in range(m):
        scale = max(scale, t_lo[i])
    for k in range(n):
        b[k] = rhs[k] / scale
    for i in range(m):
        lo[i] = t_lo[i] / scale
        hi[i] = t_hi[i] / scale
        if objective == 0:  # min-norm, the terms of PoseProgram.build
            r = ref[i] if not np.isnan(ref[i]) else c[i] * 0.5 * (t_lo[i] + t_hi[i])
            hess[i] = 2.0 * weights[i] * c[i] * c[i]
            grad[i] = -2.0 * weights[i] * c[i] * r / scale
        elif objective == 1:  # min-sum
            hess[i] = 0.0
            grad[i] = c[i]
        else:  # min-max: the cost is the epigraph variable
            hess[i] = 0.0
            grad[i] = 0.0
        H[i, i] = hess[i]
    data[data.shape[0] - 1] = scale
    return READY


@njit(nogil=True)
def pose_solution_into(u, data, rows, active_tol, out, active):
    """Chord forces, tau_x, active bounds and residual of the solver's answer ``u`` (m or m + 1,).

    ``data`` is what :func:`pose_program_into` wrote and ``rows`` (n,) the
    robot's wrench rows; ``out`` (2, m) receives t and tau_x = t cos(beta_0)
    [N], ``active`` (m,) -1 / 0 / +1 where t is within ``active_tol`` times
    max(|t_hi|, 1) of t_lo / t_hi (the active bounds of the batched result).
    Returns the relative equilibrium residual of
    :func:`~wrenchset.statics.equilibrium_residual`, |W_u t + f_cab - f_e|_inf
    over the largest term of the balance; NaN when t is not finite.
    """
    m, n = out.shape[1], rows.shape[0]
    W, rhs, fe, c, t_lo, t_hi, _, _, _, _, _, _ = _views(data, m, n)
    scale = data[data.shape[0] - 1]
    finite = True
    for i in range(m):
        t = u[i] * scale
        out[0, i] = t
        out[1, i] = t * c[i]
        finite = finite and np.isfinite(t)
        room = active_tol * max(abs(t_hi[i]), 1.0)
        active[i] = -1 if t - t_lo[i] <= room else (1 if t_hi[i] - t <= room else 0)
    if not finite:
        return np.nan
    res = 0.0
    big = 2.2250738585072014e-308  # the smallest normal float, as equilibrium_residual
    for k in range(n):
        acc = -rhs[k]  # W t + f_cab - f_e = W t - (f_e - f_cab)
        big = max(big, abs(fe[k]), abs(fe[k] - rhs[k]))
        for i in range(m):
            acc += W[k, i] * out[0, i]
            big = max(big, abs(W[k, i]) * abs(out[0, i]))
        res = max(res, abs(acc))
    return res / big


class PoseData:
    """The program of one pose at a time for the per-pose backends, in buffers made once.

    Parameters
    ----------
    robot
        A robot with m >= n cables.
    objective : {"min-norm", "min-sum", "min-max"}
    weights, reference : ndarray (m,)
        min-norm weights w_i > 0 and reference on tau_x [N] (NaN: the middle
        of the bounds), already validated
        (:func:`~wrenchset.distribution.problem.objective_terms`).
    validity : float
        Factor k of Eq 13, 0 when off.
    payload : float
        [kg] payload at the centre of mass, already validated.

    Attributes
    ----------
    program : PoseProgram
        The pose's program.  Its arrays are views of the buffers that every
        :meth:`build` rewrites, and its ``scale`` is set by :meth:`build`.
    W, rhs, external, cos_beta, t_lo, t_hi : ndarray
        Views of the pose's W_u (n, m), f_e - f_cab and f_e (n,) [N, N m],
        cos(beta_0) and the chord-force bounds (m,) [N].
    hessian : ndarray (m, m)
        The dense Hessian diag(P) of the program.
    lower, upper : ndarray (m + n,)
        DAQP's bounds of the box and the equalities W u = b: [lo, -1e30]
        and [hi, b].
    code : ndarray (m,) int8
        The pose's :class:`~wrenchset.bounds.BoundCode` per cable.
    """

    def __init__(self, robot: Robot, objective: str, weights: np.ndarray, reference: np.ndarray, validity: float,
                 payload: float):
        m, n = robot.m, robot.n
        self.robot = robot
        self.model = pack_model(robot, OBJECTIVES.index(objective), np.asarray(weights, dtype=float),
                                np.asarray(reference, dtype=float), float(validity), 0.0)
        self.rows = np.array(robot.wrench_rows, dtype=np.int64)
        self.work = np.zeros(9 + 8 * m + n * n + n)
        self.data = np.zeros(data_size(m, n))
        self.code = np.zeros(m, dtype=np.int8)
        self._pose = np.zeros(6)
        self._zero_wrench = np.zeros(n)
        views = getattr(_views, "py_func", _views)(self.data, m, n)
        self.W, self.rhs, self.external, self.cos_beta, self.t_lo, self.t_hi, self.hessian = views[:7]
        hess, grad, lo, hi, b = views[7:]
        first = n * m + 2 * n + 5 * m + m * m  # where lo starts in the layout of _views
        self.lower = self.data[first:first + m + n]
        self.upper = self.data[first + m + n:first + 2 * (m + n)]
        self.lower[m:] = -1e30
        self.program = PoseProgram(objective, 1.0, self.W, b, lo, hi, self.cos_beta, hess, grad, np.zeros((0, m)),
                                   np.zeros(0), np.zeros((0, m)), np.zeros(0))
        self.set_payload(payload)
        self._build = bound_call(pose_program_into, (self._pose, self._zero_wrench, self.model, self.rows, self.work,
                                                self.data, self.code))
        self._finish = bound_call(pose_solution_into, (np.zeros(m), self.data, self.rows, 1e-7, np.zeros((2, m)),
                                                  np.zeros(m, dtype=np.int8)))

    def set_payload(self, payload: float) -> None:
        """[kg] the payload from the next :meth:`build` on (validated by the caller)."""
        self.model[tail_index(self.robot.m, "weight")] = \
            (self.robot.mass + float(payload)) * self.robot.gravity

    def build(self, pose, wrench=None) -> int:
        """Build the program of one pose.

        Parameters
        ----------
        pose : array_like (3,) or (6,)
            [m, rad] x, y, z and optionally roll, pitch, yaw.  A writable
            float64 ndarray of 6 is used as it is; anything else is copied.
        wrench : array_like (6,) or (n,), optional
            [N, N m] wrench applied at O_B besides gravity.

        Returns
        -------
        int
            0: ready for the solver; 1: some cable has empty bounds (see
            :attr:`code`); 2: W_u is rank-deficient.

        Raises
        ------
        DistributionError
            A pose of the wrong size.
        PoseError
            A wrench of the wrong size, a non-finite pose or wrench (the
            errors of the batched :func:`~wrenchset.distribution.distribute`).
        """
        p = self._as_pose(pose)
        w = self._as_wrench(wrench)
        status = self._build(p, w, self.model, self.rows, self.work, self.data, self.code)
        if status == BAD_INPUT:
            if not np.isfinite(p).all():
                raise PoseError(f"pose: non-finite value in {p.tolist()}")
            raise PoseError(f"wrench: non-finite value in {w.tolist()}")
        self.program.scale = float(self.data[-1])
        return status

    def finish(self, u: np.ndarray, out: np.ndarray, active: np.ndarray) -> float:
        """Chord forces and tau_x into ``out`` (2, m) [N], active bounds into ``active`` (m,) int8.

        ``u`` is the solver's answer in the program's variables, (m,) or
        (m + 1,) for min-max.  Returns the relative equilibrium residual (NaN
        when the answer is not finite).
        """
        if not (type(u) is np.ndarray and u.dtype == np.float64 and u.ndim == 1 and u.flags.c_contiguous
                and u.flags.writeable):
            u = np.array(u, dtype=np.float64).ravel()
        return self._finish(u, self.data, self.rows, tol.distribution_active, out, active)

    def _as_pose(self, pose) -> np.ndarray:
        if (type(pose) is np.ndarray and pose.shape == (6,) and pose.dtype == np.float64
                and pose.flags.c_contiguous and pose.flags.writeable):
            return pose  # the compiled call checks that it is finite
        try:
            p = np.asarray(pose, dtype=float).ravel()
        except (TypeError, ValueError):
            p = None
        if p is None or p.shape not in ((3,), (6,)):
            raise DistributionError(f"pose: expected 3 or 6 numbers (x, y, z [, roll, pitch, yaw]) [m, rad], "
                                    f"got {pose!r}")
        self._pose[:] = 0.0
        self._pose[: p.shape[0]] = p
        return self._pose

    def _as_wrench(self, wrench) -> np.ndarray:
        if wrench is None:
            return self._zero_wrench
        n = self.robot.n
        try:
            w = np.asarray(wrench, dtype=float).ravel()
        except (TypeError, ValueError):
            w = None
        if w is not None and w.shape == (6,) and n != 6:
            w = w[self.rows]
        if w is None or w.shape != (n,):
            raise PoseError(f"wrench: expected 6 or {n} numbers [N, N m], got {wrench!r}")
        return np.require(w, np.float64, ("C", "W"))  # the types the compiled call is bound to
