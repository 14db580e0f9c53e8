"""The workspace report: its files agree with the per-pose table and with each other."""

from __future__ import annotations

import base64
import gzip
import io
import json
import re

import numpy as np
import pandas as pd
import pytest
import trimesh

from conftest import ROOT
from wrenchset.cli import main
from wrenchset.cli.progress import ProgressReporter
from wrenchset.exceptions import SweepError
from wrenchset.report.html import markdown_to_html
from wrenchset.report.summary import position_aggregates
from wrenchset.report.workspace_report import feasible_boundary_mesh, lattice_section, write_workspace_report
from wrenchset.sweep import SweepSettings, plan_sweep, run_sweep
from wrenchset.workspace import region_lattice

CONFIG = ROOT / "configs" / "robocrane_6x6.yaml"
SETTINGS = SweepSettings(resolution=7, orientations="0,0,0;0,0,15", chunk_size=200, elastic_samples=10)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    result = run_sweep(plan_sweep(CONFIG, SETTINGS), out, workers=1)
    files = write_workspace_report(result, out, dpi=40)
    return result, files, out


def test_summary_agrees_with_the_table(report):
    result, files, out = report
    s = json.loads(files.summary_json.read_text())
    c = result.columns
    assert s["sweep"]["poses"] == len(c["pose"]) == result.plan.total
    assert s["feasibility"]["feasible_fraction"] == pytest.approx(np.mean(c["feasible"]))
    per_point = position_aggregates(result)
    assert s["feasibility"]["feasible_positions"] == int(per_point["feasible"].sum())
    cylinder = np.pi * 2.5**2 * 5.0  # Table I: radius 2.5 m, height 5 m
    assert s["feasibility"]["region_volume"] == pytest.approx(cylinder)
    assert s["feasibility"]["feasible_volume"] == pytest.approx(cylinder * per_point["feasible"].mean())
    largest = s["tension"]["largest"]
    assert largest["value"] == pytest.approx(np.nanmax(c["tension_peak_heavy"]))
    p = largest["pose"]
    assert largest["position"] == pytest.approx([c["x"][p], c["y"][p], c["z"][p]])
    if s["margin"]["worst"] is not None:
        assert s["margin"]["worst"]["value"] == pytest.approx(np.min(c["margin"][np.isfinite(c["margin"])]))
    assert s["parabolic_validity"]["valid_fraction"] == pytest.approx(np.mean(c["validity_min"] >= 1.0))
    assert s["elastic_catenary"]["tension_relative_error"]["samples"] == int(
        np.isfinite(c["elastic_tension_error"]).sum())
    assert s["massless"]["disagreements"] == int(np.sum(c["feasible"] != c["feasible_massless"]))
    md = files.summary_md.read_text()
    assert f"{s['sweep']['poses']:,}" in md and "largest tension" in md


def test_tables_round_trip(report):
    """Parquet and CSV hold the sweep's columns; the CSV's floats read back bit for bit."""
    result, files, _ = report
    parquet = pd.read_parquet(files.tables[0])
    csv = pd.read_csv(files.tables[1])
    assert list(parquet.columns) == list(result.columns) == list(csv.columns)
    for k, v in result.columns.items():
        np.testing.assert_array_equal(parquet[k].to_numpy(), v, err_msg=k)
        np.testing.assert_array_equal(csv[k].to_numpy(dtype=v.dtype if v.dtype.kind != "U" else str), v,
                                      err_msg=k)
    assert len(parquet) == result.plan.total
    # the same file read without pandas: every float exact, NaN where it is NaN
    import pyarrow.csv as pcsv

    arrow = pcsv.read_csv(files.tables[1])
    for k, v in result.columns.items():
        if v.dtype.kind == "f":
            back = arrow.column(k).to_numpy(zero_copy_only=False).astype(float)
            assert np.array_equal(back, v, equal_nan=True), k


def test_csv_text(report):
    """Unquoted header and labels, True/False, empty fields for NaN, shortest float text."""
    result, files, _ = report
    lines = files.tables[1].read_text().splitlines()
    assert lines[0] == ",".join(result.columns) and '"' not in "".join(lines)
    assert len(lines) == result.plan.total + 1
    names = lines[0].split(",")
    cells = {name: [line.split(",")[i] for line in lines[1:]] for i, name in enumerate(names)}
    assert set(cells["feasible"]) <= {"True", "False"}
    assert set(cells["status_heavy"]) <= {"optimal", "infeasible", "singular", "solver-error", "error"}
    nan = np.isnan(result.columns["elastic_tension_error"])
    assert all(c == "" for c in np.array(cells["elastic_tension_error"])[nan])
    for text, value in zip(cells["tension_peak_heavy"][:50], result.columns["tension_peak_heavy"][:50], strict=True):
        if np.isnan(value):
            assert text == ""
        else:
            assert float(text) == value and len(text) <= len(repr(value))


