"""The command line's promises about its arguments, its environment and its output files:

- a bad argument is one line on stderr, exit status 2, before any work;
- an environment error (permission, read-only file system, no space left,
  out of memory) is one line naming the path and the cause, exit status 2;
- the robot's name never leads a report outside ``reports/``; no output is
  written through a symbolic link; every output is replaced whole;
- a report too large for the machine is refused, in a fraction of a second,
  unless ``--yes``;
- ``--poses`` files are read, computed and written a chunk at a time, and the
  streamed output holds the values of one whole-batch library call.
"""

from __future__ import annotations

import argparse
import copy
import errno
import json
import math
import os
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

import wrenchset as ws
import wrenchset._files as files
from conftest import CONFIGS
from wrenchset.cli import _poses_args, environment_error, main
from wrenchset.cli._arg_types import finite_number, heights_list, payload_kg
from wrenchset.cli.aws import slice_moment
from wrenchset.cli.distribute import distribution_json
from wrenchset.cli.statics import statics_json
from wrenchset.poses import read_poses_csv
from wrenchset.sweep import SweepSettings
from wrenchset.sweep.estimate import ReportLimits, check_limits, estimate_comparison, estimate_report, sweep_size
from wrenchset.workspace import region_lattice, section_grid

ROBOCRANE = str(CONFIGS / "robocrane_6x6.yaml")
SUSPENDED = str(CONFIGS / "suspended_8x6.yaml")
#: the flags of the smallest report
SMALL = ["--resolution", "3", "--workers", "1", "--no-interactive", "--elastic-samples", "0"]


def one_line_error(capsys, argv: list[str]) -> str:
    """Run the command; it must fail with exit status 2 and one line on stderr, no traceback."""
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("wrenchset") and "error:" in lines[0], err
    return lines[0]


@pytest.fixture
def no_work(monkeypatch):
    """Fail the test if a sweep is planned, a comparison computed or an AWS built."""
    def refuse(*args, **kwargs):
        raise AssertionError("work started before the arguments were checked")

    for name in ("plan_sweep", "run_sweep"):
        refuse_in(monkeypatch, name, refuse)
    monkeypatch.setattr("wrenchset.report.compare.compare_models", refuse)
    monkeypatch.setattr("wrenchset.aws.available_wrench_set", refuse)


def refuse_in(monkeypatch, name: str, replacement) -> None:
    """Replace a function of :mod:`wrenchset.sweep.run` in it and in the package that names it."""
    import wrenchset.sweep
    import wrenchset.sweep.run

    # the package first: looking the name up there loads (and keeps) the real function
    monkeypatch.setattr(wrenchset.sweep, name, replacement)
    monkeypatch.setattr(wrenchset.sweep.run, name, replacement)


def robot_file(tmp_path: Path, robocrane, **changes) -> str:
    data = copy.deepcopy(dict(robocrane.raw))
    data.update(changes)
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return str(path)


