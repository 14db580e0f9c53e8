"""A status ``ok`` / ``optimal`` promises finite values that satisfy the equations, every entry
point refuses the same impossible inputs, and a bad pose never spoils the others.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import wrenchset as ws
from conftest import CONFIGS
from wrenchset.aws import MarginStatus, available_wrench_set, capacity_margin
from wrenchset.bounds import sag_factor
from wrenchset.distribution import DistributionStatus, TensionSolver
from wrenchset.exceptions import DistributionError
from wrenchset.status import NON_FINITE_POSE, NON_FINITE_WRENCH
from wrenchset.tolerances import tol

CABLE_FIELDS = ("tau_x", "tau_z", "tension_a", "tension_b", "tension_max", "length")


def point_robot_3() -> ws.Robot:
    """Three cables to one point: the pose under anchor 0 hangs on a vertical cable alone."""
    return ws.robot_from_mapping({
        "name": "point-3", "motion": "point", "platform": {"mass": 10.0},
        "cable": {"linear_density": 0.5, "tension": {"min": 1.0, "max": 1e4}},
        "anchors": [[0, 0, 10], [10, 0, 10], [0, 10, 10]]})


def assert_sound_statics(res: ws.StaticsResult, accept: float) -> None:
    """ok: finite cable values and residual within ``accept``; not ok: a reason."""
    ok = res.ok
    for key in CABLE_FIELDS:
        assert np.isfinite(getattr(res.cables, key)[ok]).all(), key
    assert (res.residual[ok] <= accept).all()
    assert all(r == "" for r in res.reason[ok]) and all(r != "" for r in res.reason[~ok])


def assert_sound_distribution(res) -> None:
    ok = res.optimal
    for key in ("chord_force", "tau_x", "tau_z", "tension_max", "length"):
        assert np.isfinite(getattr(res, key)[ok]).all(), key
    assert (res.residual[ok] <= tol.residual_accept).all()
    assert all(r != "" for r in res.reason[~ok])


# --------------------------------------------------------------------------- item 5: ok means finite and balanced
@pytest.mark.parametrize("model", ["massless", "parabolic", "catenary", "elastic-catenary"])
def test_an_overflowing_payload_is_invalid_not_ok(robocrane, model):
    res = ws.solve_statics(robocrane, [[0, 0, 2], [0, 0, 2]], model=model, payload=[1e308, 0.0])
    assert res.status_labels()[0] == "invalid" and res.reason[0] == NON_FINITE_WRENCH
    assert np.isnan(res.residual[0])
    for key in CABLE_FIELDS:
        assert np.isnan(getattr(res.cables, key)[0]).all()
    assert res.status_labels()[1] == "ok"
    record = res.to_records()[0]
    assert record["status"] == "invalid" and record["reason"] == NON_FINITE_WRENCH and record["residual"] is None
    assert all(v is None for cable in record["cables"] for v in cable.values())


def test_an_overflowing_payload_is_invalid_in_the_distribution(suspended):
    res = ws.distribute(suspended, [[0, 0, 10], [0, 0, 10]], payload=[1e308, 0.0])
    assert res.status.tolist() == [DistributionStatus.INVALID, DistributionStatus.OPTIMAL]
    assert res.reason[0] == NON_FINITE_WRENCH and np.isnan(res.tau_x[0]).all() and np.isnan(res.residual[0])
    assert res.to_records()[0]["status"] == "invalid" and res.to_records()[0]["tau_x"] == [None] * 8


def test_a_heavy_cable_at_zero_force_is_slack_not_ok():
    """Under anchor 0 the vertical cable carries everything and the others have zero chord force:
    a heavy cable at zero force has no finite sag, so the pose is slack, not ok with NaN tensions.
    """
    robot = point_robot_3()
    res = ws.solve_statics(robot, [[0, 0, 5], [1, 1, 5]], model="parabolic")
    assert res.status_labels() == ["slack", "ok"]
    assert res.reason[0].startswith("cable 1: it would have to push, or carry no force")
    assert np.isfinite(res.cables.tension_max[1]).all()
    assert_sound_statics(res, tol.residual_accept)
    # weightless cables at zero force are fine: straight, no tension
    massless = ws.solve_statics(robot, [[0, 0, 5]], model="massless")
    assert massless.status_labels() == ["ok"]
    np.testing.assert_allclose(massless.cables.tension_max[0], [10 * 9.81, 0.0, 0.0], atol=1e-9)


def test_failed_catenary_poses_carry_nothing(robocrane):
    poses = ws.as_poses(np.random.default_rng(0).uniform([-3, -3, 0], [3, 3, 7], (200, 3)))
    res = ws.solve_statics(robocrane, poses, model="catenary", payload=0.0)
    failed = ~res.ok
    assert failed.sum() >= 5 and "slack" in res.status_labels()
    for key in CABLE_FIELDS:
        assert np.isnan(getattr(res.cables, key)[failed]).all(), key
    assert np.isnan(res.residual[failed]).all()
    assert_sound_statics(res, tol.newton_accept)
    slack = np.flatnonzero(res.status == ws.StaticsStatus.SLACK)
    assert all("slack" in res.reason[p] for p in slack)


def test_linear_slack_poses_keep_the_exact_solution(robocrane):
    """A slack pose of the linear models keeps Eq 26's solution: it shows which cable would push."""
    poses = ws.as_poses(np.random.default_rng(0).uniform([-3, -3, 0], [3, 3, 7], (200, 3)))
    res = ws.solve_statics(robocrane, poses, model="parabolic", payload=0.0)
    slack = np.flatnonzero(res.status == ws.StaticsStatus.SLACK)
    assert slack.size and (res.residual[slack] <= 1e-12).all()
    for p in slack:
        i = int(res.reason[p].split(":")[0].split()[1])
        assert res.cables.chord_force[p, i] <= 0.0


