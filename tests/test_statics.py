"""Platform statics: f_e, W_x and f_cab (Eqs 19-25), the square solve (Eq 26), statuses."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import wrenchset as ws
from reference import (
    MODELS,
    equilibrium_error,
    gravity_wrench,
    plane_columns,
    point_robot,
    robots_and_poses,
    rotation,
    spatial_robot,
)
from wrenchset.statics import equilibrium_residual


def robocrane_poses(count: int, seed: int = 3) -> ws.Poses:
    rng = np.random.default_rng(seed)
    angle, radius = rng.uniform(0, 2 * np.pi, count), 2.5 * np.sqrt(rng.uniform(0, 1, count))
    position = np.column_stack([radius * np.cos(angle), radius * np.sin(angle), rng.uniform(0, 5, count)])
    return ws.as_poses(position, rng.uniform(-0.15, 0.15, (count, 3)))


def planar_robot() -> ws.Robot:
    return ws.robot_from_mapping({
        "name": "planar", "motion": "planar", "platform": {"mass": 80.0, "center_of_mass": [0.0, 0.0, -0.4]},
        "cable": {"linear_density": 0.4, "axial_stiffness": 4e6, "tension": {"min": 0.0, "max": 1e6}},
        # the third cable crosses over to hold the platform's tilt
        "anchors": [[-12.0, 0, 10.0], [12.0, 0, 10.0], [12.0, 0, 10.0]],
        "attachments": [[-0.5, 0, 0.0], [0.5, 0, 0.0], [-0.5, 0, 0.0]],
    })


def assert_balanced(robot, result, payload=None, wrench=None):
    """Every pose that is ok balances f_e to 1e-9, checked with Eq 5 built here."""
    poses = result.poses
    payload = np.broadcast_to(robot.payload_min if payload is None else payload, (len(poses),))
    for p in np.flatnonzero(result.ok):
        fe = gravity_wrench(robot, poses.rpy[p], payload[p])
        if wrench is not None:
            fe = fe + np.atleast_2d(wrench)[min(p, len(np.atleast_2d(wrench)) - 1)]
        err = equilibrium_error(robot, poses.position[p], poses.rpy[p], result.cables.tau_x[p],
                                result.cables.tau_z[p], fe)
        assert err <= 1e-9, (result.model, p, err)


@pytest.mark.parametrize("model", MODELS)
def test_every_model_balances_the_platform(robocrane, model):
    poses = robocrane_poses(40)
    payload = np.linspace(0.0, robocrane.payload_max, 40)
    result = ws.solve_statics(robocrane, poses, model=model, payload=payload)
    assert np.all(result.ok)
    assert_balanced(robocrane, result, payload)
    assert np.all(result.residual <= 1e-10)


@given(robots_and_poses())
def test_random_robots_balance_in_every_model(case):
    robot, position, rpy, payload = case
    for model in MODELS:
        result = ws.solve_statics(robot, position, rpy, model=model, payload=payload)
        assert result.status_labels() == ["ok"], model
        assert np.all(result.cables.tau_x >= 0.0)
        assert_balanced(robot, result, payload)


def test_gravity_acts_at_the_centre_of_mass(robocrane):
    offset = robocrane.with_changes(center_of_mass=[0.05, -0.04, -0.3])
    poses = robocrane_poses(5)
    fe = ws.external_wrench(offset, poses, payload=100.0)
    for p in range(5):
        assert np.allclose(fe[p], gravity_wrench(offset, poses.rpy[p], 100.0), rtol=0, atol=1e-12)
    assert np.all(np.abs(fe[:, 3:5]) > 1.0)  # the moment of gravity about O_B
    for model in MODELS:
        result = ws.solve_statics(offset, poses, model=model, payload=100.0)
        assert np.all(result.ok)
        assert_balanced(offset, result, 100.0)


def test_applied_wrench_and_payload_per_pose(robocrane):
    poses = robocrane_poses(6)
    payload = np.array([0.0, 50.0, 100.0, 200.0, 300.0, 450.0])
    wrench = np.array([30.0, -20.0, -100.0, 5.0, -4.0, 3.0])
    for model in MODELS:
        result = ws.solve_statics(robocrane, poses, model=model, payload=payload, wrench=wrench)
        assert np.all(result.ok)
        assert_balanced(robocrane, result, payload, wrench)
        one = ws.solve_statics(robocrane, poses[3], model=model, payload=200.0, wrench=wrench)
        assert np.allclose(one.cables.tension_max[0], result.cables.tension_max[3], rtol=1e-12, atol=0)


def test_external_wrench_rows_and_errors():
    robot = planar_robot()
    poses = ws.as_poses([[0, 0, 0], [1, 0, 1]], [[0, 0.1, 0], [0, -0.2, 0]])
    fe = ws.external_wrench(robot, poses, payload=[0.0, 20.0], wrench=[1, 2, 3, 4, 5, 6])
    for p, load in enumerate((0.0, 20.0)):
        assert np.allclose(fe[p], gravity_wrench(robot, poses.rpy[p], load) + [1, 3, 5], rtol=0, atol=1e-12)
    with pytest.raises(ws.PoseError, match="payload: expected a number or 2 values"):
        ws.external_wrench(robot, poses, payload=[1.0, 2.0, 3.0])
    with pytest.raises(ws.PoseError, match=r"wrench: expected shape"):
        ws.external_wrench(robot, poses, wrench=[1.0, 2.0])
    with pytest.raises(ws.PoseError, match="wrench: non-finite"):
        ws.external_wrench(robot, poses, wrench=[np.nan, 0, 0])


def test_wrench_matrix_and_cable_weight_are_eqs_20_to_25(robocrane):
    poses = robocrane_poses(4)
    W = ws.wrench_matrix(robocrane, poses)
    Wc = ws.wrench_matrix(robocrane, poses, basis="chord")
    fcab = ws.cable_weight_wrench(robocrane, poses)
    for p in range(4):
        w1, w3, span, rise = plane_columns(robocrane, poses.position[p], poses.rpy[p])
        tan_beta = rise / span
        assert np.allclose(W[p], w1 + w3 * tan_beta, rtol=1e-13, atol=1e-13)  # r_i of Eq 18
        cos_beta = span / np.hypot(span, rise)
        assert np.allclose(Wc[p], W[p] * cos_beta, rtol=1e-13, atol=1e-13)
        half_weight = robocrane.weight_per_length * np.hypot(span, rise) / 2
        assert np.allclose(fcab[p], w3 @ half_weight, rtol=1e-13, atol=1e-12)  # Eqs 21, 25
    with pytest.raises(ws.ModelError, match="basis must be .tau_x."):
        ws.wrench_matrix(robocrane, poses, basis="tension")


def test_wrench_matrix_and_cable_weight_take_the_chords_given_or_need_poses(robocrane):
    poses = robocrane_poses(3)
    geometry = ws.chord_geometry(robocrane, poses)
    np.testing.assert_array_equal(ws.wrench_matrix(robocrane, geometry=geometry), ws.wrench_matrix(robocrane, poses))
    np.testing.assert_array_equal(ws.cable_weight_wrench(robocrane, geometry=geometry),
                                  ws.cable_weight_wrench(robocrane, poses))
    both_none = r"give the poses or their chord geometry \(both are None\)$"
    with pytest.raises(ws.PoseError, match=r"^wrench_matrix: " + both_none):
        ws.wrench_matrix(robocrane)
    with pytest.raises(ws.PoseError, match=r"^cable_weight_wrench: " + both_none):
        ws.cable_weight_wrench(robocrane, None, None)


def test_point_and_planar_robots():
    point = point_robot([[-20, -15, 25], [20, -15, 25], [0, 25, 25]], density=0.8)
    planar = planar_robot()
    for robot, positions, rpy in ((point, [[1.0, 0.0, 2.0], [-2.0, 0.0, 0.0]], [0, 0, 0]),
                                  (planar, [[1.0, 0.0, 2.0], [2.0, 0.0, 5.0]], [0, 0.05, 0])):
        for model in MODELS:
            result = ws.solve_statics(robot, positions, rpy, model=model, payload=10.0,
                                      wrench=[5.0, 0.0, 0.0])
            assert np.all(result.ok), (robot.name, model)
            assert result.external_wrench.shape == (2, 3)
            assert_balanced(robot, result, 10.0, np.array([5.0, 0.0, 0.0, 0.0, 0.0, 0.0])[list(robot.wrench_rows)])


def test_a_mixed_batch_gets_one_status_per_pose_and_never_raises(robocrane):
    # ok, slack (far outside the base: a cable would push), singular (a cable of zero length).
    poses = [[0.0, 0.0, 1.0], [30.0, 0.0, 0.0], robocrane.anchors[0] - robocrane.attachments[0], [1.0, -1.0, 2.0]]
    for model in MODELS:
        result = ws.solve_statics(robocrane, poses, model=model)
        assert result.status_labels() == ["ok", "slack", "singular", "ok"], model
        assert np.all(np.isfinite(result.cables.tension_max[result.ok]))
        records = result.to_records()
        assert [r["status"] for r in records] == result.status_labels()


def test_coplanar_robot_is_singular():
    ring = np.array([[np.cos(a), np.sin(a), 0.0] for a in np.linspace(0, 2 * np.pi, 7)[:-1]])
    robot = spatial_robot(10.0 * ring, 0.5 * np.roll(ring, 1, axis=0))
    for model in MODELS:
        result = ws.solve_statics(robot, [[0.0, 0.0, 0.0], [0.3, 0.1, 0.0]], model=model)
        assert result.status_labels() == ["singular", "singular"], model
        assert np.all(np.isnan(result.cables.tau_x))


def test_slack_when_a_cable_would_push(robocrane):
    # A strong sideways push at the centre: the cables on the far side would have to push.
    for model in MODELS:
        result = ws.solve_statics(robocrane, [0.0, 0.0, 0.0], model=model, wrench=[5000.0, 0, 0, 0, 0, 0])
        assert result.status_labels() == ["slack"], model
    assert np.any(ws.solve_statics(robocrane, [0.0, 0.0, 0.0], model="parabolic",
                                   wrench=[5000.0, 0, 0, 0, 0, 0]).cables.tau_x < 0)


def test_square_statics_needs_as_many_cables_as_dof():
    robot = point_robot([[-20, -15, 25], [20, -15, 25], [0, 25, 25], [0, 0, 30]])
    for model in MODELS:
        with pytest.raises(ws.ModelError, match="as many cables as DOF"):
            ws.solve_statics(robot, [0.0, 0.0, 0.0], model=model)
    with pytest.raises(ws.ModelError, match="unknown cable model"):
        ws.solve_statics(robot, [0.0, 0.0, 0.0], model="rigid")


def _turn_and_shift(robot: ws.Robot, position, rpy, angle: float, shift):
    Rz = rotation((0.0, 0.0, angle))
    moved = robot.with_changes(anchors=robot.anchors @ Rz.T + shift)
    return moved, Rz @ position + shift, np.asarray(rpy) + [0.0, 0.0, angle]


@given(robots_and_poses(), st.floats(-np.pi, np.pi), st.lists(st.floats(-50.0, 50.0), min_size=3, max_size=3))
def test_tensions_do_not_depend_on_the_fixed_frame(case, angle, shift):
    """Turning the whole robot about z, and moving the fixed frame's origin, changes no tension."""
    robot, position, rpy, payload = case
    if robot.motion == "point":
        rpy = np.zeros(3)  # a point platform has no orientation: turning it is turning its anchors only
    moved, position2, rpy2 = _turn_and_shift(robot, position, rpy, angle, np.array(shift))
    if robot.motion == "point":
        rpy2 = np.zeros(3)
    for model in MODELS:
        a = ws.solve_statics(robot, position, rpy, model=model, payload=payload).cables
        b = ws.solve_statics(moved, position2, rpy2, model=model, payload=payload).cables
        for field in ("tau_x", "tau_z", "tension_a", "tension_b", "length"):
            assert np.allclose(getattr(a, field), getattr(b, field), rtol=1e-9, atol=1e-9), (model, field)


