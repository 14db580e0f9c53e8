"""The objectives of the tension distribution, and their per-pose QP/LP data.

All of them are posed on the chord forces t (tau_x = t cos(beta_0), see
:mod:`wrenchset.cables.parabolic`), scaled by a force ``scale`` [N] so that
the solvers see numbers of order one: u = t / scale.

``min-norm``
    minimise sum_i w_i (tau_x,i - ref_i)^2; in u, 1/2 u^T P u + q^T u with
    P = 2 diag(w c^2), q = -2 w c ref / scale (c = cos(beta_0)).  ``ref``
    defaults to the middle of each cable's bounds on tau_x.
``min-sum``
    minimise sum_i tau_x,i = scale sum_i c_i u_i (an LP).
``min-max``
    minimise r = max_i t_i / t_hi,i, the largest chord force as a fraction of
    the one at which that cable's maximal tension (Section V.D, Eq 27)
    reaches tension.max.  The maximal tension rises with t, so r <= 1 is
    exactly "every cable within its limit", and r orders the distributions
    by their margin in force.  It is the epigraph LP over (u, r):
    minimise r subject to u_i <= r t_hi,i / scale.  It is not the ratio of
    tensions itself (T_max is not linear in t); the result reports the actual
    T_max of each cable.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..exceptions import DistributionError

__all__ = ["OBJECTIVES", "PoseProgram", "check_objective"]

#: Objectives, in the order the command line lists them.
OBJECTIVES: tuple[str, ...] = ("min-norm", "min-sum", "min-max")


def check_objective(objective: str) -> str:
    """The objective name, or a :class:`DistributionError` listing the known ones."""
    if objective not in OBJECTIVES:
        raise DistributionError(f"objective: unknown {objective!r}; choose one of {', '.join(OBJECTIVES)}")
    return objective


@dataclass(eq=False)
class PoseProgram:
    """The distribution of one pose as a QP/LP in u = t / scale.

    minimise 1/2 u^T diag(P) u + q^T u  (or r, for ``min-max``)
    subject to W u = b, A u = beq, G u <= h, lo <= u <= hi.

    Attributes
    ----------
    objective : str
    scale : float
        [N] force unit of u.
    W : ndarray (n, m)
        Chord-basis wrench matrix W_u (unit-chord columns, Eq 20 scaled).
    b : ndarray (n,)
        (f_e - f_cab) / scale.
    lo, hi : ndarray (m,)
        Bounds on u.
    c : ndarray (m,)
        cos(beta_0): tau_x = scale c u.
    P, q : ndarray (m,)
        Diagonal Hessian and gradient of the objective in u (zero for
        ``min-max``, whose cost is r).
    A, beq, G, h : ndarray
        The user's constraints on tau_x, rewritten in u (shapes (k, m),
        (k,), (l, m), (l,); k or l may be 0).
    """

    objective: str
    scale: float
    W: np.ndarray
    b: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    c: np.ndarray
    P: np.ndarray
    q: np.ndarray
    A: np.ndarray
    beq: np.ndarray
    G: np.ndarray
    h: np.ndarray

    @classmethod
    def build(cls, objective: str, scale: float, W, rhs, t_lo, t_hi, c, weights, reference, A_eq, b_eq, G_in,
              h_in) -> PoseProgram:
        """From the pose's chord-basis data in newtons; ``reference`` NaN: middle of the bounds."""
        tau_mid = c * 0.5 * (t_lo + t_hi)
        ref = np.where(np.isnan(reference), tau_mid, reference)
        if objective == "min-norm":
            P = 2.0 * weights * c * c
            q = -2.0 * weights * c * ref / scale
        elif objective == "min-sum":
            P = np.zeros_like(c)
            q = c.copy()
        else:
            P = np.zeros_like(c)
            q = np.zeros_like(c)
        return cls(objective, scale, W, rhs / scale, t_lo / scale, t_hi / scale, c, P, q, A_eq * c, b_eq / scale,
                   G_in * c, h_in / scale)

    @property
    def m(self) -> int:
        """Number of cables."""
        return self.c.shape[0]