# --------------------------------------------------------------------------- item 6: the sag limit
def test_tension_min_zero_min_sum_stops_at_the_sag_limit(suspended):
    """tension.min = 0: min-sum does not drive the cables to where their own sag makes T_A reach
    tension.max (tau_x of micronewtons, kilometres of cable on a 1 m chord): the lower bound is the
    sag limit, and the status says so.
    """
    slack = suspended.with_changes(tension_min=np.zeros(8))
    poses = [[0, 0, 10], [5, -3, 15]]
    res = ws.distribute(slack, poses, objective="min-sum", check="elastic-catenary")
    assert (res.status == DistributionStatus.SAG_LIMIT).all()
    assert all(r.startswith("cable ") and "sag limit" in r and "cable.max_sag_ratio" in r for r in res.reason)
    assert [rec["status"] for rec in res.to_records()] == ["sag-limit", "sag-limit"]
    chord = ws.chord_geometry(slack, ws.as_poses(poses)).length
    at = res.active == -1
    # at the bound the sag is max_sag_ratio (1) of the chord; the cables are no longer than 2.5 chords
    np.testing.assert_allclose((slack.weight_per_length * chord ** 2 / (8 * res.chord_force))[at], chord[at],
                               rtol=1e-12)
    assert (res.length <= 2.5 * chord).all()
    assert (res.residual <= 1e-9).all() and np.isfinite(res.tension_max).all()
    # the check runs at these poses (where it matters most) and tells how far the model is off there
    assert res.has_forces.all() and not res.optimal.any()
    assert res.check.converged.all() and np.isfinite(res.check.max_tension_error).all()
    assert (res.check.residual > 1e-4).all()  # a sag as deep as the chord: the parabola is far from the catenary
    # without the limit the old, unphysical state comes back: many chords of cable
    off = ws.distribute(slack.with_changes(max_sag_ratio=1e9), poses, objective="min-sum")
    assert (off.length / chord).max() > 100.0