def test_run_times(report):
    """The run-time row: present, finite, non-negative, and adding up as documented."""
    result, files, _ = report
    run = json.loads(files.summary_json.read_text())["run"]
    keys = ("wall_seconds", "compute_seconds", "compile_seconds", "evaluation_seconds", "writing_seconds",
            "poses_per_second")
    for key in keys:
        assert isinstance(run[key], float) and np.isfinite(run[key]) and run[key] >= 0, key
    assert run == files.run
    # compute = compilation in the sweep + evaluation; the writing may add compilation of its own
    assert run["evaluation_seconds"] == pytest.approx(run["compute_seconds"] - round(result.compile_seconds, 3),
                                                      abs=1e-9)
    assert run["compile_seconds"] >= round(result.compile_seconds, 3) - 1e-9
    assert run["poses_per_second"] == pytest.approx(result.plan.total / run["evaluation_seconds"], rel=1e-3)
    assert run["writing_seconds"] > 0
    row = next(line for line in files.summary_md.read_text().splitlines() if line.startswith("| run time"))
    assert "compilation" in row and "evaluation" in row and "writing" in row and "poses/s" in row


def test_compilation_is_counted_apart(tmp_path, monkeypatch):
    """Compilation in the chunks and in the writing is not evaluation, nor writing."""
    import time

    from wrenchset.report import workspace_report as report_module
    from wrenchset.sweep import run as run_module

    clock = {"sweep": 0.0, "report": 0.0}
    real = run_module.evaluate_poses

    def compiling(*args, **kwargs):
        clock["sweep"] += 0.01  # as if the chunk compiled for 10 ms
        time.sleep(0.01)
        return real(*args, **kwargs)

    monkeypatch.setattr(run_module, "evaluate_poses", compiling)
    monkeypatch.setattr(run_module, "compile_seconds", lambda: clock["sweep"])
    plan = plan_sweep(CONFIG, SweepSettings(resolution=5, chunk_size=40, elastic_samples=0))
    result = run_sweep(plan, tmp_path, workers=1)
    assert plan.chunks >= 2
    assert result.compile_seconds == pytest.approx(0.01 * plan.chunks)
    assert result.evaluation_seconds == pytest.approx(result.compute_seconds - result.compile_seconds)
    again = run_sweep(plan, tmp_path, workers=1)  # the stored chunks keep their compile time
    assert again.computed == [] and again.compile_seconds == pytest.approx(result.compile_seconds)

    calls = iter((0.0, 0.02))  # 20 ms of compilation while writing
    monkeypatch.setattr(report_module, "compile_seconds", lambda: next(calls))
    t0 = time.perf_counter()
    files = write_workspace_report(again, tmp_path, dpi=30, interactive=False)
    elapsed = time.perf_counter() - t0
    run = files.run
    assert run["compile_seconds"] == pytest.approx(round(result.compile_seconds, 3) + 0.02, abs=1.5e-3)
    assert run["evaluation_seconds"] == pytest.approx(result.compute_seconds - result.compile_seconds, abs=1.5e-3)
    assert 0 <= run["writing_seconds"] <= elapsed - 0.02 + 1e-3
    assert run["poses_per_second"] == pytest.approx(plan.total / run["evaluation_seconds"], rel=1e-3)


def test_outputs_are_replaced_whole_and_stay_in_the_folder(report, tmp_path):
    """Files are moved into place: a symbolic link at a file's name is replaced,
    not written through; a linked sub-folder is refused; no temporary file is left.
    """
    result, _, _ = report
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "keep.csv").write_text("mine\n")
    out = tmp_path / "out"
    out.mkdir()
    (out / "poses.csv").symlink_to(outside / "keep.csv")
    files = write_workspace_report(result, out, dpi=30, interactive=False)
    assert (outside / "keep.csv").read_text() == "mine\n"
    assert not (out / "poses.csv").is_symlink() and (out / "poses.csv").stat().st_size > 1000
    assert not [p for p in out.rglob("*") if p.name.endswith(".tmp")]
    assert all(p.is_file() and out in p.parents for p in files.all())

    linked = tmp_path / "linked"
    linked.mkdir()
    (linked / "maps").symlink_to(outside, target_is_directory=True)
    with pytest.raises(SweepError, match="symbolic link"):
        write_workspace_report(result, linked, dpi=30, interactive=False)
    assert sorted(p.name for p in outside.iterdir()) == ["keep.csv"]