# --------------------------------------------------------------------------- arguments, before any work
@pytest.mark.parametrize("argv, message", [
    (["report", ROBOCRANE, "--heights", "abc"], "argument --heights: expected heights in m"),
    (["report", ROBOCRANE, "--heights", "1,nan"], "argument --heights"),
    (["report", ROBOCRANE, "--resolution", "1"], "--resolution: expected a whole number of at least 2, got 1"),
    (["report", ROBOCRANE, "--resolution", "ten"], "--resolution: expected a whole number, got 'ten'"),
    (["report", ROBOCRANE, "--workers", "0"], "--workers: expected a whole number of at least 1"),
    (["report", ROBOCRANE, "--chunk-size", "0"], "--chunk-size: expected a whole number of at least 1"),
    (["report", ROBOCRANE, "--elastic-samples", "-1"], "--elastic-samples: expected a whole number of at least 0"),
    (["report", ROBOCRANE, "--orientations", "tilt=3"], "orientations: cannot read 'tilt=3'"),
    (["compare", ROBOCRANE, "--height", "inf"], "--height: expected a finite number, got 'inf'"),
    (["compare", ROBOCRANE, "--height", "99"], "height 99 m is outside the workspace"),
    (["compare", ROBOCRANE, "--resolution", "1"], "--resolution: expected a whole number of at least 2"),
    (["statics", ROBOCRANE, "--model", "parabolic"], "one of the arguments --position --poses is required"),
])
def test_bad_arguments_fail_in_one_line_before_any_work(capsys, no_work, tmp_path, argv, message):
    start = time.perf_counter()
    line = one_line_error(capsys, argv + ["--out", str(tmp_path / "out")] if argv[0] != "statics" else argv)
    assert time.perf_counter() - start < 1.0
    assert message in line
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("orientations", ["10,0,0", "0,0,5", "0,10,0;0,0,0;0,0,-3"])
def test_a_planar_report_with_an_off_plane_orientation_fails_before_any_work(capsys, tmp_path, orientations):
    """Roll and yaw take a planar robot's cables out of its plane: refused at once, as every entry point
    refuses such a pose, not recorded as an error at every pose of the sweep.
    """
    import wrenchset.sweep.run as run

    start = time.perf_counter()
    line = one_line_error(capsys, ["report", str(CONFIGS / "planar_4x3.yaml"), "--orientations", orientations,
                                   "--out", str(tmp_path / "out")])
    assert time.perf_counter() - start < 5.0
    index = 2 if orientations.count(";") else 0
    assert line.startswith(f"wrenchset: error: orientations[{index}]: planar-4x3 is planar (x-z plane): "
                           f"y, roll and yaw must be 0")
    assert not (tmp_path / "out").exists()
    with pytest.raises(ws.PoseError, match=r"orientations\[0\]"):
        run.plan_sweep(CONFIGS / "planar_4x3.yaml", SweepSettings(orientations="0,0,5"))


