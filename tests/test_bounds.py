"""Bounds on the chord forces from the tension limits (wrenchset.bounds)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import wrenchset as ws
from wrenchset.bounds import (
    BoundCode,
    _bounds_from_chords,
    _hanging_bound,
    cable_bound,
    chord_force_bounds,
    sag_factor,
    tension_bounds,
)
from wrenchset.bounds import _least_tension_slope as least_tension
from wrenchset.cables.parabolic import parabolic_cable


def max_tension(t, c, s, L, w):
    return max(parabolic_cable(t, c, s, L, w)[3:])


cables = st.tuples(
    st.floats(0.5, 80.0),                      # L [m]
    st.floats(-np.pi / 2, np.pi / 2),          # beta_0
    st.one_of(st.just(0.0), st.floats(1e-3, 40.0)),  # rho g [N/m]
    st.floats(500.0, 1e5),                     # tension.max [N]
    st.floats(0.0, 0.2),                       # tension.min / tension.max
)


@given(cables)
def test_upper_bound_is_exact(cable):
    L, beta, w, tmax, fmin = cable
    c, s = np.cos(beta), np.sin(beta)
    lo, hi = chord_force_bounds(L, c, s, w, fmin * tmax, tmax, 0.0, 0.0)
    if not lo <= hi:
        return
    assert max_tension(hi, c, s, L, w) == pytest.approx(tmax, rel=1e-9)
    # the bound is the largest feasible force: a little more breaks the limit
    assert max_tension(hi * (1 + 1e-6), c, s, L, w) > tmax


@given(cables)
def test_lower_bound_is_exact(cable):
    L, beta, w, tmax, fmin = cable
    c, s = np.cos(beta), np.sin(beta)
    tmin = max(fmin * tmax, 1.0)
    lo, hi = chord_force_bounds(L, c, s, w, tmin, tmax, 0.0, 0.0)
    if not lo <= hi:
        return
    least = least_tension(lo, c, s, L, w)[0]
    if max_tension(lo, c, s, L, w) >= tmax * (1 - 1e-9):
        return  # raised by the sag (T_A = tension.max there), checked below
    assert least == pytest.approx(tmin, rel=1e-9)
    assert least_tension(lo * (1 - 1e-6), c, s, L, w)[0] < tmin


def test_least_tension_along_sampled_profile():
    """The least tension of Eq 27 sampled along the cable matches the rule of the bound."""
    L, c, s, w = 30.0, np.cos(1.2), np.sin(1.2), 30.0  # steep, rising to B: the lowest point is A
    lo, hi = chord_force_bounds(L, c, s, w, 500.0, 20000.0, 0.0, 0.0)
    tau_x, tau_z, length, ta, tb = parabolic_cable(lo, c, s, L, w)
    u = np.linspace(0.0, length, 2001)
    tension = np.hypot(tau_x, tau_z - w * (length - u))
    assert tension.min() == pytest.approx(500.0, rel=1e-9)
    # the conservative rule tau_x >= tension.min would need 500 / c: far more
    assert lo < 0.7 * 500.0 / c


def test_massless_limit():
    lo, hi = chord_force_bounds(10.0, 0.6, -0.8, 0.0, 100.0, 5000.0, 0.0, 0.0)
    assert (lo, hi) == pytest.approx((100.0, 5000.0), rel=1e-15)


def test_vertical_hanging_cable():
    # T_A = t + rho g L at the anchor above: t_hi = tension.max - rho g L / 2 ... with l = L
    L, w = 10.0, 20.0
    lo, hi = chord_force_bounds(L, 0.0, -1.0, w, 50.0, 1000.0, 0.0, 0.0)
    assert hi == pytest.approx(1000.0 - 0.5 * w * L, rel=1e-12)
    assert lo == pytest.approx(50.0 + 0.5 * w * L, rel=1e-12)


def test_sag_raises_the_lower_bound():
    """With no minimal tension, a tiny force makes the sag (and T_A) huge: t_lo comes from T_A = tension.max."""
    L, c, s, w, tmax = 50.0, 0.9, -np.sqrt(1 - 0.81), 30.0, 2000.0
    lo, hi = chord_force_bounds(L, c, s, w, 0.0, tmax, 0.0, 0.0)
    assert 0.0 < lo < hi
    assert max_tension(lo, c, s, L, w) == pytest.approx(tmax, rel=1e-9)
    assert max_tension(0.5 * (lo + hi), c, s, L, w) < tmax


def test_sag_limit_bound():
    """t >= q rho g L: the mid-span sag rho g L^2 / (8 t) is then at most max_sag_ratio times the chord."""
    L, c, s, w = 1.0, 0.8, -0.6, 20.0
    q = sag_factor(0.5)
    assert q == 0.25 and sag_factor(np.inf) == 0.0
    lo, hi = chord_force_bounds(L, c, s, w, 0.0, 1e4, 0.0, q)
    assert lo == q * w * L and w * L * L / (8 * lo) == pytest.approx(0.5 * L, rel=1e-15)
    # without it, tension.min = 0 lets the force fall to where the sag makes T_A reach tension.max
    unlimited = chord_force_bounds(L, c, s, w, 0.0, 1e4, 0.0, 0.0)[0]
    assert unlimited < 1e-2 * lo and max_tension(unlimited, c, s, L, w) == pytest.approx(1e4, rel=1e-9)
    # tension.min above it: the sag limit does not bind
    assert chord_force_bounds(L, c, s, w, 100.0, 1e4, 0.0, q)[0] == chord_force_bounds(L, c, s, w, 100.0, 1e4,
                                                                                        0.0, 0.0)[0]


def test_sag_limit_beyond_tension_max_empties_the_bounds():
    L, c, s, w = 40.0, 1.0, 0.0, 30.0
    lo, hi, code = cable_bound(L, c, s, w, 0.0, 2000.0, 0.0, sag_factor(0.01))
    assert lo > hi and code == BoundCode.SAG
    assert BoundCode.SAG.message == "the sag limit (cable.max_sag_ratio) needs more force than tension.max allows"


def test_validity_bound():
    L, c, s, w = 20.0, 0.8, -0.6, 10.0
    lo, hi = chord_force_bounds(L, c, s, w, 1.0, 1e4, 2.0, 0.0)
    assert lo * c == pytest.approx(2.0 * w * L)


odd = st.sampled_from([0.0, -1.0, np.inf, -np.inf, np.nan])
pose_cables = st.lists(st.tuples(
    st.one_of(st.floats(0.5, 80.0), odd),                            # L [m]
    st.one_of(st.floats(-np.pi / 2, np.pi / 2), odd),                # beta_0
    st.one_of(st.just(0.0), st.floats(1e-3, 40.0), odd),             # rho g [N/m]
    st.one_of(st.floats(50.0, 1e5), odd),                            # tension.max [N]
    st.one_of(st.just(0.0), st.floats(0.0, 1.05), odd),              # tension.min / tension.max (> 1: crossing)
), min_size=1, max_size=12)


@given(pose_cables, st.sampled_from([0.0, 1.0, 3.0]), st.sampled_from([0.0, 0.125, 2.0]))
def test_vectorised_pass_gives_the_scalar_bounds_to_the_bit(cables, k, q):
    """cable_bounds_into (a branch-free pass, then the scalar bound for the cables it leaves)
    equals cable_bound cable by cable, bounds and codes, in every case.
    """
    L, beta, w, tmax, fmin = (np.array(x) for x in zip(*cables, strict=True))
    with np.errstate(invalid="ignore"):  # the odd values make NaN here, on purpose
        c, s = np.cos(beta), np.sin(beta)
        tmin = fmin * tmax
    m = len(L)
    lo, hi, code = np.empty((1, m)), np.empty((1, m)), np.zeros((1, m), dtype=np.int8)
    _bounds_from_chords(0, 1, L[None], c[None], s[None], w, tmin, tmax, (k, q), lo, hi, code)
    for i in range(len(L)):
        expected = cable_bound(L[i], c[i], s[i], w[i], tmin[i], tmax[i], k, q)
        np.testing.assert_array_equal([lo[0, i], hi[0, i], code[0, i]], expected)


def test_hanging_cables_take_the_branch_free_pass(suspended):
    """The pass does the work at the shipped robot's poses (so the test above is not vacuous)."""
    rng = np.random.default_rng(5)
    lo, hi = suspended.workspace.bounds
    geo = ws.chord_geometry(suspended, ws.as_poses(rng.uniform(lo, hi, (40, 3)), rng.uniform(-0.05, 0.05, (40, 3))))
    w, tmin, tmax = suspended.weight_per_length, suspended.tension_min, suspended.tension_max
    done = 0
    for p in range(40):
        for i in range(suspended.m):
            args = geo.length[p, i], geo.cos_beta[p, i], geo.sin_beta[p, i], w[i], tmin[i], tmax[i], 0.0, 0.125
            t_lo, t_hi, ok = _hanging_bound(*args)
            if ok:
                done += 1
                assert (t_lo, t_hi, 0) == cable_bound(*args)
    assert done == 40 * suspended.m


