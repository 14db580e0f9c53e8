"""Irvine's parabolic cable: length (Section V.D), end forces (Eq 17), tensions, sag, profile."""

from __future__ import annotations

import mpmath
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import quad

import wrenchset as ws
from wrenchset.cables.parabolic import (
    ASINHC_SERIES_MAX,
    asinhc,
    length_ratio,
    parabolic_cable,
    parabolic_profile,
    parabolic_state,
)
from wrenchset.geometry import chord_geometry

# Chord angles beta_0 from the general to the nearly and exactly vertical, both ways.
steep = st.floats(1e-12, 1e-2).map(lambda d: np.pi / 2 - d)
betas = st.one_of(st.floats(-np.pi / 2, np.pi / 2), steep, steep.map(lambda b: -b),
                  st.sampled_from([-np.pi / 2, np.pi / 2, 0.0]))
# eps = rho g L / (2 t): from a taut cable with tiny sag to a slack-looking one.
sag_parameters = st.floats(-9.0, 1.5).map(lambda e: 10.0**e)


def chord(beta: float) -> tuple[float, float]:
    c, s = np.cos(beta), np.sin(beta)
    return (0.0 if abs(beta) == np.pi / 2 else c), s


def profile_arc_length(c: float, s: float, eps: float) -> float:
    """l / L by quadrature of the profile of Eq 8 parametrised by u = x / B_x.

    With L = 1: x = c u, z = s u - eps u (1 - u) (Eq 8 with rho g L / (2 tau_x B_x) = eps / c^2),
    so |d(x, z)/du| = sqrt(c^2 + (s - eps (1 - 2 u))^2).
    """
    lowest = 0.5 * (1.0 - s / eps)  # where dz/du = 0: the integrand's kink when c = 0
    points = [lowest] if 0.0 < lowest < 1.0 else None
    value, _ = quad(lambda u: np.hypot(c, s - eps * (1.0 - 2.0 * u)), 0.0, 1.0, points=points,
                    epsabs=0.0, epsrel=1e-13, limit=200)
    return value


def paper_length(c, s, eps, sqrt=np.sqrt, log=np.log):
    """Section V.D as printed, with L = 1: B_x = c, tan(beta_0) = s / c, r = rho g L / tau_x = 2 eps / c."""
    r = 2 * eps / c
    k1, k2 = s / c + r / 2, s / c - r / 2
    c1, c2 = sqrt(1 + k1**2), sqrt(1 + k2**2)
    return c * (c1 * k1 - c2 * k2 + log((c1 + k1) / (c2 + k2))) / (2 * r)


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
@given(betas, sag_parameters)
def test_length_matches_quadrature_of_the_profile(beta, eps):
    c, s = chord(beta)
    assert length_ratio(c, s, eps) == pytest.approx(profile_arc_length(c, s, eps), rel=1e-9)


@given(st.floats(-1.3, 1.3), st.floats(-3.0, 0.3).map(lambda e: 10.0**e))
def test_length_matches_the_papers_closed_form_where_it_is_well_conditioned(beta, eps):
    c, s = chord(beta)
    assert length_ratio(c, s, eps) == pytest.approx(paper_length(c, s, eps), rel=1e-11)


@given(betas, sag_parameters)
def test_length_matches_the_papers_closed_form_in_high_precision(beta, eps):
    c, s = chord(beta)
    with mpmath.workdps(60):
        if c == 0.0:  # the closed form's limit B_x -> 0: straight up or down, plus the loop below
            mc, ms, me = mpmath.mpf(0), mpmath.mpf(s), mpmath.mpf(eps)
            f = lambda y: y * abs(y) / 2  # noqa: E731 - antiderivative of |y|
            exact = (f(ms + me) - f(ms - me)) / (2 * me)
        else:
            mc, ms, me = mpmath.mpf(c), mpmath.mpf(s), mpmath.mpf(eps)
            exact = paper_length(mc, ms, me, sqrt=mpmath.sqrt, log=mpmath.log)
    assert length_ratio(c, s, eps) == pytest.approx(float(exact), rel=2e-15)


@given(st.one_of(st.floats(-0.5, 0.5), st.floats(-ASINHC_SERIES_MAX, ASINHC_SERIES_MAX)))
def test_asinhc_within_one_ulp(x):
    """asinh(x) / x, from its series below ASINHC_SERIES_MAX and from libm above, against 60 digits."""
    with mpmath.workdps(60):
        exact = float(mpmath.asinh(mpmath.mpf(x)) / mpmath.mpf(x)) if x != 0.0 else 1.0
    assert abs(asinhc(x) - exact) <= np.spacing(exact)


def test_length_of_a_taut_cable_is_its_chord():
    assert length_ratio(0.6, -0.8, 0.0) == 1.0
    # Small sag lengthens the cable by (eps c)^2 / 6 to first order.
    assert length_ratio(0.6, -0.8, 1e-3) - 1.0 == pytest.approx((1e-3 * 0.6) ** 2 / 6, rel=1e-4)