def test_a_tighter_sag_limit_is_stated_in_the_robot_file(tmp_path):
    """A copy of the shipped 8-cable robot with tension.min 0 (as CASPR's IPAnema and SEGESTA models
    have it) and cable.max_sag_ratio 0.05: the lower bounds sit at that sag.
    """
    text = (CONFIGS / "suspended_8x6.yaml").read_text()
    text = text.replace("  tension: {min: 100.0, max: 18000.0}", "  tension: {min: 0.0, max: 18000.0}\n"
                        "  max_sag_ratio: 0.05")
    path = tmp_path / "slack.yaml"
    path.write_text(text)
    robot = ws.load_robot(path)
    assert robot.max_sag_ratio == 0.05 and (robot.tension_min == 0).all()
    res = ws.distribute(robot, [[0, 0, 10]], objective="min-sum")
    chord = ws.chord_geometry(robot, ws.as_poses([[0, 0, 10]])).length[0]
    at = res.active[0] == -1
    assert res.status[0] == DistributionStatus.SAG_LIMIT and at.any()
    np.testing.assert_allclose(res.chord_force[0, at], sag_factor(0.05) * robot.weight_per_length[at] * chord[at],
                               rtol=1e-12)
    path.write_text(text.replace("max_sag_ratio: 0.05", "max_sag_ratio: -1"))
    with pytest.raises(ws.ConfigError, match=r"cable\.max_sag_ratio"):
        ws.load_robot(path)


def test_the_planner_reports_the_sag_limit_too(suspended):
    slack = suspended.with_changes(tension_min=np.zeros(8))
    for solver in ("native", "qpsolvers:clarabel"):
        planner = TensionSolver(slack, objective="min-sum", solver=solver)
        status = planner.solve(np.array([0.0, 0.0, 10.0, 0.0, 0.0, 0.0]))
        assert status == DistributionStatus.SAG_LIMIT, solver
        assert "sag limit" in planner.reason and np.isfinite(planner.tau_x).all()


def test_the_sag_limit_leaves_the_shipped_robots_alone(suspended):
    """tension.min keeps the shipped cables taut: min-sum never stops at the sag limit there."""
    rng = np.random.default_rng(2)
    lo, hi = suspended.workspace.bounds
    poses = ws.as_poses(rng.uniform(lo, hi, (300, 3)))
    res = ws.distribute(suspended, poses, objective="min-sum")
    off = ws.distribute(suspended.with_changes(max_sag_ratio=1e9), poses, objective="min-sum")
    assert not (res.status == DistributionStatus.SAG_LIMIT).any()
    np.testing.assert_array_equal(res.status, off.status)
    np.testing.assert_array_equal(res.tau_x, off.tau_x)


# --------------------------------------------------------------------------- item 7: one plane check everywhere
OFF_PLANE = "planar-4x3 is planar \\(x-z plane\\): y, roll and yaw must be 0"


@pytest.mark.parametrize("position, rpy", [([0.0, 0.5, 4.0], [0, 0, 0]), ([0.0, 0.0, 4.0], [0.2, 0, 0]),
                                           ([0.0, 0.0, 4.0], [0, 0, 0.1])])
def test_off_plane_poses_are_refused_alike_everywhere(planar, position, rpy):
    calls = {
        "solve_statics": lambda: ws.solve_statics(planar, position, rpy),
        "distribute": lambda: ws.distribute(planar, position, rpy),
        "capacity_margin": lambda: capacity_margin(planar, [position], rpy=[rpy]),
        "available_wrench_set": lambda: available_wrench_set(planar, position, rpy),
        "TensionSolver.solve": lambda: TensionSolver(planar).solve(np.array([*position, *rpy], dtype=float)),
        "TensionSolver.solve_trajectory": lambda: TensionSolver(planar).solve_trajectory([position], rpy=[rpy]),
    }
    messages = set()
    for call in calls.values():
        with pytest.raises(ws.PoseError, match=OFF_PLANE) as info:
            call()
        messages.add(str(info.value))
    assert len(messages) == 1  # the same check, the same message