def test_the_robot_sag_limit_applies_by_default(suspended):
    """tension.min = 0: the default cable.max_sag_ratio (1) is the lower bound of every heavy cable."""
    assert suspended.max_sag_ratio == 1.0
    slack = suspended.with_changes(tension_min=np.zeros(8))
    poses = ws.as_poses([[0.0, 0.0, 10.0], [5.0, -3.0, 15.0]])
    b = tension_bounds(slack, poses)
    L = ws.chord_geometry(slack, poses).length
    np.testing.assert_allclose(b.t_lo, slack.weight_per_length * L / 8.0, rtol=1e-15)
    assert b.sag == 0.125 and b.feasible.all()
    off = tension_bounds(slack.with_changes(max_sag_ratio=np.inf), poses)
    assert off.sag == 0.0 and (off.t_lo < 0.05 * b.t_lo).all()


def test_batched_bounds_from_poses_and_geometry(suspended):
    rng = np.random.default_rng(3)
    poses = ws.as_poses(rng.uniform([-15, -10, 3], [15, 10, 20], (50, 3)), rng.uniform(-0.2, 0.2, (50, 3)))
    b = tension_bounds(suspended, poses)
    g = tension_bounds(suspended, ws.chord_geometry(suspended, poses))
    np.testing.assert_allclose(b.t_hi, g.t_hi, rtol=1e-13)
    np.testing.assert_allclose(b.t_lo, g.t_lo, rtol=1e-13)
    geo = ws.chord_geometry(suspended, poses)
    np.testing.assert_allclose(b.tau_x_max, b.t_hi * geo.cos_beta, rtol=1e-13)
    assert b.t_hi.shape == (50, suspended.m) and b.feasible.all() and (b.reasons == "").all()
    w = suspended.weight_per_length
    for p in range(0, 50, 7):
        for i in range(suspended.m):
            c, s, L = geo.cos_beta[p, i], geo.sin_beta[p, i], geo.length[p, i]
            assert max_tension(b.t_hi[p, i], c, s, L, w[i]) == pytest.approx(suspended.tension_max[i], rel=1e-9)


