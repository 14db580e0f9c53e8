"""The sweep's store trusts only verified chunks, and its worker processes never outlive it.

Each reproduction of a wrong report is a case here: a chunk copied over another, a store whose
manifest was deleted while the robot file changed, values edited inside a valid chunk file,
chunk files with bad contents; then SIGTERM and SIGKILL of a running ``wrenchset report`` and an
unreachable Dask scheduler.
"""

from __future__ import annotations

import hashlib
import io
import json
import logging
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT
from wrenchset import __version__
from wrenchset._jit import source_digest
from wrenchset.exceptions import SweepError
from wrenchset.sweep import ChunkStore, SweepSettings, evaluate_poses, plan_sweep, run_sweep, stored_settings
from wrenchset.sweep import run as run_module
from wrenchset.sweep import settings as settings_module
from wrenchset.sweep.columns import column_kinds
from wrenchset.sweep.evaluate import check_columns
from wrenchset.sweep.settings import code_version, evaluation_sources, fingerprint
from wrenchset.workspace import lattice_poses

PLANAR = ROOT / "configs" / "planar_4x3.yaml"
#: 81 poses in 5 chunks of 20 (the last of one pose)
SETTINGS = SweepSettings(resolution=9, chunk_size=20, elastic_samples=4)
LOGGER = "wrenchset.sweep.run"


def planar_file(folder: Path, mass: float) -> Path:
    """The shipped planar robot with another platform mass [kg], as a file in ``folder``."""
    text = PLANAR.read_text(encoding="utf-8")
    assert "mass: 40.0" in text
    path = folder / "planar.yaml"
    path.write_text(text.replace("mass: 40.0", f"mass: {mass}"), encoding="utf-8")
    return path


def assert_same_columns(a: dict, b: dict) -> None:
    assert list(a) == list(b)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


def notices(caplog) -> list[str]:
    return [r.getMessage() for r in caplog.records if r.name == LOGGER and r.levelno == logging.WARNING]


@pytest.fixture(scope="module")
def heavy(tmp_path_factory):
    """A fresh sweep of the planar robot at 200 kg, where the feasible share differs between chunks:
    its plan, its result and its folder (copy it before changing it).
    """
    folder = tmp_path_factory.mktemp("heavy")
    plan = plan_sweep(planar_file(folder, 200.0), SETTINGS)
    result = run_sweep(plan, folder / "out", workers=1)
    shares = [result.columns["feasible"][a:b].mean() for a, b in map(plan.chunk_range, range(plan.chunks))]
    assert plan.chunks == 5 and shares[0] != shares[1]
    return plan, result, folder / "out"


def copy_of(folder: Path, tmp_path: Path) -> tuple[Path, ChunkStore]:
    out = tmp_path / "out"
    shutil.copytree(folder, out)
    return out, ChunkStore(out / "sweep")


def record_hash(store: ChunkStore, chunk: int) -> None:
    """Put the chunk file's own SHA-256 into the manifest, as if it had been stored so."""
    manifest = store.read_manifest()
    manifest["chunk_sha256"][str(chunk)] = hashlib.sha256(store.chunk_path(chunk).read_bytes()).hexdigest()
    store.write_manifest(manifest)


def raw_chunk(store: ChunkStore, chunk: int) -> dict[str, np.ndarray]:
    with np.load(store.chunk_path(chunk)) as data:
        return {k: data[k].copy() for k in data.files}


# --------------------------------------------------------------------------- the reproductions
def test_a_chunk_copied_over_another_is_computed_again(heavy, tmp_path, caplog):
    plan, fresh, folder = heavy
    out, store = copy_of(folder, tmp_path)
    shutil.copyfile(store.chunk_path(1), store.chunk_path(0))
    # what adopting it would have reported: poses 20-39 twice, 0-19 missing, another feasible share
    adopted = np.concatenate([fresh.columns["feasible"][20:40], fresh.columns["feasible"][20:]])
    assert adopted.mean() != fresh.columns["feasible"].mean()

    again = run_sweep(plan, out, workers=1)
    assert again.computed == [0] and again.reused == [1, 2, 3, 4]
    assert_same_columns(fresh.columns, again.columns)
    assert notices(caplog) == [f"{store.chunk_path(0)}: chunk 0 (poses 0 to 19): its content differs from what "
                               "was stored (SHA-256 not the manifest's); computing it again"]


