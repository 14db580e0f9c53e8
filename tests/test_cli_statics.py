"""``wrenchset statics``: JSON fields and values against the library, CSV poses, error paths."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

import wrenchset as ws
from wrenchset.cables import MODELS
from wrenchset.cli import main

CONFIG = str(Path(__file__).resolve().parents[1] / "configs" / "robocrane_6x6.yaml")
CABLE_KEYS = {"tau_x", "tau_z", "tension_a", "tension_b", "tension_max", "length", "validity_ratio"}
FIELDS = sorted(CABLE_KEYS)


def run_json(capsys, *args: str) -> dict:
    assert main(["statics", CONFIG, *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def run_error(capsys, *argv: str) -> str:
    assert main(list(argv)) == 2
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    return captured.err


def write_robot(tmp_path, robocrane, edit) -> str:
    data = copy.deepcopy(dict(robocrane.raw))
    edit(data)
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return str(path)


def cable_arrays(pose: dict) -> dict[str, np.ndarray]:
    return {k: np.array([c[k] for c in pose["cables"]], dtype=float) for k in FIELDS}


@pytest.mark.parametrize("model", list(MODELS))
def test_json_matches_library(capsys, robocrane, model):
    position, rpy = [0.4, -0.3, 1.5], [0.05, -0.04, 0.2]
    doc = run_json(capsys, "--model", model, "--payload", "120", "--position", *map(str, position),
                   "--rpy", *map(str, rpy))
    assert doc["model"] == model
    (pose,) = doc["poses"]
    assert pose["status"] == "ok"
    assert pose["position"] == position and pose["rpy"] == rpy
    assert len(pose["cables"]) == robocrane.m
    assert all(set(c) == CABLE_KEYS for c in pose["cables"])
    ref = ws.solve_statics(robocrane, position, rpy, model=model, payload=120.0).cables
    got = cable_arrays(pose)
    for key in FIELDS:
        np.testing.assert_allclose(got[key], getattr(ref, key)[0], rtol=1e-12, err_msg=key)


@pytest.mark.parametrize("model", list(MODELS))
def test_vertical_balance_holds_for_every_model(capsys, robocrane, model):
    # The platform's weight is carried by the vertical end forces, whatever the cable model:
    # sum_i tau_z,i = -(M + m_payload) g (Eq 7, force along z).
    doc = run_json(capsys, "--model", model, "--payload", "450", "--position", "-0.7", "0.9", "3")
    tau_z = cable_arrays(doc["poses"][0])["tau_z"]
    assert tau_z.sum() == pytest.approx(-(robocrane.mass + 450.0) * robocrane.gravity, rel=1e-9)


def test_massless_reports_chord_and_horizontal_tension(capsys, robocrane):
    doc = run_json(capsys, "--model", "massless", "--position", "1", "0.5", "2")
    cab = cable_arrays(doc["poses"][0])
    geom = ws.chord_geometry(robocrane, ws.as_poses([1.0, 0.5, 2.0]))
    np.testing.assert_allclose(cab["length"], geom.length[0], rtol=1e-13)
    np.testing.assert_allclose(cab["tension_a"], cab["tension_b"], rtol=1e-13)
    np.testing.assert_allclose(cab["tau_x"], cab["tension_max"] * geom.cos_beta[0], rtol=1e-12)


def test_elastic_length_is_unstrained(capsys):
    # The unstrained length of a taut elastic cable is shorter than the inextensible catenary's arc.
    args = ("--position", "0", "0", "0", "--payload", "450")
    inext = cable_arrays(run_json(capsys, "--model", "catenary", *args)["poses"][0])["length"]
    elastic = cable_arrays(run_json(capsys, "--model", "elastic-catenary", *args)["poses"][0])
    stretch = (inext - elastic["length"]) / elastic["length"]
    assert np.all(stretch > 0)
    # the mean strain lies between the end tensions over EA
    ea = 7.85e6
    assert np.all(stretch <= elastic["tension_max"] / ea * (1 + 1e-6))
    assert np.all(stretch >= np.minimum(elastic["tension_a"], elastic["tension_b"]) / ea * 0.5)


def test_poses_csv(capsys, tmp_path, robocrane):
    rows = [[0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [1.2, -0.5, 2.5, 0.1, 0.0, -0.2], [-1.0, 1.0, 4.0, 0.0, 0.05, 0.3]]
    path = tmp_path / "poses.csv"
    path.write_text("x,y,z,roll,pitch,yaw\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n")
    doc = run_json(capsys, "--model", "parabolic", "--poses", str(path))
    assert [p["position"] + p["rpy"] for p in doc["poses"]] == rows
    a = np.array(rows)
    ref = ws.solve_statics(robocrane, a[:, :3], a[:, 3:], model="parabolic").cables
    for p, pose in enumerate(doc["poses"]):
        np.testing.assert_allclose(cable_arrays(pose)["tension_max"], ref.tension_max[p], rtol=1e-12)


def test_poses_csv_without_angles_gives_zero_orientation(capsys, tmp_path):
    path = tmp_path / "poses.csv"
    path.write_text("x,y,z\n0.5,0.5,1\n")
    (pose,) = run_json(capsys, "--model", "massless", "--poses", str(path))["poses"]
    assert pose["rpy"] == [0.0, 0.0, 0.0]


def test_slack_pose_is_reported_not_raised(capsys):
    # Far outside the base triangle some cables would have to push.
    doc = run_json(capsys, "--model", "elastic-catenary", "--position", "8", "0", "0")
    assert doc["poses"][0]["status"] == "slack"


def test_table_lists_every_cable(capsys, robocrane):
    assert main(["statics", CONFIG, "--model", "parabolic", "--position", "0.5", "0.2", "1"]) == 0
    out = capsys.readouterr().out
    ref = ws.solve_statics(robocrane, [0.5, 0.2, 1.0], model="parabolic").cables
    assert "pose 1: position [0.5 0.2 1] m, rpy [0 0 0] rad: ok" in out
    for i, name in enumerate(robocrane.cable_names):
        line = next(row for row in out.splitlines() if row.startswith(name + " "))
        assert f"{ref.tension_max[0, i]:.6g}" in line.split()


# --------------------------------------------------------------------------- error paths
def test_missing_config_file(capsys, tmp_path):
    err = run_error(capsys, "statics", str(tmp_path / "nope.yaml"), "--model", "parabolic", "--position", "0", "0", "0")
    assert "nope.yaml" in err and "cannot read" in err


def test_missing_poses_file(capsys, tmp_path):
    err = run_error(capsys, "statics", CONFIG, "--model", "parabolic", "--poses", str(tmp_path / "none.csv"))
    assert "none.csv" in err and "cannot read" in err


def test_bad_csv_names_line_and_column(capsys, tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("x,y,z\n0,0,1\n0,abc,1\n")
    err = run_error(capsys, "statics", CONFIG, "--model", "parabolic", "--poses", str(path))
    assert "bad.csv: line 3: column y" in err


def test_csv_without_z_column(capsys, tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("x,y\n0,0\n")
    err = run_error(capsys, "statics", CONFIG, "--model", "parabolic", "--poses", str(path))
    assert "missing column(s) z" in err


def test_redundant_robot_points_to_distribute(capsys, tmp_path, robocrane):
    def add_cable(d):
        d["cables"].append({"anchor": [0.0, 8.0, 8.0], "attachment": [0.0, 0.4, 0.0]})
    config = write_robot(tmp_path, robocrane, add_cable)
    err = run_error(capsys, "statics", config, "--model", "parabolic", "--position", "0", "0", "0")
    assert "7 cables for 6 DOF" in err and f"wrenchset distribute {config}" in err


def test_elastic_needs_axial_stiffness(capsys, tmp_path, robocrane):
    config = write_robot(tmp_path, robocrane, lambda d: d["cable"].pop("axial_stiffness"))
    err = run_error(capsys, "statics", config, "--model", "elastic-catenary", "--position", "0", "0", "0")
    assert "axial_stiffness" in err
    # the other models do not need it
    assert main(["statics", config, "--model", "catenary", "--position", "0", "0", "0", "--json"]) == 0


def test_rpy_with_poses_file_is_refused(capsys, tmp_path):
    path = tmp_path / "p.csv"
    path.write_text("x,y,z\n0,0,1\n")
    err = run_error(capsys, "statics", CONFIG, "--model", "parabolic", "--poses", str(path), "--rpy", "0", "0", "1")
    assert "--rpy goes with --position" in err


@pytest.mark.parametrize("argv, message", [
    (["--model", "straight", "--position", "0", "0", "0"], "invalid choice: 'straight'"),
    (["--position", "0", "0", "0"], "--model"),
    (["--model", "parabolic"], "one of the arguments --position --poses is required"),
    (["--model", "parabolic", "--position", "0", "0"], "--position: expected 3 arguments"),
    (["--model", "parabolic", "--position", "0", "0", "0", "--payload", "-5"], "at least 0 kg"),
])
def test_bad_arguments_are_argparse_errors(capsys, argv, message):
    with pytest.raises(SystemExit) as exc:
        main(["statics", CONFIG, *argv])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err


def test_planar_pose_off_its_plane_is_refused(capsys, tmp_path):
    robot = {
        "name": "planar", "motion": "planar", "platform": {"mass": 80.0, "center_of_mass": [0.0, 0.0, -0.4]},
        "cable": {"linear_density": 0.4, "axial_stiffness": 4e6, "tension": {"min": 0.0, "max": 1e6}},
        "anchors": [[-12.0, 0, 10.0], [12.0, 0, 10.0], [12.0, 0, 10.0]],
        "attachments": [[-0.5, 0, 0.0], [0.5, 0, 0.0], [-0.5, 0, 0.0]],
    }
    path = tmp_path / "planar.yaml"
    path.write_text(yaml.safe_dump(robot), encoding="utf-8")
    assert main(["statics", str(path), "--model", "catenary", "--position", "1", "0", "2", "--rpy", "0", "0.05", "0",
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["poses"][0]["status"] == "ok"
    err = run_error(capsys, "statics", str(path), "--model", "catenary", "--position", "1", "0.5", "2")
    assert "poses[0]: planar is planar (x-z plane): y, roll and yaw must be 0" in err