def test_in_plane_poses_still_work(planar):
    assert ws.distribute(planar, [0.0, 0.0, 4.0], [0.0, 0.1, 0.0]).optimal.all()
    assert capacity_margin(planar, [[0.0, 0.0, 4.0]]).status.tolist() == [0]


# --------------------------------------------------------------------------- item 9: Poses and payloads
@pytest.mark.parametrize("position, rpy, message", [
    (np.zeros(3), np.zeros(3), r"position: expected shape \(P, 3\), got \(3,\)"),
    (np.zeros((2, 3)), np.zeros((3, 3)), "Poses: rpy has 3 rows but position has 2"),
    (np.zeros((2, 3)) + 1j, np.zeros((2, 3)), "position: expected real numbers, got complex values"),
    (np.zeros((2, 3)), "abc", "rpy: expected numbers, got 'abc'"),
])
def test_poses_are_validated_at_construction(position, rpy, message):
    with pytest.raises(ws.PoseError, match=message):
        ws.Poses(position, rpy)


def test_poses_store_float_arrays():
    p = ws.Poses([[1, 2, 3]], [[0, 0, 0]])
    assert p.position.dtype == np.float64 and p.position.flags.c_contiguous and p.rpy.shape == (1, 3)


def test_complex_input_is_refused_not_truncated():
    with pytest.raises(ws.PoseError, match="position: expected real numbers, got complex values"):
        ws.as_poses([1 + 2j, 0, 3])
    with pytest.raises(ws.PoseError, match="rpy: expected real numbers"):
        ws.as_poses([0, 0, 3], [0.1j, 0, 0])


@pytest.mark.parametrize("payload", ["heavy", None, 1j, [1.0, "x"]])
def test_a_bad_payload_raises_a_wrenchset_error(robocrane, suspended, payload):
    if payload is None:
        payload = object()
    with pytest.raises(ws.WrenchsetError, match="payload: expected"):
        ws.solve_statics(robocrane, [[0, 0, 2], [0, 0, 3]], payload=payload)
    with pytest.raises(ws.WrenchsetError, match="payload: expected"):
        ws.distribute(suspended, [[0, 0, 10], [0, 0, 11]], payload=payload)


def test_a_complex_wrench_is_refused(suspended):
    with pytest.raises(ws.PoseError, match="wrench: expected real numbers"):
        ws.distribute(suspended, [0, 0, 10], wrench=[1j, 0, 0, 0, 0, 0])


def _with_nan_row(poses: np.ndarray, row: int) -> np.ndarray:
    bad = np.insert(poses, row, [0.0, np.nan, 10.0], axis=0)
    return bad


@pytest.mark.parametrize("model", ["parabolic", "catenary"])
def test_a_nan_pose_gets_its_own_statics_status(robocrane, model):
    good = np.array([[0.0, 0.0, 2.0], [1.0, 0.5, 3.0], [0.5, -0.5, 1.0]])
    ref = ws.solve_statics(robocrane, good, model=model, payload=100.0)
    res = ws.solve_statics(robocrane, _with_nan_row(good, 1), model=model, payload=100.0)
    assert res.status_labels()[1] == "invalid" and res.reason[1] == NON_FINITE_POSE
    assert np.isnan(res.cables.tension_max[1]).all()
    keep = [0, 2, 3]
    np.testing.assert_array_equal(res.status[keep], ref.status)
    for key in CABLE_FIELDS:
        np.testing.assert_array_equal(getattr(res.cables, key)[keep], getattr(ref.cables, key))
    np.testing.assert_array_equal(res.residual[keep], ref.residual)


