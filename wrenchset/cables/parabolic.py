"""Irvine's parabolic ("simplified hefty") cable, Sections IV and V of the paper.

The cable is described by its chord force t_i >= 0, the component of the end
force along the chord: tau_x = t cos(beta_0) and, Eq 17,
tau_z = rho g L / 2 + tau_x tan(beta_0) = rho g L / 2 + t sin(beta_0).
Working with t rather than tau_x keeps every formula finite for a vertical
cable (zero span, beta_0 = -90 deg), where tau_x = 0 but t carries the load;
the wrench matrix in t has unit-chord columns (the paper's W_x scaled by
cos(beta_0) column by column).

The closed-form length of Section V.D is evaluated in a rearranged form that is
free of cancellation for small sag (r -> 0) and for steep chords (B_ix -> 0).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .._jit import njit
from ..geometry import ChordGeometry
from ..parallel import run_batch
from ..statics import pose_scratch, require_square, solve_square_pose
from ..tolerances import tol
from .base import CableModel, CableState, StaticsResult, finish_statics

if TYPE_CHECKING:  # pragma: no cover
    from ..poses import Poses
    from ..robot import Robot

__all__ = ["ParabolicCable", "parabolic_cable", "parabolic_state", "parabolic_profile", "length_ratio",
           "length_ratio_from", "same_sign_terms", "asinhc", "asinhc_series", "state_from", "store_state"]


#: Below this |x|, asinh(x) / x is taken from its Taylor series to x^18 (the first term left
#: out is below 1e-20 there): a few multiply-adds instead of a libm call, and a loop of them
#: vectorises.
ASINHC_SERIES_MAX = 0.125
# (-1)^k (2k)! / (4^k (k!)^2 (2k + 1)) for k = 9 ... 0, for Horner's scheme in x^2
_ASINHC_SERIES = (-0.009761609529194078, 0.011551800896139705, -0.01396484375, 0.017352764423076924,
                  -0.022372159090909092, 0.030381944444444444, -0.044642857142857144, 0.075,
                  -0.16666666666666666, 1.0)


@njit(inline="always")
def asinhc_series(x2: float) -> float:
    """asinh(x) / x from x^2 by its Taylor series, for |x| < ASINHC_SERIES_MAX (within 1 ulp there)."""
    acc = _ASINHC_SERIES[0]
    for k in range(1, len(_ASINHC_SERIES)):
        acc = acc * x2 + _ASINHC_SERIES[k]
    return acc


@njit
def asinhc(x: float) -> float:
    """asinh(x) / x, continuous at 0."""
    if abs(x) < ASINHC_SERIES_MAX:
        return asinhc_series(x * x)
    return np.arcsinh(x) / x


@njit
def length_ratio(c: float, s: float, eps: float) -> float:
    """Parabolic cable length over chord length, l / L (Section V.D).

    Parameters
    ----------
    c, s
        cos(beta_0) >= 0 and sin(beta_0) of the chord.
    eps
        rho g L / (2 t): half the chord-weight over the chord force.

    Notes
    -----
    With k_{1,2} = tan(beta_0) +- r/2 and r = rho g L / tau_x, the paper's
    closed form is l = B_x (c1 k1 - c2 k2 + ln((c1 + k1)/(c2 + k2))) / (2 r).
    Writing m_{1,2} = s +- eps = k_{1,2} cos(beta_0) and
    n_j = sqrt(c^2 + m_j^2) = c_j cos(beta_0) gives
    l / L = [m1 n1 - m2 n2 + c^2 (asinh k1 - asinh k2)] / (4 eps), which is
    rationalised (:func:`length_ratio_from`) when m1 and m2 have the same
    sign (the lowest point of the profile outside the span), the case where
    the differences cancel.
    """
    m1 = s + eps
    m2 = s - eps
    c2 = c * c
    return length_ratio_from(c, s, eps, m1, m2, np.sqrt(c2 + m1 * m1), np.sqrt(c2 + m2 * m2))


@njit
def length_ratio_from(c, s, eps, m1, m2, n1, n2):
    """:func:`length_ratio` from m_j = s +- eps and n_j = sqrt(c^2 + m_j^2),
    for callers that need n_j too (the slope of the anchor tension).
    """
    if eps == 0.0:
        return 1.0
    c2 = c * c
    if m1 * m2 > 0.0:
        first, factor, x = same_sign_terms(c, s, eps, m1, m2, n1, n2)
        return first + factor * asinhc(x)
    logs = 0.0
    if c > 0.0:
        logs = c2 * (np.arcsinh(m1 / c) - np.arcsinh(m2 / c))
    return (m1 * n1 - m2 * n2 + logs) / (4.0 * eps)


@njit(inline="always")
def same_sign_terms(c, s, eps, m1, m2, n1, n2):
    """(first, factor, x) with l / L = first + factor asinhc(x), when m1 m2 > 0.

    The rationalised form of :func:`length_ratio_from`: the differences
    m1 n1 - m2 n2 and asinh(m1 / c) - asinh(m2 / c) are taken as quotients,
    free of cancellation when eps is small.
    """
    c2 = c * c
    den = m1 * n2 + m2 * n1
    first = s * (c2 + m1 * m1 + m2 * m2) / (m1 * n1 + m2 * n2)
    return first, c2 * s / den, 4.0 * s * eps / den


@njit
def parabolic_cable(t, c, s, L, w):
    """End forces and length of one parabolic cable from its chord force.

    Returns tau_x, tau_z [N] (Eq 17), length l [m] (Section V.D), tension at
    the anchor T_A and at the platform T_B [N] (Eq 27 at s = 0 and s = l).
    """
    half = 0.5 * w * L
    tau_x = t * c
    tau_z = half + t * s
    if t != 0.0:
        length = L * length_ratio(c, s, half / t)
    elif half == 0.0:
        length = L  # a weightless cable at zero force is still straight
    else:
        length = np.nan  # a heavy cable without force has no finite sag
    v_a = tau_z - w * length
    return tau_x, tau_z, length, np.sqrt(tau_x * tau_x + v_a * v_a), np.sqrt(tau_x * tau_x + tau_z * tau_z)


@njit(inline="always")
def store_state(out, p, i, t, c, s, L, w, validity_weight) -> None:
    """Write the nine state fields of cable i at pose p into out (9, P, m)."""
    tx, tz, ln, ta, tb = parabolic_cable(t, c, s, L, w)
    out[0, p, i] = tx
    out[1, p, i] = tz
    out[2, p, i] = ln
    out[3, p, i] = ta
    out[4, p, i] = tb
    out[5, p, i] = max(ta, tb)
    out[6, p, i] = tx / (validity_weight * L)
    # Eq 11 in chord-force form: d = -rho g B_x L / (8 tau_x) = -rho g L^2 / (8 t)
    out[7, p, i] = -w * L * L / (8.0 * t) if t != 0.0 else np.nan
    out[8, p, i] = t


@njit(nogil=True)
def _state_kernel(first, last, t, c, s, L, w, validity_weight, out) -> None:
    for p in range(first, last):
        for i in range(t.shape[1]):
            store_state(out, p, i, t[p, i], c[p, i], s[p, i], L[p, i], w[i], validity_weight[i])


@njit(nogil=True)
def _square_state_kernel(first, last, position, rpy, anchors, attachments, w, validity_weight, fe, rows, singular_tol,
                         out, status, residual) -> None:
    """Eq 26 and the cable states in one pass over the poses (no (P, m) temporaries)."""
    m, n = anchors.shape[0], rows.shape[0]
    R, arm, chord, W, A, rhs, t, L, c, s, lane = pose_scratch(m, n)
    for p in range(first, last):
        status[p], residual[p] = solve_square_pose(position[p], rpy[p], anchors, attachments, w, fe[p], rows,
                                                   singular_tol, R, arm, chord, W, A, rhs, t, L, c, s, lane)
        for i in range(m):
            store_state(out, p, i, t[i], c[i], s[i], L[i], w[i], validity_weight[i])


def state_from(out: np.ndarray) -> CableState:
    """The :class:`CableState` viewing the nine fields (9, P, m) that :func:`store_state` writes."""
    return CableState(tau_x=out[0], tau_z=out[1], length=out[2], tension_a=out[3], tension_b=out[4],
                      tension_max=out[5], validity_ratio=out[6], sag=out[7], chord_force=out[8])


def parabolic_state(t: np.ndarray, length: np.ndarray, cos_beta: np.ndarray, sin_beta: np.ndarray,
                    weight_per_length: np.ndarray, validity_weight: np.ndarray | None = None) -> CableState:
    """State of parabolic cables with chord forces ``t`` (P, m) [N].

    Parameters
    ----------
    t
        Chord forces (P, m) [N].
    length, cos_beta, sin_beta
        Chord length L [m], cos and sin of the chord angle beta_0, (P, m)
        (see :class:`~wrenchset.geometry.ChordGeometry`).
    weight_per_length
        rho_i g (m,) [N/m]; zero gives the massless straight cable.
    validity_weight
        rho_i g used in the validity ratio of Eq 13 (defaults to
        ``weight_per_length``).
    """
    w = np.ascontiguousarray(weight_per_length, dtype=float)
    vw = w if validity_weight is None else np.ascontiguousarray(validity_weight, dtype=float)
    t = np.ascontiguousarray(t, dtype=float)
    out = np.empty((9,) + t.shape)
    run_batch(_state_kernel, len(t), t, np.ascontiguousarray(cos_beta), np.ascontiguousarray(sin_beta),
              np.ascontiguousarray(length), w, vw, out)
    return state_from(out)


def parabolic_profile(geometry: ChordGeometry, t: np.ndarray, weight_per_length: np.ndarray,
                      anchors: np.ndarray, points: int = 33) -> np.ndarray:
    """Points of each cable's parabolic profile (Eq 8) in the fixed frame.

    Returns an array (P, m, points, 3) [m], from A_i (first) to B_i (last).
    Eq 8 is parametrised by u = x / B_ix in [0, 1], where it reads
    z = u B_iz - (rho g L^2 / (2 t)) u (1 - u), finite for a vertical cable.
    """
    u = np.linspace(0.0, 1.0, points)
    w = np.asarray(weight_per_length, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        bulge = np.where(t != 0, w * geometry.length**2 / (2.0 * t), np.nan)
    horiz = geometry.span[..., None] * u  # (P, m, k)
    z = geometry.rise[..., None] * u - bulge[..., None] * u * (1.0 - u)
    pts = anchors[None, :, None, :] + horiz[..., None] * geometry.direction[:, :, None, :]
    pts[..., 2] = anchors[None, :, None, 2] + z
    return pts


class ParabolicCable(CableModel):
    """Irvine's parabolic heavy cable: linear statics W_x tau_x + f_cab = f_e (Eq 22)."""

    name = "parabolic"

    def weight_per_length(self, robot: Robot) -> np.ndarray:
        """[N/m] the cable weight per length this model accounts for."""
        return robot.weight_per_length

    def square_statics(self, robot: Robot, poses: Poses, external_wrench: np.ndarray) -> StaticsResult:
        """Eq 26, then Eq 17, Eq 11, Section V.D and Eq 27 per cable."""
        require_square(robot)
        P = len(poses)
        out, status, residual = np.empty((9, P, robot.m)), np.zeros(P, dtype=np.int8), np.empty(P)
        run_batch(_square_state_kernel, P, np.ascontiguousarray(poses.position), np.ascontiguousarray(poses.rpy),
                  robot.anchors, robot.attachments, np.ascontiguousarray(self.weight_per_length(robot), dtype=float),
                  robot.weight_per_length, np.ascontiguousarray(external_wrench, dtype=float),
                  np.array(robot.wrench_rows, dtype=np.int64), tol.singular, out, status, residual)
        return finish_statics(self.name, poses, external_wrench, status, state_from(out), residual,
                              np.zeros(len(poses), dtype=int), tol.residual_accept, keep_slack=True)