def test_maps_and_meshes(report):
    result, files, out = report
    names = {p.name for p in files.maps}
    for kind in ("validity", "feasibility", "tension"):
        assert sum(n.startswith(kind) for n in names) == 3  # bottom, middle and top
    for path in files.maps:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    boundary = trimesh.load(out / "meshes" / "workspace.stl")
    assert boundary.is_watertight
    glb = trimesh.load(out / "meshes" / "workspace.glb", force="mesh")
    assert len(glb.faces) == len(boundary.faces)


def test_boundary_mesh_encloses_the_feasible_points(robocrane):
    """Marching cubes at level 1/2 puts the boundary halfway between a feasible
    and an infeasible lattice point: a block of feasible points is enclosed
    within half a step of it.
    """
    lattice = region_lattice(robocrane, 9)
    x, y, z = lattice.points.T
    block = (np.abs(x) <= 1.0) & (np.abs(y) <= 1.0) & (z <= 2.5)
    mesh = feasible_boundary_mesh(lattice, block)
    assert mesh.is_watertight and mesh.volume > 0
    h = lattice.spacing
    counts = np.array([np.unique(lattice.points[block, k]).size for k in range(3)])
    assert np.prod((counts - 1) * h) < mesh.volume < np.prod(counts * h)
    lo, hi = mesh.bounds
    np.testing.assert_allclose(lo, lattice.points[block].min(axis=0) - h / 2, atol=1e-9)
    np.testing.assert_allclose(hi, lattice.points[block].max(axis=0) + h / 2, atol=1e-9)
    assert feasible_boundary_mesh(lattice, np.zeros(len(lattice.points), bool)) is None


def test_section_of_the_lattice(robocrane):
    lattice = region_lattice(robocrane, 9)
    grid, ids = lattice_section(lattice, 4)
    np.testing.assert_array_equal(lattice.points[ids], grid.poses.position)
    assert np.all(lattice.points[ids, 2] == lattice.axes[2][4])
    assert grid.inside.sum() == np.sum(lattice.index[:, 2] == 4)


def test_html_is_self_contained(report):
    _, files, _ = report
    page = files.html.read_text()
    assert not re.search(r"<script[^>]+src=", page)
    assert not re.search(r"<link[^>]+href=", page)
    assert not re.search(r"<img[^>]+src=\"(?!data:)", page)
    assert page.count('<img alt=') == len(files.maps)
    # plotly.js travels compressed and unpacks to exactly the library's own file
    from plotly.offline import get_plotlyjs

    packed = re.search(r'<script id="plotly-gzip" type="application/octet-stream">([^<]+)</script>', page).group(1)
    assert gzip.decompress(base64.b64decode(packed)).decode() == get_plotlyjs()
    assert len(page) < 0.6 * len(get_plotlyjs())
    # every view: a div and its figure as JSON that parses and holds the traces
    specs = re.findall(r'<div id="(view-\d+)"[^>]*></div><script type="application/json" class="wrenchset-figure" '
                       r'data-view="(view-\d+)">(.*?)</script>', page)
    assert len(specs) >= 1
    for div, view, spec in specs:
        assert div == view and json.loads(spec)["data"]


def test_markdown_tables_become_html():
    html = markdown_to_html("# Title\n\ntext `code` <b>\n\n| | |\n|---|---|\n| a | 1 < 2 |\n")
    assert "<h1>Title</h1>" in html and "<code>code</code>" in html and "&lt;b&gt;" in html
    assert "<table><tr><td>a</td><td>1 &lt; 2</td></tr></table>" in html


def test_progress_lines_and_bar():
    plain = io.StringIO()
    progress = ProgressReporter("poses", stream=plain, interval=0.0)
    for done in (0, 500, 1000):
        progress(done, 1000)
    lines = plain.getvalue().splitlines()
    assert len(lines) == 3 and lines[-1].startswith("1,000/1,000 poses (100 %)") and "poses/s" in lines[1]
    bar = io.StringIO()
    progress = ProgressReporter("poses", stream=bar, bar=True)
    for done in (0, 250, 1000):
        progress(done, 1000)
    progress.close()
    assert "1.00k/1.00k" in bar.getvalue() and "poses/s" in bar.getvalue()


