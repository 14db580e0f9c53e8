"""The per-pose kernels that every batch kernel shares: rotation, chords, W_u and f_cab, residual.

One implementation of each step of a pose's statics, called by the square
statics (:mod:`wrenchset.statics`), the bounds (:mod:`wrenchset.bounds`),
the tension distribution (:mod:`wrenchset.distribution.native`) and the
capacity margin (:mod:`wrenchset.aws.margin_kernel`):

* :func:`rotation_into`: Q = Rz(yaw) Ry(pitch) Rx(roll);
* :func:`pose_chords`: the arms Q b_i and the chords B_i - A_i (Eq 19);
* :func:`chord_frame`: the chord length L_i, cos and sin of beta_0,i;
* :func:`columns_into`: the unit-chord columns of W_u = W_x diag(cos beta_0)
  (Eqs 20, 24) and the weight wrench f_cab of the cables (Eqs 21, 25);
* :func:`balance_residual`: the relative residual of Eq 22 at a group of
  poses.

They write into arrays the caller owns and allocate nothing.  This module
imports nothing else of wrenchset, so that every module above can use it.
"""

from __future__ import annotations

import numpy as np

from ._jit import njit

__all__ = ["balance_residual", "chord_frame", "columns_into", "columns_into_inlined", "finite_pose_and_wrench",
           "pose_chords", "rotation_into"]


@njit
def rotation_into(roll: float, pitch: float, yaw: float, R: np.ndarray) -> None:
    """Write ``Rz(yaw) Ry(pitch) Rx(roll)`` into the 3x3 array R (the one
    implementation of the convention, shared by the compiled kernels).
    """
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    R[0, 0] = cy * cp
    R[0, 1] = cy * sp * sr - sy * cr
    R[0, 2] = cy * sp * cr + sy * sr
    R[1, 0] = sy * cp
    R[1, 1] = sy * sp * sr + cy * cr
    R[1, 2] = sy * sp * cr - cy * sr
    R[2, 0] = -sp
    R[2, 1] = cp * sr
    R[2, 2] = cp * cr


@njit
def pose_chords(position, rpy, anchors, attachments, R, arm, chord) -> None:
    """Fill R = Q, arm[i] = Q b_i and chord[i] = B_i - A_i [m] for one pose (position (3,), rpy (3,))."""
    rotation_into(rpy[0], rpy[1], rpy[2], R)
    for i in range(arm.shape[0]):
        for k in range(3):
            arm[i, k] = R[k, 0] * attachments[i, 0] + R[k, 1] * attachments[i, 1] + R[k, 2] * attachments[i, 2]
            chord[i, k] = position[k] + arm[i, k] - anchors[i, k]


@njit(inline="always")
def chord_frame(dx, dy, dz):
    """(L [m], cos beta_0, sin beta_0) of the chord (dx, dy, dz); NaN cosines for a zero chord.

    Inlined: a scalar helper on the path of every cable of every pose.
    """
    span = np.sqrt(dx * dx + dy * dy)
    length = np.sqrt(span * span + dz * dz)
    inv = 1.0 / length  # one division, not two; a zero chord gives 0 * inf = NaN
    return length, span * inv, dz * inv


@njit
def columns_into(arm, chord, w, rows, W, fcab, L, c, s) -> None:
    """The unit-chord columns W (n, m) of one pose, its f_cab (n,) and the chords' L, c, s (m,).

    Column i is ``[e_i; Q b_i x e_i]`` with e_i the unit chord, in the rows
    ``rows`` (n,) of the 6-D wrench [Fx, Fy, Fz, Mx, My, Mz]; f_cab =
    sum_i (0, 0, h_i, arm_y h_i, -arm_x h_i, 0) with h_i = rho_i g L_i / 2
    (``w`` (m,) [N/m]), Eqs 21 and 25.  The right-hand side of Eq 22 in
    chord forces is f_e - f_cab.
    """
    m, n = W.shape[1], W.shape[0]
    for r in range(n):
        fcab[r] = 0.0
    for i in range(m):
        dx, dy, dz = chord[i, 0], chord[i, 1], chord[i, 2]
        ax, ay, az = arm[i, 0], arm[i, 1], arm[i, 2]
        length, ci, si = chord_frame(dx, dy, dz)
        inv = 1.0 / length
        ex, ey, ez = dx * inv, dy * inv, dz * inv
        h = 0.5 * w[i] * length
        L[i], c[i], s[i] = length, ci, si
        if n == 6:  # rows 0 ... 5 (the one 6-DOF motion, 'spatial'), without the look-up
            W[0, i], W[1, i], W[2, i] = ex, ey, ez
            W[3, i], W[4, i], W[5, i] = ay * ez - az * ey, az * ex - ax * ez, ax * ey - ay * ex
            fcab[2] += h
            fcab[3] += ay * h
            fcab[4] -= ax * h
            continue
        # Tuples, not arrays: no allocation per pose.
        col = (ex, ey, ez, ay * ez - az * ey, az * ex - ax * ez, ax * ey - ay * ex)
        weight_wrench = (0.0, 0.0, h, ay * h, -ax * h, 0.0)
        for r in range(n):
            W[r, i] = col[rows[r]]
            fcab[r] += weight_wrench[rows[r]]


#: :func:`columns_into` inlined where it is called at every pose: as a call it counts a reference on
#: each of its nine arrays, and hides from a kernel compiled for m and n the sizes of its loops
columns_into_inlined = njit(columns_into, inline="always")


@njit(inline="always")
def balance_residual(W, t, rhs, fe, out, lanes) -> None:
    """|W t - rhs|_inf over the largest term of the balance, at a group of poses, one per lane.

    ``W`` (n, m, L), ``t`` (m, L), ``rhs = f_e - f_cab`` and ``fe`` (n, L);
    the terms are f_e, f_cab and each W[:, i] t_i.  Writes the residuals to
    ``out[0]``; ``out`` (2, L) holds the scale in its second row.  ``lanes``
    is L.  Each row's sum and largest term run in registers, apart from the
    other rows' and lanes': short chains of dependent operations that the
    processor overlaps.
    """
    n, m = W.shape[0], W.shape[1]
    for l in range(lanes):
        out[1, l] = 1e-300
        out[0, l] = 0.0
    for r in range(n):
        for l in range(lanes):
            acc = -rhs[r, l]
            scale = max(abs(fe[r, l]), abs(fe[r, l] - rhs[r, l]))
            for i in range(m):
                term = W[r, i, l] * t[i, l]
                acc += term
                scale = max(scale, abs(term))
            out[1, l] = max(out[1, l], scale)
            out[0, l] = max(out[0, l], abs(acc))
    for l in range(lanes):
        out[0, l] /= out[1, l]


@njit(inline="always")
def finite_pose_and_wrench(pose, wrench) -> bool:
    """True when the six numbers of ``pose`` and every entry of ``wrench`` (n,) are finite."""
    for k in range(6):
        if not np.isfinite(pose[k]):
            return False
    for k in range(wrench.shape[0]):
        if not np.isfinite(wrench[k]):
            return False
    return True