@pytest.mark.parametrize("solver", ["native", "qpsolvers:clarabel"])
def test_a_nan_pose_gets_its_own_distribution_status(suspended, solver):
    good = np.array([[0.0, 0.0, 10.0], [5.0, -3.0, 15.0], [40.0, 0.0, 10.0]])
    ref = ws.distribute(suspended, good, payload=200.0, solver=solver)
    res = ws.distribute(suspended, _with_nan_row(good, 2), payload=200.0, solver=solver)
    assert res.status[2] == DistributionStatus.INVALID and res.reason[2] == NON_FINITE_POSE
    assert res.to_records()[2]["status"] == "invalid" and np.isnan(res.tau_x[2]).all()
    keep = [0, 1, 3]
    np.testing.assert_array_equal(res.status[keep], ref.status)
    np.testing.assert_array_equal(res.reason[keep], ref.reason)
    for key in ("tau_x", "tau_z", "tension_max", "length", "unstrained_length", "active"):
        np.testing.assert_array_equal(getattr(res, key)[keep], getattr(ref, key), err_msg=key)


def test_every_pose_invalid_still_gives_a_result(suspended):
    res = ws.distribute(suspended, [[np.nan, 0.0, 10.0], [0.0, np.inf, 10.0]])
    assert res.status.tolist() == [DistributionStatus.INVALID] * 2 and list(res.reason) == [NON_FINITE_POSE] * 2


def test_a_nan_pose_gets_its_own_margin_status(suspended):
    good = np.array([[0.0, 0.0, 10.0], [5.0, -3.0, 15.0]])
    ref = capacity_margin(suspended, good)
    res = capacity_margin(suspended, _with_nan_row(good, 0))
    assert res.status[0] == MarginStatus.INVALID and np.isnan(res.margin[0]) and not res.feasible[0]
    np.testing.assert_array_equal(res.margin[1:], ref.margin)
    np.testing.assert_array_equal(res.status[1:], ref.status)


def test_the_native_solver_gives_a_nan_pose_its_status(suspended):
    from wrenchset.distribution.native import NativeStatus, solve_native

    sol = solve_native(suspended, ws.as_poses([[0, 0, 10], [0, np.nan, 10]]), states=True)
    assert sol.status.tolist() == [NativeStatus.OPTIMAL, NativeStatus.INVALID]
    assert sol.reason(1) == NON_FINITE_POSE and np.isnan(sol.state.tension_max[1]).all()


# --------------------------------------------------------------------------- the property
@settings(max_examples=25)
@given(st.lists(st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0), st.floats(0.0, 1.0), st.floats(-0.3, 0.3),
                          st.floats(-0.3, 0.3), st.floats(-0.3, 0.3)), min_size=1, max_size=12),
       st.floats(0.0, 600.0))
def test_ok_means_finite_and_balanced(suspended, robocrane, samples, payload):
    """For random poses of the shipped robots, every ok / optimal pose has finite values and its
    residual within the stated tolerance, for every model and objective.
    """
    u = np.array(samples)
    for robot in (robocrane, suspended):
        lo, hi = robot.workspace.bounds
        centre, half = 0.5 * (lo + hi), 0.6 * (hi - lo)  # a little beyond the workspace too
        poses = ws.as_poses(centre + u[:, :3] * half, u[:, 3:])
        mp = min(payload, robot.payload_max)
        if robot.m == robot.n:
            for model, accept in (("parabolic", tol.residual_accept), ("massless", tol.residual_accept),
                                  ("elastic-catenary", tol.newton_accept)):
                assert_sound_statics(ws.solve_statics(robot, poses, model=model, payload=mp), accept)
        for objective in ("min-norm", "min-sum"):
            assert_sound_distribution(ws.distribute(robot, poses, payload=mp, objective=objective))


