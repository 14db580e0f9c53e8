"""Small dense linear algebra for compiled per-pose kernels.

LAPACK through ``np.linalg`` allocates and dispatches on every call, which
costs more than the arithmetic for the 3x3 and 6x6 systems solved once per
pose inside the batched kernels; these allocation-free routines are used there
instead.  Outside compiled kernels, use numpy.
"""

from __future__ import annotations

import numpy as np

from ._jit import njit

__all__ = ["lu_solve_inplace"]


@njit
def lu_solve_inplace(A: np.ndarray, b: np.ndarray) -> float:
    """Solve ``A x = b`` by Gaussian elimination with partial pivoting.

    ``A`` (n, n) is destroyed and ``b`` (n,) is overwritten with x.  Returns
    the Hadamard ratio |det A| / prod_j ||A[:, j]||, in [0, 1]: zero for a
    singular matrix, one for orthogonal columns.  When it is zero, ``b`` is
    left undefined.
    """
    n = A.shape[0]
    ratio = 1.0
    for j in range(n):
        norm = 0.0
        for i in range(n):
            norm += A[i, j] * A[i, j]
        if norm == 0.0:
            return 0.0
        ratio /= np.sqrt(norm)
    for k in range(n):
        piv = k
        big = abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > big:
                big = abs(A[i, k])
                piv = i
        if big == 0.0:
            return 0.0
        if piv != k:
            for j in range(n):
                A[k, j], A[piv, j] = A[piv, j], A[k, j]
            b[k], b[piv] = b[piv], b[k]
        ratio *= big
        inv = 1.0 / A[k, k]
        for i in range(k + 1, n):
            f = A[i, k] * inv
            if f != 0.0:
                for j in range(k + 1, n):
                    A[i, j] -= f * A[k, j]
                b[i] -= f * b[k]
    for k in range(n - 1, -1, -1):
        acc = b[k]
        for j in range(k + 1, n):
            acc -= A[k, j] * b[j]
        b[k] = acc / A[k, k]
    return ratio
