"""Bounds on the cable forces from the tension limits, per cable and pose.

The unknown of the parabolic statics is the chord force t_i (tau_x,i = t_i
cos(beta_0,i), see :mod:`wrenchset.cables.parabolic`).  For each cable the
tension limits ``tension.min <= T(s) <= tension.max`` anywhere along the cable
(Eq 27) become an interval ``t_lo <= t <= t_hi``:

* upper bound: the maximal tension is the larger end tension,
  T_max = max(T_A, T_B).  With h = rho g L / 2, T_B^2 = t^2 + 2 h s t + h^2 is
  closed-form; T_A uses the arc length l of Section V.D and is solved by
  Newton's method from its value with l = L.  t_hi is exact: at it
  T_max = tension.max to rounding.
* lower bound, the exact rule "the smallest tension along the cable is at
  least tension.min": the smallest tension is tau_x where the lowest point of
  the profile lies inside the span, else the tension of the lower end.  This
  is the rule the limit means (a slack-detecting winch sees the tension, not
  its horizontal part) and it admits every t the conservative
  ``tau_x >= tension.min`` admits, plus the steep cables whose lowest point is
  an end: for those the conservative rule wrongly excludes feasible forces
  (for a vertical cable tau_x = 0 and it would exclude everything).
* the sag limit of the model, on by default: the mid-span sag of the
  parabolic profile (Eq 11, |d| = rho g L^2 / (8 t)) may be at most
  ``max_sag_ratio`` times the chord, t >= rho g L / (8 max_sag_ratio)
  (:attr:`wrenchset.robot.Robot.max_sag_ratio`, the robot file's
  ``cable.max_sag_ratio``, default :data:`DEFAULT_MAX_SAG_RATIO`).  Without
  it, a cable whose ``tension.min`` is 0 has forces down to where its own
  sag makes T_A reach ``tension.max``: kilometres of cable on a metre of
  chord, which no robot has and the parabola does not describe.
* optionally the validity criterion of Eq 13, tau_x >= k rho g L, so that the
  distribution stays where the parabolic model is accurate.

``t_lo > t_hi`` means the cable cannot satisfy its limits at that pose.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ._jit import njit
from .cables.parabolic import ASINHC_SERIES_MAX, asinhc_series, length_ratio_from, parabolic_cable, same_sign_terms
from .exceptions import DistributionError, WrenchsetError, short_repr
from .geometry import ChordGeometry
from .parallel import run_batch
from .pose_core import chord_frame, pose_chords
from .poses import Poses
from .robot import DEFAULT_MAX_SAG_RATIO, Robot
from .status import BOUND_CROSSING, BOUND_SAG, BOUND_VALIDITY, BOUND_WEIGHT, BOUND_ZERO_CHORD, OK, StatusCode

__all__ = ["DEFAULT_MAX_SAG_RATIO", "Bounds", "BoundCode", "cable_bound", "chord_force_bounds", "deprecated_alias",
           "model_limits", "sag_factor", "tension_bounds", "validity_factor"]

# DEFAULT_MAX_SAG_RATIO (1.0): a sag as deep as the chord is long, a validity ratio (Eq 13) of 1/8
# for a level chord.  The shipped robots stay below 0.53 at their lower bounds (sampled over their
# workspaces), so that for them this limit is never the binding one.

_NEWTON_MAX_ITER = 60
# Newton stops once the step is this small relative to t: T_A is then exact to rounding.
_NEWTON_STEP_RTOL = 1e-15
# Newton from the right on the rising branch of T_A converges quadratically: a step of
# relative size r leaves an error of about kappa r^2 / 2, kappa = t T_A'' / T_A'.  Sampled
# over L in [0.5, 80] m, rho g up to 40 N/m, tension.max from 500 N, kappa stays below
# 64 eps^2 (1 + eps^2), eps = rho g L / (2 t); the step is the last one when that predicts
# an error below rounding, and at most _QUADRATIC_STEP_MAX whatever kappa is.
_KAPPA_FACTOR = 64.0
_QUADRATIC_ERROR = 1e-16
_QUADRATIC_STEP_MAX = 1e-6
# the code of a cable that :func:`cable_bounds_into`'s first pass leaves to its second
_UNDONE = -1


class BoundCode(StatusCode):
    """Why the feasible chord force of one cable is empty (0: it is not); the codes are
    :mod:`wrenchset.status`'s ``BOUND_*``.
    """

    OK = OK
    #: tension.max cannot even carry the cable's own weight at this pose.
    WEIGHT = BOUND_WEIGHT
    #: the force the minimal tension needs exceeds the one the maximal tension allows.
    CROSSING = BOUND_CROSSING
    #: the validity criterion of Eq 13 asks for more than tension.max allows.
    VALIDITY = BOUND_VALIDITY
    #: the attachment point lies on the anchor (zero chord).
    ZERO_CHORD = BOUND_ZERO_CHORD
    #: the sag limit of the model (``cable.max_sag_ratio``) needs more force than tension.max allows.
    SAG = BOUND_SAG

    @property
    def message(self) -> str:
        """What the code means, as an error message says it."""
        return _MESSAGES[self]


_MESSAGES = {
    BoundCode.OK: "",
    BoundCode.WEIGHT: "tension.max cannot carry the cable's own weight",
    BoundCode.CROSSING: "tension.min needs more force than tension.max allows (bounds cross)",
    BoundCode.VALIDITY: "the validity criterion (Eq 13) needs more force than tension.max allows",
    BoundCode.ZERO_CHORD: "the attachment point is on the anchor (zero chord)",
    BoundCode.SAG: "the sag limit (cable.max_sag_ratio) needs more force than tension.max allows",
}


def sag_factor(max_sag_ratio: float) -> float:
    """q of the sag limit t >= q rho g L, q = 1 / (8 max_sag_ratio); 0 (off) for an infinite ratio."""
    r = float(max_sag_ratio)
    return 0.0 if r == np.inf else 1.0 / (8.0 * r)


def validity_factor(validity: bool | float, k: float | None = None,
                    error: type[WrenchsetError] = DistributionError) -> float:
    """The factor k of Eq 13 (tau_x >= k rho g L) that a ``validity`` option asks for: ``True`` gives
    1, ``False``, ``None`` or 0 give 0 (the criterion off), a number k >= 0 that factor.

    ``k`` is the separate factor of the older signature ``validity=True, k=...``: still taken,
    with a :class:`DeprecationWarning` (pass ``validity=k``).  A bad value raises ``error``.
    """
    if k is not None:
        warnings.warn("the k= argument is deprecated: pass the factor as validity=k", DeprecationWarning,
                      stacklevel=3)
        validity = float(k) if validity else 0.0
    if validity is None or isinstance(validity, (bool, np.bool_)):
        return 1.0 if validity else 0.0
    try:
        factor = float(validity)
    except (TypeError, ValueError):
        factor = float("nan")
    if not (np.isfinite(factor) and factor >= 0):
        raise error(f"validity: expected True, False or a factor k >= 0 of Eq 13, got {short_repr(validity)}")
    return factor


def model_limits(robot: Robot, validity_k: float = 0.0) -> tuple[float, float]:
    """(k, q): the lower limits on the chord force that keep the cables where the parabolic
    model holds, as the kernels take them: Eq 13's factor k (t >= k rho g L / cos(beta_0), 0: off)
    and the sag limit's q (t >= q rho g L, :func:`sag_factor` of ``robot.max_sag_ratio``).
    """
    return float(validity_k), sag_factor(robot.max_sag_ratio)



@njit(inline="always")
def _tangents(t, c, s, L, w):
    """h = rho g L / 2, eps = h / t, m_j = s +- eps and n_j = sqrt(c^2 + m_j^2) at chord force t."""
    h = 0.5 * w * L
    eps = h / t
    m1 = s + eps
    m2 = s - eps
    c2 = c * c
    return h, eps, m1, m2, np.sqrt(c2 + m1 * m1), np.sqrt(c2 + m2 * m2)


@njit(inline="always")
def _anchor_from_ratio(t, c, s, L, w, h, n1, n2, ratio):
    """T_A and dT_A/dt at chord force t from the length ratio l / L and the n_j of :func:`_tangents`."""
    tau_x = t * c
    v_a = h + t * s - w * L * ratio
    t_a = np.sqrt(tau_x * tau_x + v_a * v_a)
    # d(l/L)/d(eps) = ((n1 + n2)/2 - l/L) / eps and d(eps)/dt = -eps/t
    dl_dt = -L * (0.5 * (n1 + n2) - ratio) / t
    return t_a, (t * (c * c) + v_a * (s - w * dl_dt)) / t_a


@njit
def _anchor_tension_slope(t, c, s, L, w):
    """T_A and dT_A/dt of the parabolic cable at chord force t > 0."""
    h, eps, m1, m2, n1, n2 = _tangents(t, c, s, L, w)
    return _anchor_from_ratio(t, c, s, L, w, h, n1, n2, length_ratio_from(c, s, eps, m1, m2, n1, n2))


@njit(inline="always")
def _last_newton_step(t, t_new, h, side):
    """Whether the Newton step from t to t_new ends :func:`_convex_anchor_root`.

    It does when the step is rounding, or, on the rising side, when the
    quadratic convergence predicts an error below rounding (see
    ``_KAPPA_FACTOR``).  Written without divisions and without branches: it
    is on the path of every bound, and in the vectorised loop of
    :func:`cable_bounds_into`.
    """
    step = abs(t_new - t)
    # kappa r^2 with r = step / t and eps = h / t, times t^6
    t2 = t * t
    quadratic = (side > 0.0) & (step <= _QUADRATIC_STEP_MAX * t) & (
        _KAPPA_FACTOR * h * h * (t2 + h * h) * step * step <= _QUADRATIC_ERROR * t2 * t2 * t2)
    return (step <= _NEWTON_STEP_RTOL * t) | quadratic


@njit
def _convex_anchor_root(target, t, c, s, L, w, side):
    """Root of T_A(t) = target by Newton's method from t > 0 on one side of it.

    T_A is convex in t for s <= 0 (its vertical part t|s| + h + rho g (l - L)
    is convex since l is), so Newton's iterates approach the root
    monotonically: from the right (``side = 1``, T_A rising) they reach the
    larger root, from the left (``side = -1``, T_A falling) the smaller.  A
    slope of the wrong sign means there is no root on that side: NaN.

    On the rising side the iteration ends with the first step that leaves an
    error below rounding by the quadratic convergence (see
    ``_KAPPA_FACTOR``), so that a converged start costs one evaluation, not
    a second one that only confirms; on the falling side, near the minimum
    of T_A where the slope vanishes, it ends when the step itself is
    rounding (:func:`_last_newton_step`).
    """
    h = 0.5 * w * L
    for _ in range(_NEWTON_MAX_ITER):
        t_a, slope = _anchor_tension_slope(t, c, s, L, w)
        if not slope * side > 0.0:
            return np.nan
        t_new = t - (t_a - target) / slope
        if t_new <= 0.0:
            return np.nan
        if _last_newton_step(t, t_new, h, side):
            return t_new
        t = t_new
    if abs(_anchor_tension_slope(t, c, s, L, w)[0] - target) <= 1e-12 * target:
        return t
    return np.nan


@njit(inline="always")
def _least_tension_slope(t, c, s, L, w):
    """The smallest tension along the cable and its derivative in t."""
    tau_x, tau_z, length, t_a, t_b = parabolic_cable(t, c, s, L, w)
    if s > 0.0 and tau_z - w * length > 0.0:  # lowest point at A
        return _anchor_tension_slope(t, c, s, L, w)
    if s <= 0.0 and tau_z < 0.0:  # lowest point at B
        return t_b, (t + 0.5 * w * L * s) / t_b
    return tau_x, c


@njit(inline="always")
def _least_tension_root(target, hi, c, s, L, w):
    """Smallest t in (0, hi] with least tension >= target, by safeguarded Newton.

    The least tension along the cable rises with t and is below ``target``
    as t -> 0 and at least ``target`` at ``hi``: a bracket, kept by
    bisection whenever a Newton step leaves it.
    """
    lo = 0.0
    t = hi
    for _ in range(2 * _NEWTON_MAX_ITER):
        value, slope = _least_tension_slope(t, c, s, L, w)
        if value >= target:
            hi = t
        else:
            lo = t
        t_new = t - (value - target) / slope if slope > 0.0 else -1.0
        if not lo < t_new < hi:
            t_new = 0.5 * (lo + hi)
        if abs(t_new - t) <= _NEWTON_STEP_RTOL * t or hi - lo <= _NEWTON_STEP_RTOL * hi:
            return t_new
        t = t_new
    return hi


@njit(inline="always")
def _surely_within(t, c, s, L, w, limit):
    """max(T_A, T_B) <= limit at chord force t > 0, by a bound without square roots (False: undecided).

    n_j <= 1 + eps, so the end tangents are at most L (1 + h / t) long, and
    |V| over arc lengths in [0, that] is largest at an end.
    """
    h = 0.5 * w * L
    tau_x = t * c
    tau_z = h + t * s
    v_far = tau_z - w * L - h * w * L / t
    return tau_x * tau_x + max(tau_z * tau_z, v_far * v_far) <= limit * limit


@njit(inline="always")
def _max_tension_exceeds(t, c, s, L, w, limit):
    """max(T_A, T_B) > limit at chord force t > 0.

    Decided first without the arc length: the profile lies in the triangle
    of its end tangents, which meet above the middle of the span, so
    L <= l <= L (n_1 + n_2) / 2 (the tangent segments; n_j as in
    :func:`~wrenchset.cables.parabolic.length_ratio`), and |V_A| = |tau_z -
    rho g l| is largest at one end of that range.  Only when this bound
    exceeds ``limit`` is T_A evaluated.
    """
    if _surely_within(t, c, s, L, w, limit):
        return False
    h = 0.5 * w * L
    tau_x = t * c
    tau_z = h + t * s
    eps = h / t
    m1 = s + eps
    m2 = s - eps
    polygon = 0.5 * L * (np.sqrt(c * c + m1 * m1) + np.sqrt(c * c + m2 * m2))
    v_chord = tau_z - w * L
    v_polygon = tau_z - w * polygon
    bound2 = tau_x * tau_x + max(tau_z * tau_z, v_chord * v_chord, v_polygon * v_polygon)
    if bound2 <= limit * limit:
        return False
    tau_x, tau_z, length, t_a, t_b = parabolic_cable(t, c, s, L, w)
    return max(t_a, t_b) > limit


@njit(inline="always")
def _upper(L, c, s, w, tension_max):
    """Largest t with max(T_A, T_B) <= tension_max; NaN when there is none."""
    h = 0.5 * w * L
    disc = tension_max * tension_max - h * h * c * c
    if disc < 0.0:
        return np.nan
    root = np.sqrt(disc)
    t_cap = root - h * s  # the chord force where T_B = tension_max: T_B^2 = (t + h s)^2 + (h c)^2
    if w == 0.0:
        return t_cap
    if s <= 0.0:
        # T_A >= T_B here; T_A with l = L, (t - h s)^2 + (h c)^2, starts Newton right of the root
        return _convex_anchor_root(tension_max, root + h * s, c, s, L, w, 1.0)
    if t_cap <= 0.0:
        return np.nan
    if parabolic_cable(t_cap, c, s, L, w)[3] <= tension_max:
        return t_cap
    return _convex_anchor_root(tension_max, t_cap, c, s, L, w, 1.0)


@njit(inline="always")
def _lower(L, c, s, w, tension_min):
    """Smallest t >= 0 whose least tension along the cable is >= tension_min."""
    if tension_min <= 0.0:
        return 0.0
    h = 0.5 * w * L
    if s <= 0.0:
        # the anchor is the higher end: the lowest point is inside the span while V_B >= 0
        if c > 0.0 and h + tension_min / c * s >= 0.0:
            return tension_min / c
        return np.sqrt(max(tension_min * tension_min - h * h * c * c, 0.0)) - h * s  # T_B = tension_min
    if w == 0.0:
        return tension_min
    # the lowest point is at A or inside the span; the least tension is >= tau_x = t c
    return _least_tension_root(tension_min, tension_min / c if c > 0.0 else tension_min + h, c, s, L, w)


@njit
def chord_force_bounds(L, c, s, w, tension_min, tension_max, validity_k, sag_q):
    """Feasible interval (t_lo, t_hi) [N] of one parabolic cable's chord force.

    Parameters
    ----------
    L : float
        [m] chord length.
    c, s : float
        cos(beta_0) >= 0 and sin(beta_0) of the chord.
    w : float
        [N/m] rho g, weight per length.
    tension_min, tension_max : float
        [N] tension limits anywhere along the cable.
    validity_k : float
        Eq 13 with factor k: tau_x >= k rho g L, i.e. t >= k rho g L / c;
        ``<= 0`` disables it.
    sag_q : float
        The sag limit t >= q rho g L (:func:`sag_factor`); ``<= 0``
        disables it.

    Returns
    -------
    (t_lo, t_hi) : (float, float)
        ``t_lo > t_hi`` (or NaN in ``t_hi``) when the cable has no feasible
        force.  tau_x = t c gives the bounds on tau_x.

    Notes
    -----
    t_hi: max(T_A, T_B) = tension_max exactly (see the module notes).  t_lo:
    the minimal tension along the cable equals tension_min.  When that t_lo
    is so small that the sag makes T_A exceed tension_max (T_A grows again
    as t -> 0), t_lo is raised to the smaller root of T_A = tension_max,
    reached monotonically by Newton's method since T_A is convex there.
    """
    t_hi = _upper(L, c, s, w, tension_max)
    t_lo = _lower(L, c, s, w, tension_min)
    if validity_k > 0.0:
        t_lo = max(t_lo, validity_k * w * L / c) if c > 0.0 else np.inf
    if sag_q > 0.0:
        t_lo = max(t_lo, sag_q * w * L)
    if w > 0.0 and t_lo < t_hi:
        start = max(t_lo, 1e-9 * t_hi)
        if _max_tension_exceeds(start, c, s, L, w, tension_max):
            t_lo = _convex_anchor_root(tension_max, start, c, s, L, w, -1.0)
            if not np.isfinite(t_lo):
                t_lo = np.inf
    return t_lo, t_hi


@njit
def cable_bound(L, c, s, w, tension_min, tension_max, k, q):
    """(t_lo, t_hi, :class:`BoundCode`) of one cable: :func:`chord_force_bounds` and why it is empty.

    Scalars in and out: a compiled caller pays no reference counting for it.
    """
    if L == 0.0 or not np.isfinite(L):
        return np.nan, np.nan, BOUND_ZERO_CHORD
    lo, hi = chord_force_bounds(L, c, s, w, tension_min, tension_max, k, q)
    if not np.isfinite(hi):
        return lo, hi, BOUND_WEIGHT
    if lo > hi:
        if k > 0.0 and chord_force_bounds(L, c, s, w, tension_min, tension_max, 0.0, q)[0] <= hi:
            return lo, hi, BOUND_VALIDITY
        if q > 0.0 and chord_force_bounds(L, c, s, w, tension_min, tension_max, 0.0, 0.0)[0] <= hi:
            return lo, hi, BOUND_SAG
        return lo, hi, BOUND_CROSSING
    return lo, hi, OK


@njit(inline="always")
def _hanging_bound(L, c, s, w, tension_min, tension_max, k, q):
    """(t_lo, t_hi, done): :func:`cable_bound` in its common case, without branches.

    The case: a heavy cable (w > 0, L finite and > 0) hanging from an anchor
    above its attachment point, not vertical (s <= 0 < c), with little sag
    (the series branch of :func:`~wrenchset.cables.parabolic.asinhc` and
    both end tangents pointing down), where Newton's first step for t_hi is
    already the last, and where t_lo < t_hi and the sag leaves T_max at t_lo
    below tension.max by the bound without square roots.  There every
    operation is the one :func:`chord_force_bounds` does, so the bounds are
    the same to the bit, and a loop of this function vectorises across
    cables.  ``done`` is False where the case does not hold, and the bounds
    are then meaningless.
    """
    h = 0.5 * w * L
    disc = tension_max * tension_max - h * h * c * c
    t = np.sqrt(disc) + h * s  # the start of _upper for s <= 0; NaN where disc < 0
    _, eps, m1, m2, n1, n2 = _tangents(t, c, s, L, w)
    first, factor, x = same_sign_terms(c, s, eps, m1, m2, n1, n2)
    t_a, slope = _anchor_from_ratio(t, c, s, L, w, h, n1, n2, first + factor * asinhc_series(x * x))
    t_hi = t - (t_a - tension_max) / slope
    # _lower for s <= 0: the lowest point inside the span, else T_B = tension_min
    t_inside = tension_min / c
    t_end = np.sqrt(max(tension_min * tension_min - h * h * c * c, 0.0)) - h * s
    t_lo = t_inside if h + t_inside * s >= 0.0 else t_end
    t_lo = 0.0 if tension_min <= 0.0 else t_lo  # a NaN limit stays NaN and leaves the cable undone
    t_lo = max(t_lo, k * w * L / c) if k > 0.0 else t_lo
    t_lo = max(t_lo, q * w * L) if q > 0.0 else t_lo
    done = ((L > 0.0) & (L < np.inf) & (w > 0.0) & (s <= 0.0) & (c > 0.0) & (t > 0.0) & (m1 * m2 > 0.0)
            & (abs(x) < ASINHC_SERIES_MAX) & (slope > 0.0) & (t_hi > 0.0) & _last_newton_step(t, t_hi, h, 1.0)
            & (t_lo < t_hi) & (t_hi < np.inf) & _surely_within(max(t_lo, 1e-9 * t_hi), c, s, L, w, tension_max))
    return t_lo, t_hi, done


@njit(inline="always")
def cable_bounds_into(L, c, s, w, tension_min, tension_max, limits, t_lo, t_hi, code):
    """Bounds and :class:`BoundCode` of the m cables of one pose (arrays (m,)).

    ``limits`` = (k, q), the model's lower limits of :func:`model_limits`.

    Two passes: :func:`_hanging_bound` for every cable, a loop without
    branches that vectorises, then :func:`cable_bound` for the cables it
    leaves undone.  Inlined: called with arrays, a compiled function that
    calls others counts a reference on each of them, which cost about as
    much as a bound.
    """
    k, q = limits
    # the trip count from the robot's array, whose size is never a compile-time constant: a loop of
    # a known small count is unrolled rather than vectorised
    for i in range(tension_max.shape[0]):
        t_lo[i], t_hi[i], done = _hanging_bound(L[i], c[i], s[i], w[i], tension_min[i], tension_max[i], k, q)
        code[i] = OK if done else _UNDONE
    for i in range(tension_max.shape[0]):
        if code[i] == _UNDONE:
            t_lo[i], t_hi[i], code[i] = cable_bound(L[i], c[i], s[i], w[i], tension_min[i], tension_max[i], k, q)


@njit(nogil=True)
def _bounds_from_poses(first, last, position, rpy, anchors, attachments, w, tension_min, tension_max, limits, t_lo,
                       t_hi, cos_beta, code) -> None:
    m = anchors.shape[0]
    R = np.empty((3, 3))
    arm = np.empty((m, 3))
    chord = np.empty((m, 3))
    L = np.empty(m)
    s = np.empty(m)
    for p in range(first, last):
        pose_chords(position[p], rpy[p], anchors, attachments, R, arm, chord)
        for i in range(m):
            L[i], cos_beta[p, i], s[i] = chord_frame(chord[i, 0], chord[i, 1], chord[i, 2])
        cable_bounds_into(L, cos_beta[p], s, w, tension_min, tension_max, limits, t_lo[p], t_hi[p], code[p])


@njit(nogil=True)
def _bounds_from_chords(first, last, L, c, s, w, tension_min, tension_max, limits, t_lo, t_hi, code) -> None:
    for p in range(first, last):
        cable_bounds_into(L[p], c[p], s[p], w, tension_min, tension_max, limits, t_lo[p], t_hi[p], code[p])


@dataclass(frozen=True, eq=False)
class Bounds:
    """Feasible cable forces of m cables at P poses.

    Attributes
    ----------
    t_lo, t_hi : ndarray (P, m)
        [N] bounds on the chord force t = tau_x / cos(beta_0) (``t_min`` and
        ``t_max`` are deprecated names of the same arrays).
    tau_x_min, tau_x_max : ndarray (P, m)
        [N] the same bounds on the horizontal force tau_x (the paper's
        variable; zero-width at a vertical cable).
    code : ndarray (P, m) int8
        :class:`BoundCode` per cable; non-zero where the interval is empty.
    validity : float
        The factor k of Eq 13 applied, 0 when the criterion was off.
    sag : float
        The factor q of the sag limit applied (t >= q rho g L,
        :func:`sag_factor`), 0 when it was off.
    """

    t_lo: np.ndarray
    t_hi: np.ndarray
    tau_x_min: np.ndarray
    tau_x_max: np.ndarray
    code: np.ndarray
    validity: float = 0.0
    sag: float = 0.0

    @property
    def empty(self) -> np.ndarray:
        """(P, m) bool: the cable has no feasible force at that pose."""
        return self.code != OK

    @property
    def feasible(self) -> np.ndarray:
        """(P,) bool: every cable has a non-empty interval."""
        return np.asarray(~self.empty.any(axis=1))

    @property
    def reasons(self) -> np.ndarray:
        """(P,) str: why a pose's bounds are empty ("" where they are not).

        Names the first cable (0-based) with an empty interval.
        """
        out = np.full(self.code.shape[0], "", dtype=object)
        for p in np.flatnonzero(~self.feasible):
            i = int(np.flatnonzero(self.code[p])[0])
            out[p] = f"cable {i}: {BoundCode(int(self.code[p, i])).message}"
        return out

    def __len__(self) -> int:
        return self.t_lo.shape[0]

    @property
    def t_min(self) -> np.ndarray:
        """Deprecated name of :attr:`t_lo`."""
        return deprecated_alias(self.t_lo, "Bounds.t_min", "t_lo")

    @property
    def t_max(self) -> np.ndarray:
        """Deprecated name of :attr:`t_hi`."""
        return deprecated_alias(self.t_hi, "Bounds.t_max", "t_hi")


def deprecated_alias(value, old: str, new: str):
    """``value``, with a :class:`DeprecationWarning` that ``old`` is now called ``new``."""
    warnings.warn(f"{old} is deprecated: use {new} (the same chord-force bounds [N])", DeprecationWarning,
                  stacklevel=3)
    return value


def tension_bounds(robot: Robot, poses: Poses | ChordGeometry, validity: bool | float = False,
                   k: float | None = None) -> Bounds:
    """Bounds on every cable's force from its tension limits, batched over poses.

    Parameters
    ----------
    robot
        The robot (its cable weights and ``tension_min``/``tension_max`` [N]).
    poses
        :class:`~wrenchset.poses.Poses`, or a precomputed
        :class:`~wrenchset.geometry.ChordGeometry`.
    validity
        Also require the validity criterion of Eq 13, tau_x >= k rho g L
        (``True``: k = 1, as in the paper; a number: k).
    k
        Deprecated: the factor of Eq 13 with ``validity=True``; pass
        ``validity=k`` instead.

    Returns
    -------
    Bounds
        See :func:`chord_force_bounds` for the rule of each bound; the sag
        limit of ``robot.max_sag_ratio`` always applies.
    """
    limits = model_limits(robot, validity_factor(validity, k))
    w = np.ascontiguousarray(robot.weight_per_length, dtype=float)
    tension_min = np.ascontiguousarray(robot.tension_min, dtype=float)
    tension_max = np.ascontiguousarray(robot.tension_max, dtype=float)
    if isinstance(poses, ChordGeometry):
        L = np.ascontiguousarray(poses.length)
        with np.errstate(divide="ignore", invalid="ignore"):
            c = np.ascontiguousarray(poses.cos_beta)
            s = np.ascontiguousarray(poses.sin_beta)
        P = L.shape[0]
        t_lo, t_hi, code = np.empty((P, robot.m)), np.empty((P, robot.m)), np.zeros((P, robot.m), dtype=np.int8)
        run_batch(_bounds_from_chords, P, L, c, s, w, tension_min, tension_max, limits, t_lo, t_hi, code)
    else:
        P = len(poses)
        t_lo, t_hi, c = np.empty((P, robot.m)), np.empty((P, robot.m)), np.empty((P, robot.m))
        code = np.zeros((P, robot.m), dtype=np.int8)
        run_batch(_bounds_from_poses, P, np.ascontiguousarray(poses.position), np.ascontiguousarray(poses.rpy),
                  robot.anchors, robot.attachments, w, tension_min, tension_max, limits, t_lo, t_hi, c, code)
    return Bounds(t_lo, t_hi, t_lo * c, t_hi * c, code, *limits)