def test_a_store_without_manifest_is_never_used_for_a_changed_robot(tmp_path, caplog):
    """Manifest deleted and the robot file edited (40 -> 200 kg): the chunks of the 40 kg robot are
    not used; the result is the fresh one of the 200 kg robot.
    """
    robot = planar_file(tmp_path, 40.0)
    light = run_sweep(plan_sweep(robot, SETTINGS), tmp_path / "out", workers=1)
    store = ChunkStore(tmp_path / "out" / "sweep")
    store.manifest_path.unlink()
    robot = planar_file(tmp_path, 200.0)
    plan = plan_sweep(robot, SETTINGS)
    again = run_sweep(plan, tmp_path / "out", workers=1)
    assert again.reused == [] and again.computed == list(range(plan.chunks))
    fresh = run_sweep(plan, tmp_path / "fresh", workers=1)
    assert_same_columns(fresh.columns, again.columns)
    assert light.columns["feasible"].mean() == 1.0 and again.columns["feasible"].mean() == pytest.approx(68 / 81)
    assert notices(caplog) == [f"{store.folder}: 5 chunk file(s) but no manifest, so nothing says what they hold: "
                               "not used (deleted); computing every chunk"]
    assert store.read_manifest()["robot_sha256"] == hashlib.sha256(robot.read_bytes()).hexdigest()


def test_values_edited_inside_a_valid_chunk_file_are_detected(heavy, tmp_path, caplog):
    plan, fresh, folder = heavy
    out, store = copy_of(folder, tmp_path)
    data = raw_chunk(store, 2)
    data["feasible"][:] = True
    data["margin"][:] = 1e3
    np.savez(store.chunk_path(2), **data)  # a valid archive with every key: only its hash tells
    again = run_sweep(plan, out, workers=1)
    assert again.computed == [2]
    assert_same_columns(fresh.columns, again.columns)
    assert notices(caplog) == [f"{store.chunk_path(2)}: chunk 2 (poses 40 to 59): its content differs from what "
                               "was stored (SHA-256 not the manifest's); computing it again"]


def _set(key, value):
    def change(data):
        data[key] = value(data) if callable(value) else value
    return change


def _drop(key):
    def change(data):
        del data[key]
    return change


def _edit(key, index, value):
    def change(data):
        data[key][index] = value
    return change


def _object_margin(data):
    data["margin"] = data["margin"].astype(object)


#: (what is wrong, how to make it so in chunk 2's file (poses 40 to 59), the notice's reason)
BAD_CONTENTS = [
    ("a column missing", _drop("margin"), "no column margin"),
    ("a column more", _set("flavour", np.zeros(20)), "unexpected column flavour"),
    ("a dtype", _set("feasible", lambda d: d["feasible"].astype(float)),
     "column feasible has dtype float64, expected bool"),
    ("a shape", _set("margin", lambda d: d["margin"][:-1]), r"column margin has shape \(19,\), expected \(20,\)"),
    ("NaN in a position", _edit("x", 3, np.nan), "column x holds NaN or infinity"),
    ("an unknown status", _set("status_heavy", lambda d: np.where(np.arange(20) == 0, "bogus", d["status_heavy"])),
     "column status_heavy holds an unknown status 'bogus'"),
    ("other pose ids", _set("pose", lambda d: d["pose"] + 1), "column pose is not the poses 40 to 59"),
    ("other positions", _set("x", lambda d: d["x"] + 0.1), "its positions or orientations are not the plan's poses"),
    ("another pose range", _set("__first__", np.int64(20)), "holds the poses 20 to 59, not 40 to 59"),
    ("another sweep's fingerprint", _set("__fingerprint__", np.str_("0" * 64)),
     r"belongs to another sweep \(fingerprint 000000000000"),
    ("no pose range", _drop("__stop__"), r"does not say __stop__ \(stored by an earlier version\)"),
    ("negative times", _set("__seconds__", np.float64(-1.0)), "its times are not times"),
    ("an object array", _object_margin, "cannot be read as a chunk file"),
]


