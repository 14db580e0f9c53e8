"""The model comparison over a workspace section (Section VI of the paper) and ``wrenchset compare``."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import wrenchset as ws
from test_cli_statics import run_error, write_robot  # robot-file and error-run helpers shared by the CLI tests
from wrenchset.cli import main
from wrenchset.cli.compare import default_out
from wrenchset.regions import CylinderRegion
from wrenchset.report import compare_models

CONFIG = str(Path(__file__).resolve().parents[1] / "configs" / "robocrane_6x6.yaml")
FIGURES = ("validity_ratio.png", "tension_error_parabolic.png", "tension_error_massless.png",
           "length_error_parabolic.png", "length_error_massless.png")
MAXIMA = {  # summary.json key -> CSV column
    "max_error_parabolic": "error_parabolic",
    "max_error_massless": "error_massless",
    "max_length_error_parabolic": "length_error_parabolic",
    "max_length_error_massless": "length_error_massless",
}


def read_csv(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def column(rows, name: str) -> np.ndarray:
    return np.array([float(r[name]) if r[name] != "" else np.nan for r in rows])


def check_summary_against_csv(summary: dict, rows: list[dict[str, str]]) -> None:
    kept = np.array([r["excluded"] == "0" for r in rows])
    ratio = column(rows, "min_validity_ratio")
    assert summary["poses"] == len(rows)
    assert summary["excluded_poses"] == int(np.count_nonzero(~kept))
    for key, col in MAXIMA.items():
        assert summary[key] == pytest.approx(np.max(column(rows, col)[kept]), rel=1e-11), key
    valid = ratio >= 1.0
    assert summary["max_error_parabolic_valid"] == pytest.approx(
        np.max(column(rows, "error_parabolic")[kept & valid]), rel=1e-11)
    assert summary["valid_fraction"] == pytest.approx(np.mean(valid), abs=1e-15)


@pytest.fixture(scope="module")
def coarse_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("compare") / "out"
    assert main(["compare", CONFIG, "--resolution", "7", "--out", str(out)]) == 0
    return out


def test_compare_writes_every_file(coarse_run):
    for name in FIGURES:
        data = (coarse_run / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000, name
    assert {p.name for p in coarse_run.iterdir()} == set(FIGURES) | {"poses.csv", "summary.json"}


def test_summary_is_consistent_with_csv(coarse_run):
    summary = json.loads((coarse_run / "summary.json").read_text())
    rows = read_csv(coarse_run / "poses.csv")
    # the 7 x 7 lattice over the bounding square of the r = 2.5 m disc keeps 29 points
    assert len(rows) == 29
    for key in (*MAXIMA, "max_error_parabolic_valid", "valid_fraction"):
        assert 0.0 <= summary[key] <= 1.0, key
    check_summary_against_csv(summary, rows)
    s = summary["settings"]
    assert (s["height"], s["payload"], s["resolution"]) == (0.0, 0.0, 7)
    assert s["axial_stiffness"] == 7.85e6


def test_csv_errors_agree_with_the_statics(coarse_run, robocrane):
    rows = read_csv(coarse_run / "poses.csv")
    row = rows[len(rows) // 3]
    pose = [float(row[k]) for k in "xyz"]
    para = ws.solve_statics(robocrane, pose, model="parabolic").cables
    mass = ws.solve_statics(robocrane, pose, model="massless").cables
    ref = ws.solve_statics(robocrane, pose, model="elastic-catenary").cables
    rel = lambda a, b: np.max(np.abs(a - b) / b)  # noqa: E731
    assert float(row["error_parabolic"]) == pytest.approx(rel(para.tension_max, ref.tension_max), rel=1e-9)
    assert float(row["error_massless"]) == pytest.approx(rel(mass.tension_max, ref.tension_max), rel=1e-9)
    assert float(row["length_error_parabolic"]) == pytest.approx(rel(para.length, ref.length), rel=1e-9)
    assert float(row["length_error_massless"]) == pytest.approx(rel(mass.length, ref.length), rel=1e-9)
    assert float(row["min_validity_ratio"]) == pytest.approx(para.validity_ratio.min(), rel=1e-11)


def test_excluded_poses_are_left_out(tmp_path, robocrane):
    # A region reaching beyond the base triangle: there some cables would have to push.
    wide = robocrane.with_changes(workspace=CylinderRegion(np.zeros(3), 9.0, 5.0))
    comparison = compare_models(wide, 0.0, resolution=7)
    comparison.write_csv(tmp_path / "poses.csv")
    rows = read_csv(tmp_path / "poses.csv")
    summary = comparison.summary()
    excluded = np.array([r["excluded"] == "1" for r in rows])
    assert 0 < excluded.sum() < len(rows)
    statuses = [[r[k] for k in ("status_massless", "status_parabolic", "status_elastic_catenary")] for r in rows]
    assert [any(s != "ok" for s in st) for st in statuses] == excluded.tolist()
    check_summary_against_csv(summary, rows)
    # An excluded pose has no error: the catenary that failed there gives no values (empty cells).
    everything = column(rows, "error_parabolic")
    assert np.isnan(everything[excluded]).all() and np.isfinite(everything[~excluded]).all()
    assert np.nanmax(everything) == pytest.approx(summary["max_error_parabolic"], rel=1e-12)
    assert summary["excluded_by_model"]["parabolic"]["slack"] > 0


def test_paper_bounds_full_payload():
    # Section VI: with the full payload the error on maximal tension stays below
    # 0.05% at z = 0 and below 0.07% at z = 5 m.
    robot = ws.load_robot(CONFIG)
    for height, bound in ((0.0, 5e-4), (5.0, 7e-4)):
        s = compare_models(robot, height, payload=450.0, resolution=9).summary()
        assert s["excluded_poses"] == 0
        assert 0.0 < s["max_error_parabolic"] < bound, height
        assert s["valid_fraction"] == 1.0


def test_paper_bounds_unloaded():
    # Section VI, unloaded 50 kg platform at z = 0: parabolic error below 3.3%
    # (1.5% where the validity ratio holds); massless error reaches 40%; length
    # errors of about 0.1% (parabolic) and up to 3% (massless).
    s = compare_models(ws.load_robot(CONFIG), 0.0, resolution=9).summary()
    assert s["max_error_parabolic"] < 0.033
    assert s["max_error_parabolic_valid"] < 0.015
    assert s["max_error_massless"] > 0.40
    assert s["max_length_error_parabolic"] < 0.002
    assert 0.01 < s["max_length_error_massless"] < 0.03
    assert 0.5 < s["valid_fraction"] < 1.0


def test_default_output_folder():
    assert default_out("configs/robocrane_6x6.yaml", 5.0, 450.0) == Path("reports/robocrane_6x6/z5_payload450")
    assert default_out("a/b.yml", 2.5, 0.0) == Path("reports/b/z2.5_payload0")


# --------------------------------------------------------------------------- error paths
def test_height_outside_workspace(capsys, tmp_path):
    err = run_error(capsys, "compare", CONFIG, "--height", "6", "--out", str(tmp_path))
    assert "outside the workspace" in err


def test_bad_resolution(capsys, tmp_path):
    with pytest.raises(SystemExit) as exc:  # an argparse error, before the robot file is read
        main(["compare", CONFIG, "--resolution", "1", "--out", str(tmp_path)])
    assert exc.value.code == 2
    assert "--resolution: expected a whole number of at least 2, got 1" in capsys.readouterr().err


def test_no_workspace(capsys, tmp_path, robocrane):
    config = write_robot(tmp_path, robocrane, lambda d: d.pop("workspace"))
    err = run_error(capsys, "compare", config, "--out", str(tmp_path / "o"))
    assert "workspace: missing key" in err


def test_compare_needs_axial_stiffness(capsys, tmp_path, robocrane):
    config = write_robot(tmp_path, robocrane, lambda d: d["cable"].pop("axial_stiffness"))
    err = run_error(capsys, "compare", config, "--resolution", "3", "--out", str(tmp_path / "o"))
    assert "axial_stiffness" in err
    assert not (tmp_path / "o").exists()


def test_compare_refuses_redundant_robot(capsys, tmp_path, robocrane):
    def add_cable(d):
        d["cables"].append({"anchor": [0.0, 8.0, 8.0], "attachment": [0.0, 0.4, 0.0]})
    config = write_robot(tmp_path, robocrane, add_cable)
    err = run_error(capsys, "compare", config, "--out", str(tmp_path / "o"))
    assert "wrenchset distribute" in err


def test_negative_payload_is_refused(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["compare", CONFIG, "--payload", "-1"])
    assert exc.value.code == 2
    assert "at least 0 kg" in capsys.readouterr().err
    with pytest.raises(ws.PoseError, match="payload"):
        compare_models(ws.load_robot(CONFIG), payload=float("nan"))


# --------------------------------------------------------------------------- symmetries
def error_images(comparison) -> dict[str, np.ndarray]:
    values = {"min_validity_ratio": comparison.min_validity_ratio, **comparison.errors}
    return {k: comparison.grid.to_image(v) for k, v in values.items()}


def test_rotating_the_robot_rotates_the_maps(robocrane):
    # A quarter turn of the whole robot about z maps the square lattice and the
    # disc onto themselves: each map turns with it.
    quarter = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    turned = robocrane.with_changes(anchors=robocrane.anchors @ quarter.T,
                                    attachments=robocrane.attachments @ quarter.T)
    before = error_images(compare_models(robocrane, 1.0, payload=100.0, resolution=9))
    after = error_images(compare_models(turned, 1.0, payload=100.0, resolution=9))
    for key in before:
        # image[j, i] is (x_i, y_j) and (x, y) turns to (-y, x): after[j, i] = before[N-1-i, j]
        np.testing.assert_allclose(after[key], np.rot90(before[key], k=-1), rtol=1e-8, atol=1e-12,
                                   equal_nan=True, err_msg=key)
        assert not np.allclose(np.nan_to_num(after[key]), np.nan_to_num(before[key])), key


@settings(max_examples=8)
@given(height=st.floats(0.0, 5.0), payload=st.floats(0.0, 450.0))
def test_mirror_symmetry_and_bound_across_sections(robocrane, height, payload):
    # Table I is symmetric about the plane x = 0: every map is too; and the
    # parabolic model stays within the paper's 3.3% everywhere in the workspace.
    comparison = compare_models(robocrane, height, payload=payload, resolution=7)
    for key, image in error_images(comparison).items():
        np.testing.assert_allclose(image, image[:, ::-1], rtol=1e-8, atol=1e-12, equal_nan=True, err_msg=key)
    assert comparison.summary()["max_error_parabolic"] < 0.033
