"""``wrenchset aws``: JSON fields checked against independent computations, files, errors."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest
import trimesh
import yaml
from scipy.spatial import ConvexHull

import wrenchset as ws
from conftest import CONFIGS
from wrenchset.aws import available_wrench_set, capacity_margin
from wrenchset.cli import main

SUSPENDED = str(CONFIGS / "suspended_8x6.yaml")
ROBOCRANE = str(CONFIGS / "robocrane_6x6.yaml")
PLANAR = str(CONFIGS / "planar_4x3.yaml")
CAMERA = str(CONFIGS / "stadium_cam_4x3.yaml")
CENTRE = ["0", "0", "10"]


def run_json(capsys, *argv: str) -> dict:
    assert main(["aws", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def run_error(capsys, *argv: str) -> str:
    assert main(["aws", *argv]) == 2
    return capsys.readouterr().err


def corner_hull_volume(centre: np.ndarray, generators: np.ndarray) -> float:
    """Brute force: the hull of all 2^m corners c + G sigma."""
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=generators.shape[1])))
    return ConvexHull(centre + signs @ generators.T).volume


@pytest.fixture(scope="module")
def suspended_aws(suspended):
    return available_wrench_set(suspended, [0.0, 0.0, 10.0])


def test_json_fields_of_a_spatial_robot(capsys, suspended, suspended_aws):
    doc = run_json(capsys, SUSPENDED, "--position", *CENTRE)
    normals = np.array([f["normal"] for f in doc["facets"]])
    offsets = np.array([f["offset"] for f in doc["facets"]])
    assert normals.shape == (len(suspended_aws.normals), 6)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, rtol=1e-12)
    # normal . w <= offset holds on every vertex and is tight on each facet
    values = suspended_aws.vertices @ normals.T
    size = np.abs(offsets).max()
    assert np.all(values <= offsets + 1e-9 * size)
    np.testing.assert_allclose(values.max(axis=0), offsets, atol=1e-9 * size)
    assert doc["vertex_count"] == len(suspended_aws.vertices)
    # the margin of the one-pose polytope is the batched kernel's
    batched = capacity_margin(suspended, np.array([[0.0, 0.0, 10.0]]))
    assert doc["capacity_margin"] == pytest.approx(float(batched.margin[0]), rel=1e-9)
    assert doc["feasible"] is bool(batched.feasible[0]) is True
    assert doc["watertight"] is True and doc["volume"] > 0
    assert doc["mesh"]["view"] == "force slice" and doc["mesh"]["moment"] == [0.0, 0.0, 0.0]
    assert doc["mesh"]["axis_units"] == ["N", "N", "N"]
    # the worst required wrench carries the margin as its own
    assert suspended_aws.margin(np.array(doc["worst_wrench"])) == pytest.approx(doc["capacity_margin"], rel=1e-12)


def test_slice_at_a_moment_lies_in_the_aws(capsys, suspended_aws, tmp_path):
    M0 = np.array([300.0, -200.0, 100.0])
    out = tmp_path / "slice.ply"
    doc = run_json(capsys, SUSPENDED, "--position", *CENTRE, "--slice", "moment=300,-200,100", "--export", str(out))
    assert doc["mesh"]["moment"] == M0.tolist() and doc["watertight"]
    mesh = trimesh.load(out, force="mesh")
    assert mesh.volume == pytest.approx(doc["volume"], rel=1e-6)
    wrenches = np.hstack([mesh.vertices, np.repeat(M0[None], len(mesh.vertices), axis=0)])
    assert np.all(suspended_aws.contains(wrenches, rtol=1e-6))  # float32 file coordinates
    # and it is the full slice: pushed 1 % out from its centre, every vertex leaves the AWS
    centre = mesh.vertices.mean(axis=0)
    pushed = np.hstack([centre + 1.01 * (mesh.vertices - centre), wrenches[:, 3:]])
    assert not np.any(suspended_aws.contains(pushed))


def test_projection_is_the_hull_of_all_corner_forces(capsys, suspended_aws):
    doc = run_json(capsys, SUSPENDED, "--position", *CENTRE, "--project", "force")
    assert doc["mesh"]["view"] == "force projection" and doc["mesh"]["moment"] is None
    brute = corner_hull_volume(suspended_aws.centre[:3], suspended_aws.generators[:3])
    assert doc["volume"] == pytest.approx(brute, rel=1e-9)


@pytest.mark.parametrize("config, position, axes", [(PLANAR, ["1", "0", "4"], ["Fx", "Fz", "My"]),
                                                    (CAMERA, ["10", "-5", "20"], ["Fx", "Fy", "Fz"])])
def test_three_dof_robot_is_meshed_as_it_is(capsys, config, position, axes):
    robot = ws.load_robot(config)
    aws = available_wrench_set(robot, [float(p) for p in position])
    doc = run_json(capsys, config, "--position", *position)
    assert doc["axes"] == axes and doc["mesh"]["axes"] == axes
    assert doc["mesh"]["view"] == "available wrench set"
    assert doc["volume"] == pytest.approx(corner_hull_volume(aws.centre, aws.generators), rel=1e-9)
    assert doc["vertex_count"] == doc["mesh"]["vertex_count"] == len(aws.vertices)


def test_payload_gives_a_point_required_set(capsys, suspended, suspended_aws):
    doc = run_json(capsys, SUSPENDED, "--position", *CENTRE, "--payload", "200")
    assert "payload 200-200 kg" in doc["required"]
    want = suspended_aws.margin(ws.aws.required_wrench_set(suspended, payload=200.0))
    assert doc["capacity_margin"] == pytest.approx(want, rel=1e-12)
    default = run_json(capsys, SUSPENDED, "--position", *CENTRE)
    assert doc["capacity_margin"] > default["capacity_margin"]  # one payload is less to ask than the range


def test_text_output(capsys):
    assert main(["aws", ROBOCRANE, "--position", "0", "0", "2"]) == 0
    out = capsys.readouterr().out
    assert "robot robocrane-6x6 (6 cables, 6 DOF)" in out
    assert "feasible: yes, capacity margin" in out
    assert "force slice at moment (0, 0, 0) N m, axes Fx [N] x Fy [N] x Fz [N]" in out
    assert "watertight" in out and "NOT" not in out


@pytest.mark.parametrize("fmt", ["stl", "obj", "ply", "glb"])
def test_export_formats_reread_with_the_same_volume(capsys, tmp_path, fmt):
    out = tmp_path / f"aws.{fmt}"
    doc = run_json(capsys, ROBOCRANE, "--position", "0.5", "0", "2", "--export", str(out))
    assert doc["export"] == str(out)
    # a GLB is a scene: the available set beside the required set and the marker
    mesh = trimesh.load(out).geometry["available_wrench_set"] if fmt == "glb" else trimesh.load(out, force="mesh")
    assert mesh.volume == pytest.approx(doc["volume"], rel=1e-6)
    assert mesh.is_watertight


def test_glb_export_holds_the_required_set_and_the_worst_point(capsys, tmp_path):
    out = tmp_path / "scene.glb"
    doc = run_json(capsys, SUSPENDED, "--position", *CENTRE, "--export", str(out))
    scene = trimesh.load(out)
    assert set(scene.geometry) == {"available_wrench_set", "required_wrench_set", "worst_margin_point"}
    assert scene.metadata["capacity_margin_N"] == pytest.approx(doc["capacity_margin"])
    assert scene.metadata["axis_units"] == ["N", "N", "N"]
    marker = scene.geometry["worst_margin_point"]
    np.testing.assert_allclose(marker.vertices.mean(axis=0), doc["worst_wrench"][:3], atol=1.0)


@pytest.mark.parametrize("value", ["moment=1,2", "force=0,0,0", "moment=a,b,c", "moment=nan,0,0", "0,0,0"])
def test_bad_slice_syntax_is_refused(capsys, value):
    with pytest.raises(SystemExit) as exc:
        main(["aws", SUSPENDED, "--position", *CENTRE, "--slice", value])
    assert exc.value.code == 2
    assert "expected moment=MX,MY,MZ" in capsys.readouterr().err


def test_slice_and_projection_together_are_refused(capsys):
    with pytest.raises(SystemExit):
        main(["aws", SUSPENDED, "--position", *CENTRE, "--slice", "moment=0,0,0", "--project", "force"])
    assert "not allowed with" in capsys.readouterr().err


def test_unknown_export_extension_is_refused(capsys, tmp_path):
    out = tmp_path / "aws.step"
    err = run_error(capsys, SUSPENDED, "--position", *CENTRE, "--export", str(out))
    assert "unknown export format '.step'" in err and ".stl, .obj, .ply, .glb" in err
    assert not out.exists()


@pytest.mark.parametrize("flag", [["--slice", "moment=0,0,0"], ["--project", "force"]])
def test_slice_or_projection_of_a_three_dof_robot_is_refused(capsys, flag):
    err = run_error(capsys, PLANAR, "--position", "0", "0", "4", *flag)
    assert "3 DOF" in err and f"drop {flag[0]}" in err


def test_empty_slice_is_an_error(capsys):
    err = run_error(capsys, SUSPENDED, "--position", *CENTRE, "--slice", "moment=1e6,0,0")
    assert "is empty" in err and "cannot balance that moment" in err


@pytest.fixture
def weak_robot(tmp_path):
    data = yaml.safe_load((CONFIGS / "robocrane_6x6.yaml").read_text())
    data["cable"]["tension"] = {"min": 1.0, "max": 2.0}  # below a cable's own weight
    path = tmp_path / "weak.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


def test_empty_aws_is_reported(capsys, weak_robot, tmp_path):
    doc = run_json(capsys, weak_robot, "--position", "0", "0", "2")
    assert doc["empty"] is True and doc["feasible"] is False
    assert doc["capacity_margin"] is None and doc["facets"] == [] and doc["vertex_count"] == 0
    assert doc["volume"] == 0.0 and doc["watertight"] is False
    assert "own weight" in doc["reason"]
    err = run_error(capsys, weak_robot, "--position", "0", "0", "2", "--export", str(tmp_path / "x.stl"))
    assert "nothing to export" in err


def test_flat_aws_is_reported(capsys, tmp_path):
    # the camera at the height of its anchors: every chord is horizontal, W_u has rank 2
    doc = run_json(capsys, CAMERA, "--position", "0", "0", "45")
    assert doc["flat"] is True and doc["mesh"] is None and doc["volume"] == 0.0
    assert len(doc["equalities"]) == 1 and doc["equalities"][0]["normal"] == pytest.approx([0, 0, 1], abs=1e-12)
    assert doc["feasible"] is False and doc["capacity_margin"] < 0  # gravity points out of the plane
    err = run_error(capsys, CAMERA, "--position", "0", "0", "45", "--export", str(tmp_path / "x.glb"))
    assert "nothing to export" in err and "flat" in err
