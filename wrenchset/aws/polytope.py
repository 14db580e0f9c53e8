"""Polytopes given by halfspaces ``{x : A x <= d}``: their largest inscribed ball.

:func:`chebyshev_center` finds an interior point of a polytope and says
whether it is empty or flat; :mod:`wrenchset.aws.mesh` meshes slices of the
available wrench set about it.
"""

from __future__ import annotations

from ctypes import c_int

import numpy as np
from scipy.optimize import linprog

__all__ = ["chebyshev_center"]


def chebyshev_center(normals: np.ndarray, offsets: np.ndarray) -> tuple[np.ndarray, float]:
    """Centre and radius of the largest ball in ``{x : normals x <= offsets}``.

    Parameters
    ----------
    normals : ndarray (K, d)
        Rows of the halfspaces (any scale; zero rows are not allowed).
    offsets : ndarray (K,)

    Returns
    -------
    center : ndarray (d,)
    radius : float
        Negative when the set is empty (then minus the smallest uniform
        relaxation that would make it non-empty), zero when it is flat.

    Notes
    -----
    The linear program ``max r  s.t.  a_k . x + r |a_k| <= d_k`` is solved
    with DAQP (tens of microseconds for the sizes met here) when it is
    installed (the ``[solvers]`` extra), and with HiGHS if it is not or if
    DAQP reports a failure.
    """
    A = np.asarray(normals, dtype=float)
    d = np.asarray(offsets, dtype=float)
    scale = np.linalg.norm(A, axis=1)
    A, d = A / scale[:, None], d / scale
    K, dim = A.shape
    lp = np.hstack([A, np.ones((K, 1))])
    cost = np.zeros(dim + 1)
    cost[-1] = -1.0
    daqp = _daqp()
    if daqp is not None:
        inf = 1e30  # DAQP's "no bound"
        x, _, flag, _ = daqp.solve(np.zeros((dim + 1, dim + 1)), cost, lp, np.r_[np.full(dim + 1, inf), d],
                                   np.r_[np.full(dim + 1, -inf), np.full(K, -inf)],
                                   np.zeros(dim + 1 + K, dtype=c_int))
        if flag > 0:
            return np.asarray(x[:dim]), float(x[dim])
    res = linprog(cost, A_ub=lp, b_ub=d, bounds=[(None, None)] * (dim + 1), method="highs")
    return res.x[:dim], float(res.x[dim])


def _daqp():
    """The daqp module, or None when it is not installed (HiGHS then solves the same LPs, slower)."""
    try:
        import daqp
    except ImportError:
        return None
    return daqp