def test_cli_report_and_resume(tmp_path, capsys):
    out = tmp_path / "cli"
    args = ["report", str(CONFIG), "--out", str(out), "--resolution", "5", "--workers", "1", "--no-interactive",
            "--elastic-samples", "4", "--heights", "2.5"]
    assert main(args) == 0
    run = capsys.readouterr()
    assert "poses (100 %)" in run.err and "# Workspace report: robocrane-6x6" in run.out
    assert sorted(p.name for p in (out / "maps").iterdir()) == [
        f"{kind}-z+2p50.png" for kind in ("feasibility", "margin", "tension", "validity")]
    first = json.loads((out / "summary.json").read_text())
    assert first["sweep"]["resolution"] == 5 and (out / "report.html").is_file()
    # --resume takes the stored settings; nothing is recomputed
    assert main(["report", str(CONFIG), "--out", str(out), "--resume", "--workers", "1", "--no-interactive",
                 "--heights", "2.5"]) == 0
    again = json.loads((out / "summary.json").read_text())
    assert again["run"]["chunks_computed"] == 0 and again["run"]["chunks_reused"] == first["sweep"]["chunks"]
    assert again["sweep"]["fingerprint"] == first["sweep"]["fingerprint"]
    capsys.readouterr()
    assert main(["report", str(CONFIG), "--out", str(out), "--resolution", "6", "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert "wrenchset: error:" in err and "resolution 5 (asked: 6)" in err
    assert main(["report", str(CONFIG), "--out", str(tmp_path / "empty"), "--resume"]) == 2
    assert "no sweep to resume" in capsys.readouterr().err
    assert main(["report", str(CONFIG), "--out", str(out), "--orientations", "tilt=3"]) == 2
    assert "orientations: cannot read" in capsys.readouterr().err


def test_a_map_is_the_same_whatever_was_drawn_before(robocrane):
    """One figure draws every map: a map's pixels do not depend on the maps drawn before it
    (its legend, colour bar, contours and marks are its own).
    """
    from PIL import Image

    from wrenchset.report.figures import SectionMaps

    x, y = np.linspace(-2.0, 2.0, 9), np.linspace(-1.0, 1.0, 5)
    ramp = np.add.outer(y, x)
    marked = np.array([[0.0, 0.0], [1.0, 0.5]])
    a = dict(image=ramp, title="a", label="a [-]", contours=(0.0,), cmap="viridis")
    b = dict(image=-2.0 * ramp, title="b", label="b [N]", marked=marked, marked_label="differs", cmap="magma")

    def pixels(png: bytes) -> np.ndarray:
        return np.asarray(Image.open(io.BytesIO(png)))

    maps = SectionMaps(x, y, region=robocrane.workspace, dpi=40)
    first_a, first_b, again_a = maps.png(**a), maps.png(**b), maps.png(**a)
    alone_b = SectionMaps(x, y, region=robocrane.workspace, dpi=40).png(**b)
    np.testing.assert_array_equal(pixels(first_a), pixels(again_a))
    np.testing.assert_array_equal(pixels(first_b), pixels(alone_b))
    assert not np.array_equal(pixels(first_a), pixels(first_b))
    # the legend with the marks differs from the one without: the frames under them differ
    bottom = slice(int(0.8 * pixels(first_a).shape[0]), None)
    assert not np.array_equal(pixels(first_a)[bottom], pixels(first_b)[bottom])


@pytest.mark.parametrize("values", [
    np.array(["optimal", "infeasible", "optimal", "singular"]),
    np.array([], dtype="U8"),
    np.array([b"b", b"a", b"b"]),
    np.array([f"s{i:02d}" for i in range(40)][::-1]),  # more labels than are compared one by one
])
def test_label_codes_are_numpy_unique(values):
    from wrenchset.report.tables import label_codes

    labels, codes = label_codes(values)
    expected, inverse = np.unique(values.astype(str), return_inverse=True)
    assert labels == [str(w) for w in expected] and codes.dtype == np.int32
    np.testing.assert_array_equal(codes, inverse.reshape(-1))


def test_packed_plotlyjs_is_kept_in_the_cache(tmp_path, monkeypatch):
    """Packed once into the cache folder, then read back; an unwritable folder only costs the packing."""
    import plotly.offline
    from plotly.offline import get_plotlyjs

    from wrenchset.report.html import packed_plotlyjs

    packed = packed_plotlyjs(tmp_path)
    assert gzip.decompress(base64.b64decode(packed)).decode() == get_plotlyjs()
    kept = list(tmp_path.iterdir())
    assert len(kept) == 1 and kept[0].read_text() == packed and kept[0].name.startswith("plotly-")
    monkeypatch.setattr(plotly.offline, "get_plotlyjs", lambda: pytest.fail("packed again"))
    assert packed_plotlyjs(tmp_path) == packed
    monkeypatch.undo()
    not_a_folder = tmp_path / "file"
    not_a_folder.write_text("x")
    assert packed_plotlyjs(not_a_folder) == packed and not_a_folder.read_text() == "x"