@pytest.mark.parametrize("change, reason", [c[1:] for c in BAD_CONTENTS], ids=[c[0] for c in BAD_CONTENTS])
def test_a_chunk_with_bad_contents_is_computed_again(heavy, tmp_path, caplog, change, reason):
    """A valid archive, its hash recorded in the manifest, but not the plan's chunk 2."""
    plan, fresh, folder = heavy
    out, store = copy_of(folder, tmp_path)
    data = raw_chunk(store, 2)
    change(data)
    _savez(store.chunk_path(2), data)
    record_hash(store, 2)
    again = run_sweep(plan, out, workers=1)
    assert again.computed == [2] and again.reused == [0, 1, 3, 4]
    assert_same_columns(fresh.columns, again.columns)
    [notice] = notices(caplog)
    assert notice.startswith(f"{store.chunk_path(2)}: chunk 2 (poses 40 to 59): ")
    assert notice.endswith("; computing it again") and "\n" not in notice
    assert len(notice) < 300
    assert re.search(reason, notice)


def _savez(path: Path, data: dict) -> None:
    """``np.savez`` of ``data``; object arrays pickled."""
    buffer = io.BytesIO()
    np.savez(buffer, **data)
    path.write_bytes(buffer.getvalue())


def test_the_other_chunk_with_its_hash_recorded_is_still_caught(heavy, tmp_path, caplog):
    """Chunk 1 copied over chunk 3 and the manifest made to agree: the pose range it carries tells."""
    plan, fresh, folder = heavy
    out, store = copy_of(folder, tmp_path)
    shutil.copyfile(store.chunk_path(1), store.chunk_path(3))
    record_hash(store, 3)
    again = run_sweep(plan, out, workers=1)
    assert again.computed == [3]
    assert_same_columns(fresh.columns, again.columns)
    assert notices(caplog) == [f"{store.chunk_path(3)}: chunk 3 (poses 60 to 79): holds the poses 20 to 39, "
                               "not 60 to 79; computing it again"]


def test_a_chunk_file_the_manifest_does_not_record_is_computed_again(heavy, tmp_path, caplog):
    """As after a kill between storing a chunk and updating the manifest, or malformed entries."""
    plan, fresh, folder = heavy
    out, store = copy_of(folder, tmp_path)
    manifest = store.read_manifest()
    del manifest["chunk_sha256"]["1"]
    manifest["chunk_sha256"]["4"] = "not a hash"
    manifest["chunk_sha256"]["x"] = manifest["chunk_sha256"]["0"]
    store.write_manifest(manifest)
    again = run_sweep(plan, out, workers=1)
    assert again.computed == [1, 4]
    assert_same_columns(fresh.columns, again.columns)
    assert [n.split(": ", 2)[2] for n in notices(caplog)] == [
        "not recorded in the manifest (stored after the manifest's last update, or put there); computing it again"] * 2
    stored = store.read_manifest()["chunk_sha256"]
    assert sorted(stored, key=int) == ["0", "1", "2", "3", "4"]


