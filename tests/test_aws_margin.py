"""Capacity margin and wrench feasibility: hand-computed values, LP agreement, invariance, batches."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import wrenchset as ws
from aws_cases import corners, hull_facets, lp_feasible, point_robot, robot, singular_cube_robot, statics, twelve_robot
from conftest import CONFIGS
from wrenchset.aws import (
    MarginStatus,
    RequiredWrenchSet,
    Zonotope,
    available_wrench_set,
    capacity_margin,
    required_wrench_set,
    worst_required_wrench,
)
from wrenchset.exceptions import EmptySetError, WrenchError

TMIN, TMAX = 100.0, 1000.0


@pytest.fixture(scope="module")
def axes_robot() -> ws.Robot:
    """A point mass at the origin held by three almost weightless cables along +x, +y, +z:
    W_u = I, so the AWS is the box [TMIN, TMAX]^3.
    """
    return point_robot([[-10.0, 0, 0], [0, -10.0, 0], [0, 0, -10.0]], rho=1e-9, tmin=TMIN, tmax=TMAX, mass=1.0)


# --------------------------------------------------------------------------- hand-computed box
@pytest.mark.parametrize("wrench, expected", [
    ([500.0, 400.0, 300.0], 200.0),   # nearest face z = 100
    ([950.0, 500.0, 500.0], 50.0),    # nearest face x = 1000
    ([1100.0, 500.0, 500.0], -100.0),  # 100 N beyond x = 1000
    ([50.0, 1200.0, 500.0], -200.0),  # the largest facet violation, y = 1000 by 200
    ([100.0, 500.0, 500.0], 0.0),     # on the face x = 100
])
def test_margin_of_a_point_in_a_box(axes_robot, wrench, expected):
    aws = available_wrench_set(axes_robot, [0.0, 0.0, 0.0])
    assert aws.margin(wrench) == pytest.approx(expected, abs=1e-4)
    res = capacity_margin(axes_robot, [[0.0, 0.0, 0.0]], wrench)
    assert res.margin[0] == pytest.approx(expected, abs=1e-4)
    assert res.feasible[0] == (expected >= 0)


def test_margin_of_a_box_in_a_box(axes_robot):
    box = RequiredWrenchSet.box([300.0, 200.0, 400.0], [600.0, 850.0, 500.0])
    assert available_wrench_set(axes_robot, [0.0, 0.0, 0.0]).margin(box) == pytest.approx(100.0, abs=1e-4)
    wide = RequiredWrenchSet.box([300.0, 50.0, 400.0], [600.0, 850.0, 500.0])
    res = capacity_margin(axes_robot, [[0.0, 0.0, 0.0]], wide)
    assert res.margin[0] == pytest.approx(-50.0, abs=1e-4) and not res.feasible[0]
    hull = RequiredWrenchSet.from_vertices([[300.0, 200.0, 400.0], [950.0, 500.0, 500.0]])
    assert capacity_margin(axes_robot, [[0.0, 0.0, 0.0]], hull).margin[0] == pytest.approx(50.0, abs=1e-4)


def test_margin_with_gravity_and_a_payload_range(axes_robot):
    # gravity of 1 kg + 0..50 kg payload along -z, plus a constant applied wrench
    R = (required_wrench_set(axes_robot.with_changes(payload_max=50.0))
         + RequiredWrenchSet.point([500, 500, 1000, 0, 0, 0]))
    # z spans 1000 - 51 g .. 1000 - g: the lightest payload is 9.81 N from TMAX
    assert available_wrench_set(axes_robot, [0.0, 0.0, 0.0]).margin(R) == pytest.approx(9.81, abs=1e-4)


# --------------------------------------------------------------------------- scaled space
def test_margin_is_the_distance_to_the_hull_in_the_scaled_space(suspended):
    position, rpy = [4.0, -3.0, 11.0], [0.05, 0.0, 0.3]
    Wx, fcab, lo, hi = statics(suspended, position, rpy)
    w = fcab + Wx @ (lo + 0.3 * (hi - lo))
    for length in (0.25, 1.0, 4.0):
        scale = np.r_[np.ones(3), np.full(3, 1.0 / length)]
        normals, offsets, _ = hull_facets(corners(Wx, fcab, lo, hi), scale)
        expected = np.min(offsets - normals @ (scale * w))
        res = capacity_margin(suspended, [position], w, rpy=[rpy], characteristic_length=length)
        assert res.characteristic_length == length
        assert res.margin[0] == pytest.approx(expected, rel=1e-9)
    # default: the platform radius, |(0.8, 0.6, 0.5)| m
    assert capacity_margin(suspended, [position], w, rpy=[rpy]).characteristic_length == pytest.approx(1.25 ** 0.5)


# --------------------------------------------------------------------------- agreement with qhull
@pytest.mark.parametrize("config", ["suspended_8x6", "twelve"])
def test_margin_agrees_with_the_hull_of_the_corners(suspended, config):
    # qhull's facets of every corner wrench (each tau_x at a bound, numpy statics) against the
    # kernel's, for the default required set (min over the facets of offset - max over the
    # corners of R of normal . w) and for single wrenches near corners of the AWS, whose margins
    # come from facets of every kind (up to 3 basis rows for 8 cables, up to 6 for 12)
    rob = twelve_robot() if config == "twelve" else suspended
    if config == "twelve":
        position, rpy = np.array([[1.0, -2.0, 12.0]]), np.array([[0.05, -0.03, 0.1]])
    else:  # two poses inside, one at a low corner of the workspace, where the set is not held
        position = np.array([[4.0, -3.0, 11.0], [-12.0, 7.0, 18.0], [15.0, 10.0, 3.0]])
        rpy = np.array([[0.05, 0.0, 0.3], [-0.08, 0.04, -0.1], [0.0, 0.0, 0.0]])
    # besides the default set, one with skew generators as well as a box (kept as columns of
    # the kernel's tableau, the box taken through the normal's components) and three vertices
    skew = RequiredWrenchSet(np.array([50.0, -30.0, -4000.0, 10.0, 0.0, -5.0]),
                             np.array([[150.0, 0.0], [80.0, 40.0], [-300.0, 200.0], [0, 30.0], [20.0, 0], [0, 0]]),
                             np.array([[0.0, 0, 0, 0, 0, 0], [300.0, 100.0, 0, 0, 0, 0], [0, -200.0, 50, 0, 0, 20]]))
    skew = skew + RequiredWrenchSet.box([-100.0, -50.0, -80.0, -20.0, -20.0, -40.0], [100.0, 50.0, 80.0, 20, 20, 40])
    res = capacity_margin(rob, position, rpy=rpy)
    res_skew = capacity_margin(rob, position, skew, rpy=rpy)
    scale = np.r_[np.ones(3), np.full(3, 1.0 / res.characteristic_length)]
    rng = np.random.default_rng(5)
    for p in range(len(position)):
        Wx, fcab, lo, hi = statics(rob, position[p], rpy[p])
        normals, offsets, _ = hull_facets(corners(Wx, fcab, lo, hi), scale)
        for R, got in ((required_wrench_set(rob), res), (skew, res_skew)):
            required = R.at(rob, rpy[p]).corners() * scale
            expected = np.min(offsets - (normals @ required.T).max(axis=1))
            assert got.margin[p] == pytest.approx(expected, rel=1e-9, abs=1e-6)
            assert got.feasible[p] == (expected > 0)
        share = rng.choice([0.02, 0.98], size=(12, rob.m)) + rng.uniform(-0.03, 0.03, (12, rob.m))
        for w in fcab + (lo + share * (hi - lo)) @ Wx.T:
            one = capacity_margin(rob, position[p:p + 1], w, rpy=rpy[p:p + 1])
            assert one.margin[0] == pytest.approx(np.min(offsets - normals @ (scale * w)), rel=1e-9, abs=1e-6)
    if config != "twelve":
        assert res.feasible.tolist() == [True, True, False]


# --------------------------------------------------------------------------- agreement with an LP
@settings(max_examples=8)
@given(seed=st.integers(0, 2**31 - 1))
def test_feasibility_of_the_default_required_set_agrees_with_an_lp(suspended, seed):
    rng = np.random.default_rng(seed)
    lo_ws, hi_ws = suspended.workspace.bounds
    position = lo_ws + rng.uniform(size=3) * (hi_ws - lo_ws)
    rpy = rng.uniform(-0.1, 0.1, 3)
    R = required_wrench_set(suspended)
    res = capacity_margin(suspended, [position], rpy=[rpy])
    aws = available_wrench_set(suspended, position, rpy)
    assert res.margin[0] == pytest.approx(aws.margin(R), rel=1e-9, abs=1e-9)
    if abs(res.margin[0]) < 1e-6 * aws.zonotope.size:
        return
    Wx, fcab, lo, hi = statics(suspended, position, rpy)
    lp = all(lp_feasible(Wx, fcab, lo, hi, w) for w in R.at(suspended, rpy).corners())
    assert bool(res.feasible[0]) == lp == aws.feasible(R)


def test_default_required_set_of_the_robot_file(suspended):
    R = required_wrench_set(suspended).at(suspended)
    # gravity segment x disturbance box (6 generators) x {0, the pushing wrench}
    assert R.generators.shape == (6, 7) and len(R.vertices) == 2
    assert R.centre[2] == pytest.approx(-(300 + 250) * 9.81)
    corner = R.corners()
    assert corner[:, 2].min() == pytest.approx(-800 * 9.81 - 100) and corner[:, 0].max() == pytest.approx(700)
    assert required_wrench_set(suspended, payload=120.0).at(suspended).generators.shape == (6, 6)
    bare = required_wrench_set(suspended, disturbance=False, wrenches=False).at(suspended)
    assert bare.generators.shape == (6, 1) and len(bare.vertices) == 0


def test_worst_required_wrench_is_the_corner_nearest_the_boundary(axes_robot):
    aws = available_wrench_set(axes_robot, [0.0, 0.0, 0.0])  # the box [100, 1000]^3
    required = RequiredWrenchSet.box([400.0, 300.0, 150.0], [600.0, 700.0, 800.0])
    margin, worst = worst_required_wrench(aws, required)
    # the nearest faces: z = 100 (50 N below the set), then x = 1000 (200 N), y = 1000 (300 N)
    assert margin == pytest.approx(50.0, abs=1e-6) and margin == pytest.approx(aws.margin(required), abs=1e-9)
    assert worst[2] == pytest.approx(150.0) and aws.margin(worst) == pytest.approx(50.0, abs=1e-6)
    assert any(np.allclose(worst, c) for c in required.reduced(axes_robot).corners())


def test_worst_required_wrench_needs_a_non_empty_available_set(robocrane):
    with pytest.raises(WrenchError, match="worst_required_wrench: expected an available wrench set, got Zonotope"):
        worst_required_wrench(Zonotope(np.zeros(3), np.eye(3)))
    weak = robocrane.with_changes(tension_min=1.0, tension_max=2.0)  # below the cables' own weight
    with pytest.raises(EmptySetError, match=r"empty at this pose \(cable 0: .*none is the worst"):
        worst_required_wrench(available_wrench_set(weak, [0.0, 0.0, 2.0]))


# --------------------------------------------------------------------------- invariance
@pytest.mark.parametrize("angle, shift", [(0.7, [3.0, -2.0, 1.5]), (-2.1, [-10.0, 4.0, -3.0])])
def test_margin_unchanged_by_a_rigid_motion_of_the_whole_robot(suspended, angle, shift):
    # a centre-of-mass offset makes the gravity moment turn with the platform
    base = robot(suspended.anchors, suspended.attachments, rho=0.58, tmin=100.0, tmax=18000.0, mass=300.0,
                 com=(0.2, -0.1, -0.3), payload=(0.0, 500.0))
    Rz = ws.rotation_matrices([[0.0, 0.0, angle]])[0]
    moved = base.with_changes(anchors=base.anchors @ Rz.T + shift)
    rng = np.random.default_rng(3)
    pos = np.c_[rng.uniform(-19, 19, (20, 2)), rng.uniform(3, 23, 20)]
    rpy = rng.uniform(-0.1, 0.1, (20, 3))
    before = capacity_margin(base, pos, rpy=rpy)
    after = capacity_margin(moved, pos @ Rz.T + shift, rpy=rpy + [0.0, 0.0, angle])
    assert np.allclose(after.margin, before.margin, rtol=1e-9, atol=1e-9 * 1e4)
    assert np.array_equal(after.feasible, before.feasible) and 0 < before.feasible.sum() < 20


# --------------------------------------------------------------------------- batches
@pytest.mark.parametrize("config", ["suspended_8x6", "planar_4x3", "stadium_cam_4x3", "twelve"])
def test_batch_agrees_with_the_polytope_of_each_pose(config):
    rob = twelve_robot() if config == "twelve" else ws.load_robot(CONFIGS / f"{config}.yaml")
    rng = np.random.default_rng(7)
    lo, hi = rob.workspace.bounds if rob.workspace is not None else ([-8, -8, 5.0], [8, 8, 18.0])
    pos = lo + rng.uniform(size=(6, 3)) * (np.asarray(hi) - lo)
    rpy = np.zeros((6, 3)) if rob.motion != "spatial" else rng.uniform(-0.1, 0.1, (6, 3))
    res = capacity_margin(rob, pos, rpy=rpy)
    for p in range(len(pos)):
        aws = available_wrench_set(rob, pos[p], rpy[p])
        assert res.margin[p] == pytest.approx(aws.margin(), rel=1e-9, abs=1e-9)
        assert res.feasible[p] == aws.feasible()
    assert np.all(res.status == MarginStatus.OK)


def test_empty_and_flat_poses_in_a_batch(suspended):
    weak = suspended.with_changes(tension_min=np.r_[1.0, suspended.tension_min[1:]],
                                  tension_max=np.r_[5.0, suspended.tension_max[1:]])
    res = capacity_margin(weak, [[0, 0, 10.0], [2, 2, 12.0]])
    assert np.all(res.status == MarginStatus.EMPTY) and np.all(res.margin == -np.inf) and not res.feasible.any()
    flat = singular_cube_robot()
    res = capacity_margin(flat, [[0.2, 0.1, 3.0], [-0.3, 0.2, 2.5]])
    assert np.all(res.status == MarginStatus.FLAT)
    for p, position in enumerate([[0.2, 0.1, 3.0], [-0.3, 0.2, 2.5]]):
        aws = available_wrench_set(flat, position)
        assert res.margin[p] == aws.margin() <= 1e-9 * aws.zonotope.size
    # a wrench off the flat set's hull is infeasible, by its distance to the hull
    E, e = aws.equalities
    off = aws.centre + 50.0 * E[0]
    res = capacity_margin(flat, [[-0.3, 0.2, 2.5]], off)
    assert not res.feasible[0] and res.margin[0] < -1.0


# --------------------------------------------------------------------------- errors
def test_bad_required_sets(suspended, axes_robot):
    with pytest.raises(WrenchError, match=r"lower corner above upper corner in component\(s\) \[1\]"):
        RequiredWrenchSet.box([0, 5, 0], [1, 1, 1])
    with pytest.raises(WrenchError, match="4 components for a robot of 6 DOF"):
        capacity_margin(suspended, [[0, 0, 10.0]], [1.0, 2.0, 3.0, 4.0])
    with pytest.raises(WrenchError, match=r"expected shape \(k, 6\) or \(k, n\)"):
        RequiredWrenchSet.from_vertices([1.0, 2.0, 3.0])
    with pytest.raises(WrenchError, match="at least one wrench"):
        RequiredWrenchSet.from_vertices(np.zeros((0, 6)))
    with pytest.raises(WrenchError, match="non-finite"):
        RequiredWrenchSet.point([0, 0, np.nan, 0, 0, 0])
    with pytest.raises(WrenchError, match=r"expected 0 <= min <= max \[kg\]"):
        required_wrench_set(suspended, payload=(200.0, 100.0))
    with pytest.raises(WrenchError, match="positive length"):
        capacity_margin(suspended, [[0, 0, 10.0]], characteristic_length=0.0)
    with pytest.raises(WrenchError, match="give both with 6 components"):
        RequiredWrenchSet.point([0, 0, 1.0]) + RequiredWrenchSet.point(np.zeros(6))
    with pytest.raises(WrenchError, match="take it at an orientation first"):
        required_wrench_set(axes_robot).support(np.eye(3))


@pytest.mark.parametrize("payload", ["heavy" * 100, [1.0, 2.0, 3.0], float("nan")])
def test_a_bad_payload_is_refused_with_a_short_message(suspended, payload):
    with pytest.raises(WrenchError, match=r"^payload: expected a number or \(min, max\) \[kg\], got ") as info:
        required_wrench_set(suspended, payload=payload)
    assert len(str(info.value)) < 140


def test_the_values_in_a_message_are_cut_short():
    with pytest.raises(WrenchError, match="^required vertices: non-finite value in ") as info:
        RequiredWrenchSet.from_vertices(np.full((1000, 6), np.nan))
    assert len(str(info.value)) < 140
    with pytest.raises(WrenchError, match="expected numbers, got ") as info:
        RequiredWrenchSet.point(["x" * 1000] * 6)
    assert len(str(info.value)) < 140