def test_a_planar_report_one_section_wide_has_its_maps(capsys, tmp_path):
    """A coarse planar report: each map is one row of poses, drawn without contour lines."""
    out = tmp_path / "out"
    assert main(["report", str(CONFIGS / "planar_4x3.yaml"), "--orientations", "0,10,0", "--resolution", "5",
                 "--no-interactive", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["sweep"]["poses"] == 25 and summary["sweep"]["orientation_set_deg"] == [[0.0, 10.0, 0.0]]
    maps = sorted(p.name for p in (out / "maps").glob("*.png"))
    heights = sorted({name.split("-", 1)[1] for name in maps})
    assert len(heights) == 3
    assert maps == sorted(f"{kind}-{h}" for kind in ("validity", "feasibility", "tension", "margin") for h in heights)


def test_export_into_a_missing_folder_fails_before_computing(capsys, no_work, tmp_path):
    target = tmp_path / "missing" / "aws.stl"
    line = one_line_error(capsys, ["aws", SUSPENDED, "--position", "0", "0", "10", "--export", str(target)])
    assert line == f"wrenchset: error: {target.parent}: no such folder; make it first, or give another file name " \
                   f"(check the path)"


def test_export_onto_a_folder_fails_before_computing(capsys, no_work, tmp_path):
    folder = tmp_path / "mesh.stl"
    folder.mkdir()
    line = one_line_error(capsys, ["aws", SUSPENDED, "--position", "0", "0", "10", "--export", str(folder)])
    assert line == f"wrenchset: error: {folder}: is a folder; give a file name (give a file name, not a folder)"


@pytest.mark.parametrize("command", ["report", "compare"])
def test_output_folder_under_a_file_fails_before_any_work(capsys, no_work, tmp_path, command):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder\n")
    line = one_line_error(capsys, [command, ROBOCRANE, "--out", str(blocker / "out")])
    assert f"{blocker}: exists and is not a folder" in line
    assert blocker.read_text() == "not a folder\n"


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a 0o555 folder: chmod cannot make it read-only")
@pytest.mark.parametrize("command", ["report", "compare"])
def test_read_only_output_folder_fails_before_any_work(capsys, no_work, tmp_path, command):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    try:
        line = one_line_error(capsys, [command, ROBOCRANE, "--out", str(locked)])
    finally:
        locked.chmod(0o755)
    assert f"{locked}: Permission denied" in line


@pytest.mark.parametrize("command", ["report", "compare"])
def test_read_only_file_system_fails_before_any_work(capsys, no_work, monkeypatch, tmp_path, command):
    def read_only(*args, **kwargs):
        raise OSError(errno.EROFS, os.strerror(errno.EROFS), kwargs.get("dir"))

    monkeypatch.setattr(files.tempfile, "mkstemp", read_only)
    out = tmp_path / "out"
    line = one_line_error(capsys, [command, ROBOCRANE, "--out", str(out)])
    assert line == (f"wrenchset: error: {tmp_path}: Read-only file system (the file system is read-only: "
                    f"write elsewhere)")


# --------------------------------------------------------------------------- environment errors while writing
class _FullDisk:
    """An open file on a full disk: every write raises ENOSPC."""

    def __init__(self, *args, **kwargs):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def write(self, data):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def test_full_disk_while_exporting_is_one_line_naming_the_file(capsys, monkeypatch, tmp_path):
    monkeypatch.setattr(files, "open", _FullDisk, raising=False)
    target = tmp_path / "aws.stl"
    line = one_line_error(capsys, ["aws", SUSPENDED, "--position", "0", "0", "10", "--export", str(target)])
    assert line == f"wrenchset: error: {target}: No space left on device (free some disk space, or write elsewhere)"
    assert os.listdir(tmp_path) == []  # neither the file nor its temporary


def test_full_disk_while_writing_a_comparison(capsys, monkeypatch, tmp_path):
    monkeypatch.setattr(files, "open", _FullDisk, raising=False)
    out = tmp_path / "out"
    line = one_line_error(capsys, ["compare", ROBOCRANE, "--resolution", "5", "--out", str(out)])
    assert line == f"wrenchset: error: {out / 'summary.json'}: No space left on device (free some disk space, " \
                   f"or write elsewhere)"
    assert not [p for p in out.iterdir() if p.name.endswith(".tmp")]


def test_full_disk_on_the_standard_output(capsys, monkeypatch):
    monkeypatch.setattr("sys.stdout", _FullDisk())
    line = one_line_error(capsys, ["statics", ROBOCRANE, "--model", "parabolic", "--position", "0", "0", "1",
                                   "--json"])
    assert line == "wrenchset: error: standard output: No space left on device (free some disk space, " \
                   "or write elsewhere)"


def test_out_of_memory_is_one_line(capsys, monkeypatch, tmp_path):
    def too_big(*args, **kwargs):
        raise MemoryError("Unable to allocate 201. GiB for an array with shape (3000, 3000, 3000)")

    refuse_in(monkeypatch, "plan_sweep", too_big)
    line = one_line_error(capsys, ["report", ROBOCRANE, "--out", str(tmp_path / "out"), *SMALL])
    assert line.startswith("wrenchset: error: out of memory; ask for less at once")


@pytest.mark.parametrize("error, message", [
    (MemoryError(), "out of memory; ask for less at once"),
    (RecursionError("maximum recursion depth exceeded"), "an input is nested too deeply to handle"),
])
def test_a_robot_file_that_exhausts_the_reader_is_one_line(capsys, monkeypatch, error, message):
    def exhausted(path):
        raise error

    monkeypatch.setattr("wrenchset.exchange.robot_reader.load_robot", exhausted)
    assert one_line_error(capsys, ["check", ROBOCRANE]).startswith(f"wrenchset: error: {message}")


@pytest.mark.parametrize("parse, text, message", [
    (payload_kg, "heavy", "expected a mass in kg, got 'heavy'"),
    (payload_kg, "-1", "expected a finite mass of at least 0 kg, got '-1'"),
    (payload_kg, "inf", "expected a finite mass of at least 0 kg, got 'inf'"),
    (payload_kg, "1,2", "expected a mass in kg, got '1,2'"),
    (finite_number, "nan", "expected a finite number, got 'nan'"),
    (finite_number, "x" * 60, f"expected a finite number, got '{'x' * 40}'"),  # the text cut
    (heights_list, "1,,2", "expected heights in m separated by commas, such as 0,2.5,5, got '1,,2'"),
    (heights_list, "", "expected heights in m separated by commas, such as 0,2.5,5, got ''"),
    (slice_moment, "moment=1,2", "expected moment=MX,MY,MZ with three finite numbers [N m] (for example "
                                 "moment=0,0,0), got 'moment=1,2'"),
    (slice_moment, "moment=0,inf,0", "expected moment=MX,MY,MZ"),
    (slice_moment, "torque=0,0,0", "expected moment=MX,MY,MZ"),
])
def test_number_arguments_are_refused_with_what_is_expected(parse, text, message):
    with pytest.raises(argparse.ArgumentTypeError) as info:
        parse(text)
    assert str(info.value).startswith(message)


def test_number_arguments_give_their_values():
    assert payload_kg("0") == 0.0 and payload_kg(" 2.5e2 ") == 250.0 and finite_number("-3") == -3.0
    assert heights_list("0,2.5,5") == [0.0, 2.5, 5.0] and heights_list("7") == [7.0]
    assert slice_moment("moment=300,-200,1e2") == (300.0, -200.0, 100.0)


def test_environment_error_lines():
    assert environment_error(PermissionError(errno.EACCES, "Permission denied", "/x/y")) == \
        "/x/y: Permission denied (check the permissions, or write elsewhere)"
    assert environment_error(OSError(errno.EXDEV, "Invalid cross-device link", "/a", None, "/b")) == \
        "/a -> /b: Invalid cross-device link"
    assert environment_error(OSError("a library's own message")) == "a library's own message"
    assert len(environment_error(OSError(errno.EIO, "x" * 1000, "/p"))) == 300


# --------------------------------------------------------------------------- where reports go
@pytest.mark.parametrize("name, folder", [
    ("../x", "x"), ("/abs/path", "abs-path"), ("", "robot"), ("..", "robot"), ("a/b", "a-b"),
])
def test_robot_name_never_leads_outside_reports(capsys, monkeypatch, tmp_path, robocrane, name, folder):
    work = tmp_path / "work"
    work.mkdir()
    config = robot_file(tmp_path, robocrane, name=name)
    monkeypatch.chdir(work)
    assert main(["report", config, *SMALL]) == 0
    capsys.readouterr()
    assert [p.name for p in work.iterdir()] == ["reports"]
    assert [p.name for p in (work / "reports").iterdir()] == [folder]
    summary = json.loads((work / "reports" / folder / "summary.json").read_text())
    assert summary["robot"]["name"] == name
    assert sorted(p.name for p in tmp_path.iterdir()) == ["robot.yaml", "work"]


@pytest.mark.parametrize("name, slug", [
    ("suspended-8x6", "suspended-8x6"), ("../../etc", "etc"), ("C:\\temp\\x", "C-temp-x"), (".hidden", "hidden"),
    ("a b\tc", "a-b-c"), ("grue de chantier n°2", "grue-de-chantier-n-2"), ("Kran/über", "Kran-über"),
    ("-", "robot"), ("x" * 200, "x" * 80),
])
def test_path_slug(name, slug):
    assert files.path_slug(name) == slug
    assert "/" not in slug and slug not in (".", "..")


def test_a_link_in_the_report_folder_is_replaced_not_followed(capsys, tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.write_text("someone else's file\n")
    out = tmp_path / "out"
    out.mkdir()
    (out / "report.html").symlink_to(elsewhere)
    (out / "summary.json").symlink_to(elsewhere)
    assert main(["report", ROBOCRANE, "--out", str(out), *SMALL]) == 0
    capsys.readouterr()
    assert elsewhere.read_text() == "someone else's file\n"
    for name in ("report.html", "summary.json"):
        assert (out / name).is_file() and not (out / name).is_symlink()
    assert json.loads((out / "summary.json").read_text())["robot"]["name"] == "robocrane-6x6"


def test_a_linked_maps_folder_is_refused_before_the_sweep(capsys, monkeypatch, tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    out = tmp_path / "out"
    out.mkdir()
    (out / "maps").symlink_to(elsewhere, target_is_directory=True)
    refuse_in(monkeypatch, "run_sweep", lambda *a, **k: pytest.fail("the sweep started"))
    line = one_line_error(capsys, ["report", ROBOCRANE, "--out", str(out), *SMALL])
    assert f"{out / 'maps'}: is a symbolic link or not a folder" in line
    assert list(elsewhere.iterdir()) == []


def test_comparison_files_replace_links(capsys, tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.write_text("keep\n")
    out = tmp_path / "out"
    out.mkdir()
    for name in ("summary.json", "poses.csv", "validity_ratio.png"):
        (out / name).symlink_to(elsewhere)
    assert main(["compare", ROBOCRANE, "--resolution", "5", "--out", str(out)]) == 0
    capsys.readouterr()
    assert elsewhere.read_text() == "keep\n"
    for name in ("summary.json", "poses.csv", "validity_ratio.png"):
        assert (out / name).is_file() and not (out / name).is_symlink()
    assert (out / "validity_ratio.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not [p for p in out.iterdir() if p.name.endswith(".tmp")]


def test_export_replaces_a_link(capsys, tmp_path):
    elsewhere = tmp_path / "elsewhere.stl"
    elsewhere.write_text("keep\n")
    target = tmp_path / "aws.stl"
    target.symlink_to(elsewhere)
    assert main(["aws", SUSPENDED, "--position", "0", "0", "10", "--export", str(target)]) == 0
    capsys.readouterr()
    assert elsewhere.read_text() == "keep\n"
    assert target.is_file() and not target.is_symlink() and target.stat().st_size > 84


def test_fsync_flushes_before_the_rename(monkeypatch, tmp_path):
    synced = []
    real = os.fsync
    monkeypatch.setattr(files.os, "fsync", lambda fd: (synced.append(fd), real(fd)))
    files.write_bytes(tmp_path / "a.bin", b"abc")
    assert synced == []
    files.write_bytes(tmp_path / "b.bin", b"abc", fsync=True)
    assert len(synced) == 1 and (tmp_path / "b.bin").read_bytes() == b"abc"
    assert oct((tmp_path / "b.bin").stat().st_mode & 0o777) == "0o644"


# --------------------------------------------------------------------------- size estimate
@pytest.mark.parametrize("config", sorted(CONFIGS.glob("*.yaml")), ids=lambda p: p.stem)
@pytest.mark.parametrize("resolution", [2, 7, 20])
def test_estimated_pose_count_is_the_sweeps(config, resolution):
    robot = ws.load_robot(config)
    if robot.workspace is None:
        pytest.skip("no workspace")
    settings = SweepSettings(resolution=resolution, orientations="yaw=-10:10:3")
    poses, box, orientations = sweep_size(robot, settings)
    lattice = region_lattice(robot, resolution)
    assert poses == 3 * len(lattice.points) and orientations == 3 and box == lattice.inside.size
    estimate = estimate_report(robot, settings, workers=1)
    assert estimate.poses == poses
    assert estimate_comparison(robot, resolution).poses == len(section_grid(robot, None, resolution).poses)


def test_estimate_limits():
    robot = ws.load_robot(ROBOCRANE)
    estimate = estimate_report(robot, SweepSettings(resolution=40), workers=1)
    # memory: the base plus three tables of 212 + 32 m bytes per pose
    assert estimate.memory_bytes == pytest.approx(400e6 + 3 * (212 + 32 * 6) * estimate.poses)
    assert check_limits(estimate, ReportLimits(1e12, 1e12, 1e6)) == []
    over = check_limits(estimate, ReportLimits(1e6, 1e6, 1.0))
    assert len(over) == 3 and "of memory" in over[0] and "of disk" in over[1]


def test_too_large_a_report_is_refused_at_once(capsys, no_work, tmp_path):
    main(["check", ROBOCRANE])  # the imports are not what is timed
    capsys.readouterr()
    start = time.perf_counter()
    line = one_line_error(capsys, ["report", ROBOCRANE, "--resolution", "3000", "--out", str(tmp_path / "out")])
    assert time.perf_counter() - start < 0.5
    assert "this report would take" in line and "(21,191,160,000 poses)" in line
    assert "TB of memory" in line and "pass --yes to start it anyway" in line
    assert not (tmp_path / "out").exists()


def test_yes_starts_a_report_over_the_limits(capsys, monkeypatch, tmp_path):
    import wrenchset.sweep.estimate as estimate

    monkeypatch.setattr(estimate, "default_limits", lambda out: ReportLimits(1.0, 1.0, 0.0))
    out = tmp_path / "out"
    line = one_line_error(capsys, ["report", ROBOCRANE, "--out", str(out), *SMALL])
    assert "of memory" in line and "of disk" in line and "pass --yes" in line
    assert main(["report", ROBOCRANE, "--out", str(out), "--yes", *SMALL]) == 0
    assert (out / "report.html").is_file()
    assert "15 poses (15 positions x 1 orientations) in 1 chunks" in capsys.readouterr().err


def test_too_large_a_comparison_is_refused(capsys, no_work, tmp_path):
    line = one_line_error(capsys, ["compare", ROBOCRANE, "--resolution", "30000", "--out", str(tmp_path / "o")])
    assert "this comparison would take" in line and "--yes" in line


def test_yes_starts_a_comparison_over_the_limits(capsys, monkeypatch, tmp_path):
    import wrenchset.sweep.estimate as estimate

    monkeypatch.setattr(estimate, "default_limits", lambda out: ReportLimits(math.inf, math.inf, 1.0))
    out = tmp_path / "out"
    line = one_line_error(capsys, ["compare", ROBOCRANE, "--resolution", "5", "--out", str(out)])
    assert line == (f"wrenchset: error: {ROBOCRANE}: this comparison would take 5 s (the limit is 1 s) (13 poses). "
                    f"Lower --resolution, or pass --yes to start it anyway")
    assert not out.exists()
    assert main(["compare", ROBOCRANE, "--resolution", "5", "--out", str(out), "--yes"]) == 0
    assert json.loads((out / "summary.json").read_text())["poses"] == 13


# --------------------------------------------------------------------------- streamed --poses outputs
def write_poses(path: Path, rows: np.ndarray, blank_every: int = 0) -> None:
    lines = ["x,y,z,roll,pitch,yaw"]
    for k, row in enumerate(rows):
        lines.append(",".join(repr(float(v)) for v in row))
        if blank_every and k % blank_every == 0:
            lines.append("")
    path.write_text("\n".join(lines) + "\n")


@pytest.fixture
def rows():
    rng = np.random.default_rng(7)
    n = 53
    return np.column_stack([rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(0.5, 4.5, n),
                            rng.uniform(-0.1, 0.1, (n, 3))])


@pytest.fixture
def chunked(monkeypatch):
    """Chunks of 7 poses, and the sizes of the batches the library was given."""
    sizes = []
    real = _poses_args._csv_chunks

    def record(path, size):
        for chunk in real(path, 7):
            sizes.append(len(chunk))
            yield chunk

    monkeypatch.setattr(_poses_args, "_csv_chunks", record)
    return sizes


def test_streamed_statics_json_is_the_whole_batch_result(capsys, tmp_path, robocrane, rows, chunked):
    path = tmp_path / "poses.csv"
    write_poses(path, rows, blank_every=10)
    assert main(["statics", ROBOCRANE, "--model", "parabolic", "--payload", "100", "--poses", str(path),
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert chunked == [7] * 7 + [4]
    whole = ws.solve_statics(robocrane, read_poses_csv(path), model="parabolic", payload=100.0)
    assert doc == json.loads(json.dumps(statics_json(whole, robocrane, 100.0)))
    assert len(doc["poses"]) == 53 and doc["poses"][52]["position"] == rows[52, :3].tolist()


def test_streamed_distribute_json_is_the_whole_batch_result(capsys, tmp_path, rows, chunked):
    suspended = ws.load_robot(SUSPENDED)
    path = tmp_path / "poses.csv"
    rows = rows * [3, 3, 1, 1, 1, 1] + [0, 0, 8, 0, 0, 0]
    write_poses(path, rows)
    assert main(["distribute", SUSPENDED, "--poses", str(path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    poses = read_poses_csv(path)
    whole = ws.distribute(suspended, poses)
    expected = json.loads(json.dumps(distribution_json(whole, suspended, suspended.payload_min, poses)))
    for got, want in zip(doc["poses"], expected["poses"], strict=True):
        want.pop("solve_time"), got.pop("solve_time")  # a timing, not a value
        assert got == want
    assert {k: v for k, v in doc.items() if k != "poses"} == {k: v for k, v in expected.items() if k != "poses"}


def test_streamed_table_numbers_poses_across_chunks(capsys, tmp_path, rows, chunked):
    path = tmp_path / "poses.csv"
    write_poses(path, rows[:15])
    assert main(["statics", ROBOCRANE, "--model", "massless", "--poses", str(path)]) == 0
    out = capsys.readouterr().out
    assert out.count("robocrane-6x6: massless cables") == 1
    assert [int(line.split()[1].rstrip(":")) for line in out.splitlines() if line.startswith("pose ")] == \
        list(range(1, 16))


def test_chunks_that_fill_the_file_exactly(capsys, tmp_path, rows, chunked):
    path = tmp_path / "poses.csv"
    write_poses(path, rows[:14])
    with path.open("a") as handle:
        handle.write("\n\n")
    assert main(["statics", ROBOCRANE, "--model", "massless", "--poses", str(path), "--json"]) == 0
    assert len(json.loads(capsys.readouterr().out)["poses"]) == 14 and chunked == [7, 7]


def test_a_bad_line_in_a_later_chunk_is_named(capsys, tmp_path, rows, chunked):
    path = tmp_path / "poses.csv"
    write_poses(path, rows, blank_every=10)
    lines = path.read_text().splitlines()
    lines[40] = "0,abc,1,0,0,0"
    path.write_text("\n".join(lines) + "\n")
    line = one_line_error(capsys, ["statics", ROBOCRANE, "--model", "massless", "--poses", str(path), "--json"])
    assert line == f"wrenchset: error: {path}: line 41: column y: expected a number, got 'abc'"


@pytest.mark.parametrize("text, message", [
    ("", "the file is empty"),
    ("x,y,z\n\n\n", "no poses in the file, only a header"),
    ("x,y\n0,0\n", "missing column(s) z"),
])
def test_chunked_reading_keeps_the_file_checks(capsys, tmp_path, chunked, text, message):
    path = tmp_path / "poses.csv"
    path.write_text(text)
    line = one_line_error(capsys, ["statics", ROBOCRANE, "--model", "massless", "--poses", str(path)])
    assert message in line


def test_memory_follows_the_chunk_not_the_file(capsys, monkeypatch, tmp_path, rows):
    """The library is never given more than a chunk of poses at once."""
    import wrenchset.statics

    given = []
    real = wrenchset.statics.solve_statics

    def solve(robot, poses, *args, **kwargs):
        given.append(len(poses))
        return real(robot, poses, *args, **kwargs)

    monkeypatch.setattr(wrenchset.statics, "solve_statics", solve)
    path = tmp_path / "poses.csv"
    write_poses(path, np.tile(rows, (5, 1))[:250])
    real_chunks = _poses_args.pose_chunks_from_args
    monkeypatch.setattr("wrenchset.cli.statics.pose_chunks_from_args", lambda args: real_chunks(args, 64))
    assert main(["statics", ROBOCRANE, "--model", "massless", "--poses", str(path), "--json"]) == 0
    assert len(json.loads(capsys.readouterr().out)["poses"]) == 250
    assert given == [64, 64, 64, 58]