def test_empty_bounds_and_reasons(suspended):
    pose = ws.as_poses([[0.0, 0.0, 10.0]])
    weak = suspended.with_changes(tension_min=np.r_[1.0, np.full(7, 100.0)],  # max below the cable's weight
                                  tension_max=np.r_[20.0, np.full(7, 18000.0)])
    b = tension_bounds(weak, pose)
    assert b.code[0, 0] == BoundCode.WEIGHT and b.code[0, 1:].tolist() == [0] * 7
    assert b.reasons[0] == "cable 0: " + BoundCode.WEIGHT.message
    crossing = suspended.with_changes(tension_min=np.full(8, 17990.0))
    assert (tension_bounds(crossing, pose).code == BoundCode.CROSSING).any()
    b = tension_bounds(suspended, pose, validity=1e4)
    assert (b.code == BoundCode.VALIDITY).all() and not b.feasible[0]
    b = tension_bounds(suspended.with_changes(max_sag_ratio=1e-4), pose)
    assert (b.code == BoundCode.SAG).all() and b.reasons[0] == "cable 0: " + BoundCode.SAG.message
    on_anchor = ws.as_poses([suspended.anchors[0] - suspended.attachments[0]])
    b = tension_bounds(suspended, on_anchor)
    assert b.code[0, 0] == BoundCode.ZERO_CHORD and "zero chord" in b.reasons[0]


def test_the_older_names_of_the_bounds_and_of_the_validity_factor_still_work_with_a_warning(suspended):
    """t_min/t_max are t_lo/t_hi, and validity=True, k=K is validity=K, each with a DeprecationWarning."""
    pose = ws.as_poses([[2.0, -1.0, 9.0]])
    b = tension_bounds(suspended, pose, validity=2.5)
    with pytest.warns(DeprecationWarning, match="t_lo"):
        assert b.t_min is b.t_lo
    with pytest.warns(DeprecationWarning, match="t_hi"):
        assert b.t_max is b.t_hi
    with pytest.warns(DeprecationWarning, match="validity=k"):
        old = tension_bounds(suspended, pose, validity=True, k=2.5)
    np.testing.assert_array_equal(old.t_lo, b.t_lo)
    assert old.validity == b.validity == 2.5
    with pytest.warns(DeprecationWarning):
        assert tension_bounds(suspended, pose, validity=False, k=2.5).validity == 0.0
    aws = ws.available_wrench_set(suspended, [2.0, -1.0, 9.0], validity=2.5)
    np.testing.assert_array_equal(aws.t_lo, b.t_lo[0])
    with pytest.warns(DeprecationWarning, match="t_hi"):
        assert aws.t_max is aws.t_hi


@pytest.mark.parametrize("validity, factor", [(False, 0.0), (None, 0.0), (True, 1.0), (0, 0.0), (1, 1.0), (2.5, 2.5),
                                              (np.True_, 1.0), (np.float64(0.5), 0.5)])
def test_one_validity_option_gives_the_factor_of_eq_13(validity, factor):
    from wrenchset.bounds import validity_factor

    assert validity_factor(validity) == factor


@pytest.mark.parametrize("bad", [-1.0, float("nan"), float("inf"), "high", [1.0]])
def test_a_bad_validity_option_is_one_error_naming_it(bad):
    from wrenchset.bounds import validity_factor
    from wrenchset.exceptions import DistributionError

    with pytest.raises(DistributionError, match="validity: expected True, False or a factor k >= 0"):
        validity_factor(bad)
