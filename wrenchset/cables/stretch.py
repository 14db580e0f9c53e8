"""The unstrained length of an elastic cable that hangs with a given parabolic arc length.

An elastic cable of axial stiffness EA [N] and unstrained length l0 [m]
stretches to the arc length

    l = l0 + (1/EA) int_0^l0 T(s) ds,

with T(s) the tension along the cable (Eq 27: T = sqrt(tau_x^2 + V(s)^2),
V(s) = tau_z - w (l0 - s), w = rho g [N/m]).  :func:`unstrained_length` gives
l0 for the arc length and end forces of the parabolic model, so that the
payout of a winch follows from a tension distribution.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from ..parallel import run_batch

__all__ = ["unstrained_length", "unstrained_one"]


@njit
def _tension_antiderivative(a, v, t):
    """2 int_0^v sqrt(a^2 + V^2) dV = v t + a^2 asinh(v / a), with t = sqrt(a^2 + v^2)."""
    return v * t + a * a * np.arcsinh(v / a) if a > 0.0 else v * t


@njit
def _mean_tension(a, v_a, v_b, t_b, upper):
    """Mean of T = sqrt(a^2 + V^2), a = |tau_x|, over V from v_a to v_b (V is linear along the cable).

    ``t_b`` is the tension at v_b and ``upper`` its :func:`_tension_antiderivative`, which do not
    change from one fixed-point step to the next; where the range is tiny against the tension
    (a nearly weightless cable) the mean is the end tension.
    """
    span = v_b - v_a
    if not abs(span) > 1e-6 * t_b:
        return t_b
    return 0.5 * (upper - _tension_antiderivative(a, v_a, np.sqrt(a * a + v_a * v_a))) / span


@njit
def unstrained_one(length, tau_x, tau_z, w, ea):
    """[m] Unstrained length of one elastic cable of arc length ``length`` (see :func:`unstrained_length`)."""
    a = abs(tau_x)
    t_b = np.sqrt(a * a + tau_z * tau_z)
    upper = _tension_antiderivative(a, tau_z, t_b)
    l0 = length
    for _ in range(3):  # each step gains the strain's factor, ~1e-4: 3 steps reach rounding
        l0 = length / (1.0 + _mean_tension(a, tau_z - w * l0, tau_z, t_b, upper) / ea)
    return l0


@njit(nogil=True)
def _unstrained_kernel(first, last, length, tau_x, tau_z, w, ea, out) -> None:
    for p in range(first, last):
        for i in range(length.shape[1]):
            out[p, i] = unstrained_one(length[p, i], tau_x[p, i], tau_z[p, i], w[i], ea[i])


def unstrained_length(length, tau_x, tau_z, w, axial_stiffness) -> np.ndarray:
    """[m] Unstrained length l0 (P, m) of elastic cables that have the parabolic arc length.

    ``l0 + (1/EA) int_0^l0 T(s) ds = l``, with T of Eq 27 along the cable
    (V(s) = tau_z - w (l0 - s)), integrated in closed form; solved by
    fixed-point iteration, which converges at the rate T / EA (the strain).
    NaN where EA is not given.
    """
    f = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
    length = f(length)
    out = np.empty(length.shape)
    run_batch(_unstrained_kernel, length.shape[0], length, f(tau_x), f(tau_z), f(w), f(axial_stiffness), out)
    return out