def test_end_forces_and_tensions_follow_eq17_and_eq27():
    t, c, s, L, w = 1500.0, 0.6, -0.8, 12.0, 3.4
    tau_x, tau_z, length, t_a, t_b = parabolic_cable(t, c, s, L, w)
    assert tau_x == pytest.approx(t * c, rel=1e-15)
    assert tau_z == pytest.approx(w * L / 2 + tau_x * s / c, rel=1e-14)  # Eq 17
    assert length == pytest.approx(L * profile_arc_length(c, s, w * L / (2 * t)), rel=1e-12)
    assert t_b == pytest.approx(np.hypot(tau_x, tau_z), rel=1e-15)
    assert t_a == pytest.approx(np.hypot(tau_x, tau_z - w * length), rel=1e-15)  # Eq 29 with the arc length
    assert t_a > t_b  # the anchor is above: it carries the cable's weight too


def test_a_vertical_cable_carries_its_whole_weight_at_the_top():
    load, L, w = 900.0, 7.0, 4.0
    t = load + w * L / 2  # the chord force at a vertical chord is the mean tension
    tau_x, tau_z, length, t_a, t_b = parabolic_cable(t, 0.0, -1.0, L, w)
    assert (tau_x, length) == (0.0, L)
    assert tau_z == pytest.approx(-load, rel=1e-15)
    assert t_b == pytest.approx(load, rel=1e-15)
    assert t_a == pytest.approx(load + w * L, rel=1e-15)


def test_weightless_cable_at_zero_force_is_straight():
    assert parabolic_cable(0.0, 0.6, -0.8, 5.0, 0.0)[2] == 5.0
    assert np.isnan(parabolic_cable(0.0, 0.6, -0.8, 5.0, 1.0)[2])


def _state(t, beta, L, w):
    t, L = np.atleast_2d(t).astype(float), np.atleast_2d(L).astype(float)
    c, s = np.cos(beta) * np.ones_like(t), np.sin(beta) * np.ones_like(t)
    return parabolic_state(t, L, c, s, np.atleast_1d(w))


@given(st.floats(-1.4, 1.4), st.floats(1.0, 60.0), st.floats(0.1, 5.0), st.floats(0.05, 20.0))
def test_state_fields(beta, L, w, ratio):
    """Sag (Eq 11), validity ratio (Eq 13), maximal tension at the higher end."""
    t = ratio * w * L / max(np.cos(beta), 1e-3)
    st_ = _state(t, beta, L, w)
    tau_x, bx = st_.tau_x[0, 0], L * np.cos(beta)
    assert st_.validity_ratio[0, 0] == pytest.approx(tau_x / (w * L), rel=1e-14)
    assert st_.sag[0, 0] == pytest.approx(-w * bx * L / (8 * tau_x), rel=1e-13)
    assert st_.tension_max[0, 0] == max(st_.tension_a[0, 0], st_.tension_b[0, 0])
    if ratio >= 1.0 and abs(beta) >= 0.2:
        # Where the model is valid (Eq 13), the higher end carries the most, as on a
        # catenary (T_B - T_A = rho g B_z there); far outside it, the parabola may disagree.
        higher_end = st_.tension_b if beta > 0 else st_.tension_a
        assert st_.tension_max[0, 0] == higher_end[0, 0]
    assert st_.chord_force[0, 0] == t


def test_the_massless_cable_is_straight_with_one_tension():
    st_ = parabolic_state(np.array([[300.0]]), np.array([[8.0]]), np.array([[0.6]]), np.array([[0.8]]),
                          np.zeros(1), np.array([3.0]))
    assert st_.length[0, 0] == 8.0
    assert st_.tension_a[0, 0] == pytest.approx(300.0, rel=1e-15)
    assert st_.tension_b[0, 0] == pytest.approx(300.0, rel=1e-15)
    assert st_.validity_ratio[0, 0] == pytest.approx(300.0 * 0.6 / (3.0 * 8.0), rel=1e-15)
    assert st_.sag[0, 0] == 0.0


def test_profile_runs_from_anchor_to_attachment_with_the_sag_of_eq11(robocrane):
    poses = ws.as_poses([[0.5, -1.0, 0.0], [2.0, 0.5, 4.0]])
    result = ws.solve_statics(robocrane, poses, model="parabolic")
    geom = chord_geometry(robocrane, poses)
    pts = parabolic_profile(geom, result.cables.chord_force, robocrane.weight_per_length, robocrane.anchors, 201)
    assert np.allclose(pts[:, :, 0], robocrane.anchors, rtol=0, atol=1e-12)
    assert np.allclose(pts[:, :, -1], robocrane.anchors + geom.chord, rtol=0, atol=1e-12)
    # Vertical distance to the chord at mid-span is Eq 11's maximal sag.
    mid = pts[:, :, 100, 2] - (robocrane.anchors[:, 2] + 0.5 * geom.rise)
    assert np.allclose(mid, result.cables.sag, rtol=1e-12, atol=0)
    # The polygon through the profile tends to the closed-form length (error ~ 1/points^2).
    polygon = np.linalg.norm(np.diff(pts, axis=2), axis=-1).sum(-1)
    assert np.allclose(polygon, result.cables.length, rtol=1e-6, atol=0)
    assert np.all(polygon <= result.cables.length)