def test_equilibrium_residual_is_relative():
    W = np.array([[[1.0, 0.0], [0.0, 2.0]]])
    assert equilibrium_residual(W, np.array([[3.0, 4.0]]), np.zeros((1, 2)), np.array([[3.0, 8.0]]))[0] == 0.0
    r = equilibrium_residual(W, np.array([[3.0, 4.0]]), np.zeros((1, 2)), np.array([[3.0, 8.008]]))[0]
    assert r == pytest.approx(0.008 / 8.008, rel=1e-12)


def test_small_and_large_batches_give_the_same_numbers(robocrane):
    """Small batches run on one thread, large ones on all: the same kernels, the same results."""
    import numba

    from wrenchset.parallel import SERIAL_BATCH

    threads = numba.get_num_threads()
    poses = robocrane_poses(SERIAL_BATCH + 10)
    for model in ("parabolic", "catenary"):
        large = ws.solve_statics(robocrane, poses, model=model).cables
        small = ws.solve_statics(robocrane, poses[:10], model=model).cables
        assert np.array_equal(large.tension_max[:10], small.tension_max)
        assert numba.get_num_threads() == threads


def test_a_planar_robot_refuses_poses_off_its_plane():
    robot = planar_robot()
    assert ws.solve_statics(robot, [1.0, 0.0, 2.0], [0.0, 0.1, 0.0], model="parabolic").ok[0]
    for position, rpy in (([1.0, 0.5, 2.0], [0.0, 0.0, 0.0]), ([1.0, 0.0, 2.0], [0.1, 0.0, 0.0]),
                          ([1.0, 0.0, 2.0], [0.0, 0.0, -0.1])):
        for model in MODELS:
            with pytest.raises(ws.PoseError, match=r"poses\[1\]: planar is planar \(x-z plane\): y, roll and yaw"):
                ws.solve_statics(robot, [[0.0, 0.0, 1.0], position], [[0.0, 0.2, 0.0], rpy], model=model)