def test_a_bad_chunk_gives_one_notice_and_no_traceback_on_the_command_line(tmp_path):
    robot = planar_file(tmp_path, 200.0)
    out = tmp_path / "out"
    args = [sys.executable, "-m", "wrenchset", "report", str(robot), "--out", str(out), "--resolution", "9",
            "--chunk-size", "20", "--elastic-samples", "4", "--workers", "1", "--no-interactive"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    first = subprocess.run(args, capture_output=True, text=True, env=env, timeout=300)
    assert first.returncode == 0, first.stderr
    feasibility = json.loads((out / "summary.json").read_text())["feasibility"]
    store = ChunkStore(out / "sweep")
    data = raw_chunk(store, 2)
    del data["margin"]
    _savez(store.chunk_path(2), data)
    record_hash(store, 2)
    second = subprocess.run(args, capture_output=True, text=True, env=env, timeout=300)
    assert second.returncode == 0, second.stderr
    assert "Traceback" not in second.stderr
    lines = [line for line in second.stderr.splitlines() if "chunk-000002.npz" in line]
    assert len(lines) == 1 and lines[0].endswith("chunk 2 (poses 40 to 59): no column margin; computing it again")
    assert "reused 4 stored chunks, computed 1" in second.stderr
    assert json.loads((out / "summary.json").read_text())["feasibility"] == feasibility


# --------------------------------------------------------------------------- the store's other rules
def test_a_sweep_of_another_version_of_the_evaluation_is_computed_again(heavy, tmp_path, caplog, monkeypatch):
    plan, fresh, folder = heavy
    out, store = copy_of(folder, tmp_path)
    monkeypatch.setattr(settings_module, "code_version", lambda: f"{__version__}+0123456789abcdef")
    monkeypatch.setattr(run_module, "code_version", settings_module.code_version)
    newer = plan_sweep(plan.robot.source, SETTINGS)
    assert newer.fingerprint != plan.fingerprint
    again = run_sweep(newer, out, workers=1)
    assert again.reused == [] and again.computed == list(range(plan.chunks))
    assert_same_columns(fresh.columns, again.columns)
    assert notices(caplog) == [f"{store.folder}: the 5 stored chunk(s) were computed by another version of the "
                               f"evaluation ({code_version()}; this is {__version__}+0123456789abcdef): not used "
                               "(deleted); computing every chunk"]
    assert store.read_manifest()["code_version"] == f"{__version__}+0123456789abcdef"


def test_a_manifest_of_an_earlier_version_is_not_trusted(heavy, tmp_path, caplog):
    """Format 1 had no content hashes, code version or robot hash."""
    plan, fresh, folder = heavy
    out, store = copy_of(folder, tmp_path)
    manifest = store.read_manifest()
    old = {k: manifest[k] for k in ("robot_file", "robot_name", "settings", "poses", "chunks", "wrenchset")}
    store.write_manifest({**old, "fingerprint": "a" * 64})
    again = run_sweep(plan, out, workers=1)
    assert again.computed == list(range(plan.chunks))
    assert_same_columns(fresh.columns, again.columns)
    assert notices(caplog) == [f"{store.folder}: the 5 stored chunk(s) were computed by another version of the "
                               f"evaluation (wrenchset {__version__}; this is {code_version()}): not used (deleted); "
                               "computing every chunk"]


def test_the_code_version_hashes_the_evaluation_sources():
    package = ROOT / "wrenchset"
    sources = evaluation_sources()
    names = {p.relative_to(package).as_posix() for p in sources}
    assert {"sweep/evaluate.py", "aws/margin_kernel.py", "distribution/native_kernel.py", "robot.py"} <= names
    assert not any(n.startswith(("cli/", "report/")) for n in names)
    assert sources == sorted(sources)
    assert code_version() == f"{__version__}+{source_digest(sources)[:16]}"
    assert fingerprint("robot: 1", SETTINGS) != fingerprint("robot: 2", SETTINGS)


def test_a_manifest_that_is_not_an_object_or_has_bad_settings_is_an_error(tmp_path):
    store = ChunkStore(tmp_path / "sweep")
    store.folder.mkdir()
    store.manifest_path.write_text("[1, 2]")
    with pytest.raises(SweepError, match=r"manifest.json: the sweep manifest is a JSON list, not an object; "
                                         r"delete .*sweep to start the sweep again"):
        run_sweep(plan_sweep(PLANAR, SETTINGS), tmp_path, workers=1)
    store.manifest_path.write_text(json.dumps({"settings": {"resolution": 9, "colour": "red"}}))
    with pytest.raises(SweepError, match=r"manifest.json: sweep settings: unknown key\(s\) colour; expected "
                                         r"resolution, orientations, chunk_size, elastic_samples; delete"):
        stored_settings(tmp_path)
    store.manifest_path.write_text(json.dumps({"settings": None}))
    with pytest.raises(SweepError, match="sweep settings: expected a mapping of resolution, .* got NoneType"):
        stored_settings(tmp_path)


def test_the_columns_are_those_of_the_check(heavy):
    plan, fresh, _ = heavy
    assert list(fresh.columns) == list(column_kinds(plan.robot.m))
    poses = lattice_poses(plan.lattice, plan.orientations, 3, 9)
    cols = evaluate_poses(plan.robot, poses, np.arange(3, 9), plan.total, 0)
    assert list(cols) == list(column_kinds(4)) and check_columns(cols, 4, 3, 9) is None
    assert check_columns(cols, 6, 3, 9) == "no column tension_light_5, tension_light_6, length_light_5 ..."


# --------------------------------------------------------------------------- the gather's guard
def test_the_gather_refuses_a_repeated_or_missing_pose_id(heavy, tmp_path, monkeypatch):
    """Should the per-chunk checks let chunk 1's poses through as chunk 0, the gather stops."""
    plan, _, folder = heavy
    out, store = copy_of(folder, tmp_path)
    real = run_module._verified_chunk

    def lenient(store, plan, chunk, hashes):
        return real(store, plan, 1 if chunk == 0 else chunk, hashes)

    monkeypatch.setattr(run_module, "_verified_chunk", lenient)
    for gather in (True, False):
        with pytest.raises(SweepError, match=r"the gathered table is not the sweep's 81 poses once each: pose "
                                             r"ids 20 missing \(0, 1, 2, 3, 4, \.\.\.\); 20 repeated \(20, 21, "
                                             r"22, 23, 24, \.\.\.\)\. This is a bug of wrenchset; delete .*sweep "
                                             "and run again"):
            run_sweep(plan, out, workers=1, gather=gather)


def test_the_pose_id_guard_names_ids_outside_the_sweep():
    store = ChunkStore("/nowhere/sweep")
    run_module._check_pose_ids(np.array([2, 0, 1]), 3, store)
    with pytest.raises(SweepError, match=r"pose ids 1 missing \(2\); 1 outside 0 to 2 \(7\)\."):
        run_module._check_pose_ids(np.array([0, 1, 7]), 3, store)


def test_a_chunk_changed_while_the_sweep_ran_is_an_error(heavy, tmp_path, monkeypatch):
    plan, _, folder = heavy
    out, store = copy_of(folder, tmp_path)
    real = run_module._gather

    def tamper_then_gather(store, plan, hashes, load):
        store.chunk_path(4).write_bytes(store.chunk_path(3).read_bytes())
        return real(store, plan, hashes, load)

    monkeypatch.setattr(run_module, "_gather", tamper_then_gather)
    with pytest.raises(SweepError, match=r"chunk-000004.npz: chunk 4 changed: its content differs from what was "
                                         r"stored .* after this run checked or stored it .*run the same command "
                                         "again to compute it anew"):
        run_sweep(plan, out, workers=1)


# --------------------------------------------------------------------------- Dask
def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_an_unreachable_dask_scheduler_is_one_line_before_any_work(tmp_path):
    pytest.importorskip("distributed")
    address = f"tcp://127.0.0.1:{_closed_port()}"
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(ROOT), "DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT": "2s"}
    proc = subprocess.run([sys.executable, "-m", "wrenchset", "report", str(PLANAR), "--out", str(out),
                           "--resolution", "5", "--dask", address], capture_output=True, text=True, env=env,
                          timeout=120)
    assert proc.returncode == 2
    errors = [line for line in proc.stderr.splitlines() if not line.startswith("planar-4x3: 25 poses")]
    assert len(errors) == 1, proc.stderr
    assert errors[0].startswith(f"wrenchset: error: cannot reach a Dask scheduler at '{address}': Timed out "
                                f"trying to connect to {address} after 2 s")
    assert errors[0].endswith("Check the address (tcp://HOST:PORT) and that the scheduler runs there, or use "
                              "'local' to start a cluster on this machine")
    assert not (out / "sweep").exists() or list((out / "sweep").iterdir()) == []  # no manifest, no chunk


