"""Compiled kernels of one pose of the available wrench set: its cables, its zonotope, the required set.

:func:`pose_cables` gives a pose's unit-chord wrench matrix W_u, f_cab and
chord-force bounds (the per-pose core of :mod:`wrenchset.pose_core` and
:func:`wrenchset.bounds.cable_bounds_into`); :func:`scaled_zonotope_into`
writes the AWS ``f_cab + W_u [t_lo, t_hi]`` as a centre and half-generators in
the tableau of :mod:`wrenchset.aws.tableau`, and :func:`required_into` the
required wrench set beside them.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from ..bounds import cable_bounds_into
from ..pose_core import columns_into, pose_chords

# OK is the BoundCode of a cable with feasible forces
from ..status import OK

__all__ = ["cable_scratch", "pose_aws", "pose_cables", "required_into", "scaled_zonotope_into"]


@njit
def pose_cables(position, rpy, anchors, attachments, w, tension_min, tension_max, limits, rows,
                R, arm, chord, W, fcab, L, c, s, t_lo, t_hi, code) -> bool:
    """One pose's unit-chord wrench matrix W (n, m), f_cab (n,), chords
    (L, cos and sin of beta_0) and chord-force bounds with their codes;
    False when some cable has no feasible force.
    """
    pose_chords(position, rpy, anchors, attachments, R, arm, chord)
    columns_into(arm, chord, w, rows, W, fcab, L, c, s)
    cable_bounds_into(L, c, s, w, tension_min, tension_max, limits, t_lo, t_hi, code)
    for i in range(code.shape[0]):
        if code[i] != OK:
            return False
    return True


@njit
def cable_scratch(m, n):
    """Work arrays of :func:`pose_cables`: R, arm, chord, W, f_cab, L, c, s, t_lo, t_hi, code."""
    return (np.empty((3, 3)), np.empty((m, 3)), np.empty((m, 3)), np.empty((n, m)), np.empty(n), np.empty(m),
            np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.zeros(m, dtype=np.int8))


@njit
def pose_aws(position, rpy, anchors, attachments, w, tension_min, tension_max, limits, rows):
    """W_u (n, m), f_cab (n,), cos(beta_0) (m,), t_lo, t_hi (m,) [N] and the
    bound codes (m,) of one pose (a scalar path: no thread start-up).
    """
    R, arm, chord, W, fcab, L, c, s, t_lo, t_hi, code = cable_scratch(anchors.shape[0], rows.shape[0])
    pose_cables(position, rpy, anchors, attachments, w, tension_min, tension_max, limits, rows,
                R, arm, chord, W, fcab, L, c, s, t_lo, t_hi, code)
    return W, fcab, c, t_lo, t_hi, code


@njit
def scaled_zonotope_into(W, fcab, t_lo, t_hi, dscale, X, hlen, active, centre) -> float:
    """The AWS in the scaled wrench space: unit directions X[:, :m], half-lengths
    hlen, which are non-zero (active) and the centre ``f_cab + W_u t_mid``;
    returns its size ``|c| + sum_i h_i``.
    """
    n, m = W.shape
    for r in range(n):
        centre[r] = fcab[r]
    total = 0.0
    for i in range(m):
        mid = 0.5 * (t_lo[i] + t_hi[i])
        nrm = 0.0
        for r in range(n):
            centre[r] += W[r, i] * mid
            v = dscale[r] * W[r, i]
            X[r, i] = v
            nrm += v * v
        nrm = np.sqrt(nrm)
        inv = 1.0 / nrm
        for r in range(n):
            X[r, i] *= inv
        hlen[i] = 0.5 * (t_hi[i] - t_lo[i]) * nrm
        active[i] = hlen[i] > 0.0
        total += hlen[i]
    cnorm = 0.0
    for r in range(n):
        centre[r] *= dscale[r]
        cnorm += centre[r] * centre[r]
    return np.sqrt(cnorm) + total


@njit
def required_into(R, rows, dscale, centre, req_centre, req_gens, req_verts, force_centre, force_gens, force_point,
                  X, col_d, w6) -> None:
    """Columns ``col_d ..`` of the tableau X: the scaled required set relative
    to the AWS centre (``r0 - c``), its generators (its own, then the forces
    at ``Q force_point``), its vertices, then the identity.  ``w6`` (6,) is
    work space for one wrench (an array, not a tuple: indexing a tuple by a
    variable can raise, and that path costs reference counts on every call).
    """
    n = rows.shape[0]
    kq = req_gens.shape[0]
    kf = force_gens.shape[0]
    col_q = col_d + 1
    col_v = col_q + kq + kf
    col_e = col_v + req_verts.shape[0]
    ax = R[0, 0] * force_point[0] + R[0, 1] * force_point[1] + R[0, 2] * force_point[2]
    ay = R[1, 0] * force_point[0] + R[1, 1] * force_point[1] + R[1, 2] * force_point[2]
    az = R[2, 0] * force_point[0] + R[2, 1] * force_point[1] + R[2, 2] * force_point[2]
    for g in range(kf + 1):
        if g == 0:
            fx, fy, fz = force_centre[0], force_centre[1], force_centre[2]
        else:
            fx, fy, fz = force_gens[g - 1, 0], force_gens[g - 1, 1], force_gens[g - 1, 2]
        w6[0], w6[1], w6[2] = fx, fy, fz
        w6[3], w6[4], w6[5] = ay * fz - az * fy, az * fx - ax * fz, ax * fy - ay * fx
        for r in range(n):
            if g == 0:
                X[r, col_d] = dscale[r] * (req_centre[r] + w6[rows[r]]) - centre[r]
            else:
                X[r, col_q + kq + g - 1] = dscale[r] * w6[rows[r]]
    for r in range(n):
        for q in range(kq):
            X[r, col_q + q] = dscale[r] * req_gens[q, r]
        for v in range(req_verts.shape[0]):
            X[r, col_v + v] = dscale[r] * req_verts[v, r]
        for e in range(n):
            X[r, col_e + e] = 1.0 if e == r else 0.0