@pytest.mark.parametrize("payload, index", [(-1.0, 0), ([0.0, np.nan], 1), ([5.0, -0.5], 1), (np.inf, 0)])
def test_a_negative_or_non_finite_payload_is_refused(robocrane, payload, index):
    poses = robocrane_poses(2)
    with pytest.raises(ws.PoseError, match=rf"payload\[{index}\]: expected a finite mass of at least 0 kg"):
        ws.external_wrench(robocrane, poses, payload=payload)
    with pytest.raises(ws.PoseError, match="payload"):
        ws.solve_statics(robocrane, poses, model="parabolic", payload=payload)


def test_positions_stand_for_poses_at_zero_orientation(robocrane):
    position = [[0.3, -0.2, 1.0], [1.0, 1.0, 4.0]]
    poses = ws.as_poses(position)
    assert np.array_equal(ws.wrench_matrix(robocrane, position), ws.wrench_matrix(robocrane, poses))
    assert np.array_equal(ws.cable_weight_wrench(robocrane, position[0]), ws.cable_weight_wrench(robocrane, poses[0]))
    assert np.array_equal(ws.external_wrench(robocrane, position, payload=10.0),
                          ws.external_wrench(robocrane, poses, payload=10.0))
    assert np.array_equal(ws.chord_geometry(robocrane, position).chord, ws.chord_geometry(robocrane, poses).chord)