def test_a_bad_dask_address_is_named(tmp_path):
    pytest.importorskip("distributed")
    with pytest.raises(SweepError, match=r"cannot reach a Dask scheduler at 'tcp://127.0.0.1': missing port "
                                         r"number in address '127.0.0.1'\. Check the address"):
        run_sweep(plan_sweep(PLANAR, SETTINGS), tmp_path, dask="tcp://127.0.0.1")
    assert not (tmp_path / "sweep").exists()


# --------------------------------------------------------------------------- signals and workers
def _descendants(pid: int) -> list[int]:
    """Process ids of every descendant of ``pid`` (psutil when installed, else /proc)."""
    try:
        import psutil
    except ImportError:  # pragma: no cover - psutil is a test dependency
        parents = {}
        for stat in Path("/proc").glob("[0-9]*/stat"):
            try:
                fields = stat.read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            parents.setdefault(int(fields[1]), []).append(int(stat.parent.name))
        found, todo = [], [pid]
        while todo:
            kids = parents.get(todo.pop(), [])
            found += kids
            todo += kids
        return found
    try:
        return [p.pid for p in psutil.Process(pid).children(recursive=True)]
    except psutil.NoSuchProcess:
        return []


def _alive(pids: list[int]) -> list[int]:
    """Those of ``pids`` that still run (a zombie does not)."""
    alive = []
    for pid in pids:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state not in ("Z", "X"):
            alive.append(pid)
    return alive


