"""The shipped robot files load, describe sensible robots, and can hold their
platforms over their workspaces.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.optimize import linprog

import wrenchset as ws
from conftest import CONFIGS
from wrenchset.cli import main

FILES = sorted(CONFIGS.glob("*.yaml"))
REDUNDANT = ["suspended_8x6", "stadium_cam_4x3", "planar_4x3"]


def _load(stem: str) -> ws.Robot:
    return ws.load_robot(CONFIGS / f"{stem}.yaml")


def test_the_four_robots_are_shipped():
    assert {f.stem for f in FILES} >= {"robocrane_6x6", *REDUNDANT}


@pytest.mark.parametrize("path", FILES, ids=[f.stem for f in FILES])
def test_shipped_file_is_a_sane_robot(path):
    robot = ws.load_robot(path)
    assert robot.name == path.stem.replace("_", "-")
    assert robot.m >= robot.n
    assert np.all(robot.linear_density > 0) and np.all(np.isfinite(robot.axial_stiffness))
    assert np.all(robot.axial_stiffness > 0)
    assert np.all((0 < robot.tension_min) & (robot.tension_min < robot.tension_max))
    assert robot.mass > 0 and 0 <= robot.payload_min <= robot.payload_max
    assert np.all(robot.disturbance_min <= robot.disturbance_max)
    # the workspace lies inside the frame: within the anchors' plan extent, under the top anchor
    lo, hi = robot.workspace.bounds
    assert np.all(lo[:2] >= robot.anchors[:, :2].min(0)) and np.all(hi[:2] <= robot.anchors[:, :2].max(0))
    assert hi[2] < robot.anchors[:, 2].max()
    # every cable keeps a length at every corner of the workspace's bounding box
    for corner in itertools.product(*zip(lo, hi, strict=True)):
        gap = np.linalg.norm(robot.anchors - (np.array(corner) + robot.attachments), axis=1)
        assert gap.min() > 0.1


def _statics_oracle(robot: ws.Robot, position, rpy=(0.0, 0.0, 0.0)):
    """Chord-basis wrench matrix (n, m) and cable-weight wrench (n,) written out
    from the geometry: the cable pulls B_i towards A_i, and half of its chord's
    weight hangs on the platform.
    """
    Q = ws.rotation_matrices([rpy])[0]
    arm = robot.attachments @ Q.T
    chord = np.asarray(position) + arm - robot.anchors
    length = np.linalg.norm(chord, axis=1)
    unit = chord / length[:, None]
    W = np.vstack([unit.T, np.cross(arm, unit).T])
    half_weight = np.zeros_like(chord)
    half_weight[:, 2] = robot.weight_per_length * length / 2
    f_cab = np.concatenate([half_weight.sum(0), np.cross(arm, half_weight).sum(0)])
    rows = list(robot.wrench_rows)
    return W[rows], f_cab[rows], length


def _holds(robot: ws.Robot, position, extra=(0.0,) * 6, payload=None, rpy=(0.0, 0.0, 0.0)) -> bool:
    """Is there a chord force t_i in [T_min, T_max - w L_i] balancing gravity plus ``extra``?

    T_max - w L_i keeps the tension at both ends below T_max whatever the sag.
    """
    W, f_cab, length = _statics_oracle(robot, position, rpy)
    mass = robot.mass + (robot.payload_min if payload is None else payload)
    f_e = np.zeros(6)
    f_e[2] = -mass * robot.gravity
    f_e = (f_e + extra)[list(robot.wrench_rows)]
    upper = robot.tension_max - robot.weight_per_length * length
    res = linprog(np.ones(robot.m), A_eq=W, b_eq=f_e - f_cab, bounds=list(zip(robot.tension_min, upper, strict=True)),
                  method="highs")
    return res.status == 0


def _required_vertices(robot: ws.Robot) -> list[np.ndarray]:
    ranges = [(a,) if a == b else (a, b) for a, b in zip(robot.disturbance_min, robot.disturbance_max, strict=True)]
    return [np.array(v) for v in itertools.product(*ranges)] + list(robot.required_wrenches)


def _corners_and_centre(robot: ws.Robot) -> list[np.ndarray]:
    lo, hi = robot.workspace.bounds
    return [robot.workspace.centroid] + [np.array(c) for c in itertools.product(*zip(lo, hi, strict=True))]


def test_oracle_matches_the_library_wrench_matrix_and_cable_weight():
    for stem in ["robocrane_6x6", *REDUNDANT]:
        robot = _load(stem)
        pose = robot.workspace.centroid + [0.3, -0.2, 0.1]
        rpy = [0.05, -0.03, 0.1] if robot.motion == "spatial" else [0.0, 0.0, 0.0]
        W, f_cab, _ = _statics_oracle(robot, pose, rpy)
        poses = ws.as_poses(pose, rpy)
        np.testing.assert_allclose(ws.wrench_matrix(robot, poses, basis="chord")[0], W, atol=1e-12)
        np.testing.assert_allclose(ws.cable_weight_wrench(robot, poses)[0], f_cab, atol=1e-9)


@pytest.mark.parametrize("stem", REDUNDANT)
def test_redundant_robot_holds_its_platform_at_workspace_corners_and_centre(stem):
    robot = _load(stem)
    for position in _corners_and_centre(robot):
        for payload in (robot.payload_min, robot.payload_max):
            assert _holds(robot, position, payload=payload), (position.tolist(), payload)


@pytest.mark.parametrize("stem", REDUNDANT)
def test_redundant_robot_holds_the_required_set_at_the_workspace_centre(stem):
    robot = _load(stem)
    for wrench in _required_vertices(robot):
        for payload in (robot.payload_min, robot.payload_max):
            assert _holds(robot, robot.workspace.centroid, wrench, payload), (wrench.tolist(), payload)


def test_required_set_is_not_held_everywhere_by_the_demo_robot():
    # the low edges of the 8-cable robot's box cannot resist the 500 N push with its disturbances
    robot = _load("suspended_8x6")
    corner = np.array([-15.0, -10.0, 3.0])
    assert _holds(robot, corner, payload=robot.payload_max)
    assert not all(_holds(robot, corner, w, p) for w in _required_vertices(robot)
                   for p in (robot.payload_min, robot.payload_max))


def test_overloaded_robot_cannot_hold_its_platform():
    # the oracle can fail: ten times the tension limit's worth of payload is refused
    robot = _load("suspended_8x6")
    assert not _holds(robot, robot.workspace.centroid, payload=10 * robot.m * robot.tension_max[0] / 9.81)


def test_suspended_robot_turns_its_platform_at_the_centre():
    robot = _load("suspended_8x6")
    centre = robot.workspace.centroid
    W, _, _ = _statics_oracle(robot, centre)
    assert np.linalg.matrix_rank(W) == 6 and np.linalg.cond(W) < 10
    for rpy in ([0.1, 0, 0], [0, -0.1, 0], [0, 0, 0.2], [0, 0, -0.2]):
        assert _holds(robot, centre, rpy=rpy), rpy


def test_planar_robot_turns_its_platform_at_the_centre():
    robot = _load("planar_4x3")
    for pitch in (-0.3, 0.3):
        assert _holds(robot, robot.workspace.centroid, rpy=(0.0, pitch, 0.0))


def test_robocrane_is_table_one_of_the_paper(robocrane):
    a = np.array([[-6.982, -4, 8], [-6.982, -4, 8], [6.982, -4, 8], [6.982, -4, 8], [0, 8, 8], [0, 8, 8]])
    b = np.array([[-0.693, 0.4, 0], [0, -0.8, 0], [0, -0.8, 0], [0.693, 0.4, 0], [0.693, 0.4, 0], [-0.693, 0.4, 0]])
    np.testing.assert_array_equal(robocrane.anchors, a)
    np.testing.assert_array_equal(robocrane.attachments, b)
    np.testing.assert_array_equal(robocrane.linear_density, 0.343)
    assert (robocrane.mass, robocrane.payload_min, robocrane.payload_max) == (50.0, 0.0, 450.0)
    w = robocrane.workspace
    assert isinstance(w, ws.robot.CylinderRegion) and (w.radius, w.height) == (2.5, 5.0)
    np.testing.assert_array_equal(w.center, 0.0)


def test_robocrane_square_statics_at_the_workspace_centre(robocrane):
    res = ws.solve_statics(robocrane, robocrane.workspace.centroid, model="parabolic",
                           payload=[robocrane.payload_min])
    assert res.status_labels() == ["ok"]
    t = res.cables.tension_max[0]
    assert np.all((t >= robocrane.tension_min) & (t <= robocrane.tension_max))


def test_stadium_cables_outweigh_the_camera():
    robot = _load("stadium_cam_4x3")
    assert robot.motion == "point" and np.all(robot.attachments == 0.0)
    _, _, length = _statics_oracle(robot, robot.workspace.centroid)
    cable_weight = np.sum(robot.weight_per_length * length)
    assert cable_weight > 3 * (robot.mass + robot.payload_max) * robot.gravity
    assert 90 <= np.ptp(robot.workspace.bounds, axis=0)[0] and robot.anchors[:, 2].min() >= 40


def test_planar_robot_lies_in_the_xz_plane_with_winches_below_the_platform():
    robot = _load("planar_4x3")
    assert robot.motion == "planar" and robot.wrench_rows == (0, 2, 4)
    assert np.all(robot.anchors[:, 1] == 0) and np.all(robot.attachments[:, 1] == 0)
    lo, hi = robot.workspace.bounds
    assert lo[1] == hi[1] == 0.0
    assert np.sum(robot.anchors[:, 2] < lo[2]) == 2


def test_demo_robot_dimensions():
    robot = _load("suspended_8x6")
    assert (robot.m, robot.n) == (8, 6)
    np.testing.assert_allclose(np.ptp(robot.anchors, axis=0), [40.0, 30.0, 0.0])
    assert robot.mass + robot.payload_max >= 500


@pytest.mark.parametrize("path", FILES, ids=[f.stem for f in FILES])
def test_cli_check_accepts_every_shipped_file(path, capsys):
    assert main(["check", str(path)]) == 0
    assert capsys.readouterr().out.endswith(f"{path}: ok\n")