# --------------------------------------------------------------------------- the same from the command line
def test_cli_statics_with_an_overflowing_payload_is_invalid(capsys):
    import json

    from wrenchset.cli import main

    config = str(CONFIGS / "robocrane_6x6.yaml")
    assert main(["statics", config, "--model", "parabolic", "--position", "0", "0", "2", "--payload", "1e308",
                 "--json"]) == 0
    pose = json.loads(capsys.readouterr().out)["poses"][0]
    assert pose["status"] == "invalid" and pose["reason"] == NON_FINITE_WRENCH and pose["residual"] is None
    assert all(v is None for cable in pose["cables"] for v in cable.values())
    assert main(["statics", config, "--model", "parabolic", "--position", "0", "0", "2", "--payload", "1e308"]) == 0
    assert f"rad: invalid ({NON_FINITE_WRENCH})" in capsys.readouterr().out


@pytest.mark.parametrize("command", [["distribute"], ["aws"]])
def test_cli_refuses_off_plane_poses_alike(capsys, command):
    from wrenchset.cli import main

    config = str(CONFIGS / "planar_4x3.yaml")
    assert main([command[0], config, *command[1:], "--position", "0", "0.5", "4"]) == 2
    err = capsys.readouterr().err
    assert "poses[0]: planar-4x3 is planar (x-z plane): y, roll and yaw must be 0" in err


@pytest.mark.parametrize("option, value", [("weights", "abc"), ("reference", [1j] * 8), ("external", "x")])
def test_distribution_options_that_are_not_real_numbers_raise_a_distribution_error(suspended, option, value):
    with pytest.raises(DistributionError, match=f"{option}: expected"):
        ws.distribute(suspended, [0, 0, 10], **{option: value})


def test_per_pose_backends_mark_the_sag_limit_too(suspended):
    slack = suspended.with_changes(tension_min=np.zeros(8))
    res = ws.distribute(slack, [[0, 0, 10]], objective="min-sum", solver="qpsolvers:clarabel")
    assert res.status.tolist() == [DistributionStatus.SAG_LIMIT] and "sag limit" in res.reason[0]
    native = ws.distribute(slack, [[0, 0, 10]], objective="min-sum")
    np.testing.assert_allclose(res.tau_x, native.tau_x, rtol=1e-6, atol=1e-6 * native.tau_x.max())


def test_an_optimum_that_does_not_balance_is_refused(suspended, robocrane, monkeypatch):
    """The acceptance test itself: with tol.residual_accept below rounding every pose fails it."""
    from wrenchset.distribution.native import NativeStatus, solve_native

    monkeypatch.setattr(ws.tol, "residual_accept", 1e-30)
    sol = solve_native(suspended, ws.as_poses([[0, 0, 10], [5, -3, 15]]), states=True)
    assert (sol.status == NativeStatus.SOLVER_ERROR).all() and np.isnan(sol.state.tension_max).all()
    assert "does not balance the platform" in sol.reason(0)
    res = ws.distribute(suspended, [[0, 0, 10]])
    assert res.status.tolist() == [DistributionStatus.SOLVER_ERROR]
    statics = ws.solve_statics(robocrane, [[0, 0, 2]], model="parabolic")
    assert statics.status_labels() == ["invalid"] and "does not satisfy the equations" in statics.reason[0]
    assert np.isnan(statics.cables.tension_max).all()


def test_poses_from_read_only_arrays_are_writable_copies():
    position = np.zeros((2, 3))
    position.flags.writeable = False
    p = ws.Poses(position, np.zeros((2, 3)))
    assert p.position.flags.writeable and p.position is not position


def test_the_command_line_shows_the_forces_of_a_sag_limit_pose(tmp_path, capsys):
    from wrenchset.cli import main

    text = (CONFIGS / "suspended_8x6.yaml").read_text()
    text = text.replace("{min: 100.0, max: 18000.0}", "{min: 0.0, max: 18000.0}")
    path = tmp_path / "slack.yaml"
    path.write_text(text)
    assert main(["distribute", str(path), "--position", "3", "2", "10", "--objective", "min-sum", "--check"]) == 0
    out = capsys.readouterr().out
    assert ": sag-limit (cable " in out and "tau_x [N]" in out and "T_max cat [N]" in out
    assert out.count(" lower") >= 1 and "residual wrench nan" not in out