#: the planar robot, 35,301 poses in 354 chunks: a sweep long enough to be stopped in the middle
LONG = [PLANAR, "--resolution", "41", "--orientations", "pitch=-10:10:21", "--chunk-size", "100",
        "--elastic-samples", "0"]
def _start_report(tmp_path: Path, sweep: list, stored: int) -> tuple[subprocess.Popen, Path, list[int]]:
    """``wrenchset report`` of ``sweep`` on two workers, once it stored ``stored`` chunks; with the
    ids of its child processes (the workers and multiprocessing's resource tracker) at that moment.
    """
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-m", "wrenchset", "report", *map(str, sweep), "--out", str(out),
                             "--workers", "2", "--no-interactive"], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    children: list[int] = []
    while len(list((out / "sweep").glob("chunk-*.npz"))) < stored or len(children) < 3:
        assert proc.poll() is None, f"the report ended before it could be stopped: {proc.communicate()[1]}"
        assert time.monotonic() < deadline, "the sweep did not start in 120 s"
        children = _descendants(proc.pid)
        time.sleep(0.01)
    return proc, out, children


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_sigterm_stops_the_report_as_sigint_does(tmp_path, signum):
    """Exit status 130, the finished chunks stored (and reused by the same sweep), no worker left."""
    proc, out, children = _start_report(tmp_path, LONG, 2)
    os.kill(proc.pid, signum)
    try:
        _, stderr = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr
    assert stderr.rstrip().endswith(f"wrenchset: interrupted; the finished chunks are stored in {out / 'sweep'}: "
                                    "run the same command again to resume")
    deadline = time.monotonic() + 10  # the workers have ended; multiprocessing's resource tracker follows
    while _alive(children) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert _alive(children) == []
    plan = plan_sweep(PLANAR, SweepSettings(resolution=41, orientations="pitch=-10:10:21", chunk_size=100,
                                            elastic_samples=0))
    store = ChunkStore(out / "sweep")
    stored = sorted(int(p.name[6:12]) for p in store.chunk_files())
    hashes = run_module._claim(store, plan)
    assert 2 <= len(stored) < plan.chunks
    assert run_module._reusable(store, plan, hashes) == stored


#: a sweep whose chunks each hold a worker for a minute: the robot sent with a chunk has an entry
#: whose unpickling sleeps
SLOW_SWEEP = f"""
import dataclasses, sys, time
from wrenchset.sweep import SweepSettings, plan_sweep, run_sweep

class Slow:
    def __reduce__(self):
        return time.sleep, (60,)

plan = plan_sweep({str(PLANAR)!r}, SweepSettings(resolution=9, chunk_size=10, elastic_samples=0))
plan = dataclasses.replace(plan, robot=plan.robot.with_changes(raw={{"slow": Slow()}}))
run_sweep(plan, sys.argv[1], workers=2)
"""


def test_the_workers_exit_soon_after_a_sigkill_of_the_sweep(tmp_path):
    """Killed while its two workers are in chunks that hold them a minute: they end within 10 s."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    log = tmp_path / "stderr.txt"  # a file: a pipe would be held open by the workers
    with log.open("w") as stderr:
        proc = subprocess.Popen([sys.executable, "-c", SLOW_SWEEP, str(tmp_path / "out")], env=env, stderr=stderr)
    deadline = time.monotonic() + 120
    children: list[int] = []
    while len(children) < 3:  # two workers and multiprocessing's resource tracker
        assert proc.poll() is None, log.read_text()
        assert time.monotonic() < deadline, "no workers in 120 s"
        children = _descendants(proc.pid)
        time.sleep(0.01)
    time.sleep(5)  # the workers have started and are in their first chunk
    assert proc.poll() is None and len(_alive(children)) == 3
    os.kill(proc.pid, signal.SIGKILL)
    assert proc.wait(timeout=60) == -signal.SIGKILL
    t0 = time.monotonic()
    while _alive(children) and time.monotonic() - t0 < 10:
        time.sleep(0.05)
    assert _alive(children) == [], f"still running {time.monotonic() - t0:.1f} s after the kill"
