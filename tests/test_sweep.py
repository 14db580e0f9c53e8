"""Workspace sweeps: the per-pose values, chunking, the atomic store, resumption."""

from __future__ import annotations

import dataclasses
import hashlib
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import wrenchset as ws
from conftest import ROOT
from wrenchset.exceptions import PoseError, SweepError
from wrenchset.sweep import ChunkStore, SweepSettings, evaluate_poses, plan_sweep, run_sweep, sample_mask
from wrenchset.sweep import evaluate as evaluate_module
from wrenchset.sweep.store import BadChunk
from wrenchset.workspace import lattice_poses, parse_orientations, region_grid, region_lattice

CONFIG = ROOT / "configs" / "robocrane_6x6.yaml"
SMALL = SweepSettings(resolution=7, orientations="0,0,0;0,0,10", chunk_size=97, elastic_samples=12)


def assert_same_columns(a: dict, b: dict) -> None:
    assert list(a) == list(b)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep")
    return run_sweep(plan_sweep(CONFIG, SMALL), out, workers=1), out


# --------------------------------------------------------------------------- poses of a sweep
def test_lattice_matches_region_grid_and_pose_order(robocrane):
    lattice = region_lattice(robocrane, 9)
    np.testing.assert_array_equal(lattice.points, region_grid(robocrane, 9))
    np.testing.assert_array_equal(lattice.points, np.stack(
        [lattice.axes[k][lattice.index[:, k]] for k in range(3)], axis=1))
    orient = parse_orientations("0,0,0;5,0,0;0,0,-5")
    poses = lattice_poses(lattice, orient, 4, 11)
    q = np.arange(4, 11)
    np.testing.assert_array_equal(poses.position, lattice.points[q // 3])
    np.testing.assert_array_equal(poses.rpy, orient[q % 3])
    assert lattice.cell_volume == pytest.approx(np.prod(lattice.spacing))


def test_orientation_specs():
    np.testing.assert_allclose(parse_orientations("10,0,-5; 0,20,0"), np.radians([[10, 0, -5], [0, 20, 0]]))
    grid = parse_orientations("roll=-10:10:3,yaw=45")
    np.testing.assert_allclose(np.degrees(grid), [[-10, 0, 45], [0, 0, 45], [10, 0, 45]])
    np.testing.assert_array_equal(parse_orientations(None), np.zeros((1, 3)))
    for bad in ("1,2", "tilt=0:1:2", "roll=0:1", "a,b,c"):
        with pytest.raises(PoseError, match="orientations: cannot read"):
            parse_orientations(bad)


def test_bad_settings_are_refused():
    with pytest.raises(PoseError, match="resolution"):
        SweepSettings(resolution=1)
    with pytest.raises(PoseError, match="chunk_size"):
        SweepSettings(chunk_size=0)
    with pytest.raises(PoseError, match="orientations"):
        SweepSettings(orientations="roll=1:2")


def test_elastic_sample_does_not_depend_on_chunking():
    total, samples = 1000, 30
    whole = sample_mask(np.arange(total), total, samples)
    parts = np.concatenate([sample_mask(np.arange(a, min(a + 77, total)), total, samples)
                            for a in range(0, total, 77)])
    np.testing.assert_array_equal(whole, parts)
    assert 0.8 * samples <= whole.sum() <= samples


# --------------------------------------------------------------------------- per-pose values
def test_values_agree_with_the_square_statics(robocrane):
    """For m = n the min-norm distribution is the unique solution of Eq 26."""
    lattice = region_lattice(robocrane, 5)
    poses = lattice_poses(lattice, np.zeros((1, 3)))
    cols = evaluate_poses(robocrane, poses, np.arange(len(poses)), len(poses), 0)
    for tag, payload in (("light", robocrane.payload_min), ("heavy", robocrane.payload_max)):
        ref = ws.solve_statics(robocrane, poses, payload=payload)
        tension = np.stack([cols[f"tension_{tag}_{i + 1}"] for i in range(robocrane.m)], axis=1)
        length = np.stack([cols[f"length_{tag}_{i + 1}"] for i in range(robocrane.m)], axis=1)
        np.testing.assert_allclose(tension, ref.cables.tension_max, rtol=1e-9)
        np.testing.assert_allclose(length, ref.cables.length, rtol=1e-9)
        np.testing.assert_allclose(cols[f"tension_peak_{tag}"], ref.cables.tension_max.max(axis=1), rtol=1e-9)
    light = ws.solve_statics(robocrane, poses, payload=robocrane.payload_min)
    heavy = ws.solve_statics(robocrane, poses, payload=robocrane.payload_max)
    ratio = np.minimum(light.cables.validity_ratio.min(1), heavy.cables.validity_ratio.min(1))
    np.testing.assert_allclose(cols["validity_min"], ratio, rtol=1e-9)
    assert np.all(cols["elastic_sampled"] == False)  # noqa: E712
    assert np.all(np.isnan(cols["elastic_tension_error"]))


def test_margin_sign_is_the_verdict(small_run):
    result, _ = small_run
    c = result.columns
    known = np.isfinite(c["margin"])
    assert np.array_equal(c["feasible"][known], c["margin"][known] >= 0)
    np.testing.assert_array_equal(c["models_disagree"], c["feasible"] != c["feasible_massless"])


def test_elastic_errors_are_small_where_the_parabolic_model_holds(small_run):
    """Table I robot: below about 0.1 % at the full payload (Section VI)."""
    c = small_run[0].columns
    sampled = c["elastic_sampled"]
    assert 5 <= sampled.sum() <= 12
    err = c["elastic_tension_error"][sampled]
    assert np.all(np.isfinite(err)) and np.all(err < 2e-3)
    assert np.all(c["elastic_length_error"][sampled] < 2e-3)
    assert np.all(np.isnan(c["elastic_tension_error"][~sampled]))


def test_a_failing_pose_gets_a_status_and_the_rest_is_computed(robocrane, monkeypatch):
    inside = [[0.0, 0.0, 1.0], [1.0, 0.5, 3.0]]
    above_anchors = [0.0, 0.0, 9.5]  # every cable would have to push
    poses = ws.as_poses(inside + [above_anchors])
    cols = evaluate_poses(robocrane, poses, np.arange(3), 3, 0)
    assert list(cols["status_heavy"][:2]) == ["optimal", "optimal"]
    assert list(cols["status_heavy"][2:]) == ["infeasible"]
    assert not cols["feasible"][2] and cols["margin"][2] < 0
    assert np.isnan(cols["tension_peak_heavy"][2])

    real = evaluate_module._capacity

    def capacity_failing_above(robot, sub):
        if np.any(sub.position[:, 2] > 9):
            raise RuntimeError("solver crashed")
        return real(robot, sub)

    monkeypatch.setattr(evaluate_module, "_capacity", capacity_failing_above)
    cols2 = evaluate_poses(robocrane, poses, np.arange(3), 3, 0)
    np.testing.assert_array_equal(cols2["feasible"][:2], cols["feasible"][:2])
    assert not cols2["feasible"][2] and np.isnan(cols2["margin"][2])


# --------------------------------------------------------------------------- chunks and the store
def test_results_do_not_depend_on_chunking(small_run, tmp_path):
    result, _ = small_run
    assert result.plan.chunks == -(-result.plan.total // 97) and result.computed == list(range(result.plan.chunks))
    other = run_sweep(plan_sweep(CONFIG, SweepSettings(resolution=7, orientations="0,0,0;0,0,10",
                                                       chunk_size=5000, elastic_samples=12)), tmp_path / "one")
    assert other.plan.chunks == 1
    assert_same_columns(result.columns, other.columns)
    np.testing.assert_array_equal(result.columns["pose"], np.arange(result.plan.total))


def test_store_is_atomic_and_reads_back_only_the_chunk_asked_for(tmp_path):
    store = ChunkStore(tmp_path / "sweep")
    store.folder.mkdir()
    cols = {"pose": np.arange(5, 8), "x": np.array([0.5, np.nan, 2.0]), "status": np.array(["ok", "slack", "ok"])}
    fp = "f" * 64
    digest = store.write_chunk(0, cols, 1.25, fingerprint=fp, first=5)
    assert sorted(p.name for p in store.folder.iterdir()) == ["chunk-000000.npz"]
    assert digest == hashlib.sha256(store.chunk_path(0).read_bytes()).hexdigest()
    back = store.read_chunk(0, sha256=digest, fingerprint=fp, first=5, stop=8)
    assert_same_columns(cols, back.columns)
    assert (back.seconds, back.compile_seconds) == (1.25, 0.0)
    digest = store.write_chunk(0, cols, 1.25, 0.5, fingerprint=fp, first=5)
    back = store.read_chunk(0, sha256=digest, fingerprint=fp, first=5, stop=8)
    assert (back.seconds, back.compile_seconds) == (1.25, 0.5)
    for kwargs, message in (({"sha256": None}, "not recorded in the manifest"),
                            ({"sha256": "0" * 64}, "content differs from what was stored"),
                            ({"fingerprint": "e" * 64}, r"belongs to another sweep \(fingerprint ffffffffffff"),
                            ({"first": 0, "stop": 3}, "holds the poses 5 to 7, not 0 to 2")):
        asked = {"sha256": digest, "fingerprint": fp, "first": 5, "stop": 8, **kwargs}
        with pytest.raises(BadChunk, match=message):
            store.read_chunk(0, **asked)
    with pytest.raises(FileNotFoundError):
        store.read_chunk(1, sha256=digest, fingerprint=fp, first=5, stop=8)
    seen = []  # the hash is handed over (for the manifest) before the file is there
    store.write_chunk(2, cols, 1.0, fingerprint=fp, first=5,
                      record=lambda h: seen.append((h, store.chunk_path(2).exists())))
    assert seen == [(hashlib.sha256(store.chunk_path(2).read_bytes()).hexdigest(), False)]
    store.chunk_path(2).unlink()
    torn = store.chunk_path(0).read_bytes()[:100]
    store.chunk_path(1).write_bytes(torn)
    with pytest.raises(BadChunk, match="cannot be read as a chunk file"):
        store.read_chunk(1, sha256=hashlib.sha256(torn).hexdigest(), fingerprint=fp, first=5, stop=8)
    store.chunk_path(2).mkdir()
    with pytest.raises(BadChunk, match="cannot be read \\(Is a directory\\)"):
        store.read_chunk(2, sha256=digest, fingerprint=fp, first=5, stop=8)
    store.chunk_path(2).rmdir()
    assert [p.name for p in store.chunk_files()] == ["chunk-000000.npz", "chunk-000001.npz"]
    (store.folder / "notes.txt").write_text("kept")
    assert store.discard_chunks() == 2 and [p.name for p in store.folder.iterdir()] == ["notes.txt"]


def test_a_chunk_of_an_earlier_version_is_not_read(tmp_path):
    """Chunks stored before they described themselves carry no fingerprint or pose range."""
    store = ChunkStore(tmp_path / "sweep")
    store.folder.mkdir()
    np.savez(store.chunk_path(0), __seconds__=np.float64(2.0), pose=np.arange(3))
    digest = hashlib.sha256(store.chunk_path(0).read_bytes()).hexdigest()
    with pytest.raises(BadChunk, match="does not say __compile_seconds__, __fingerprint__, __first__, __stop__ "
                                       r"\(stored by an earlier version\)"):
        store.read_chunk(0, sha256=digest, fingerprint="f" * 64, first=0, stop=3)


def test_a_chunk_task_returns_its_compile_time(small_run):
    """What a worker sends back: the columns, the chunk's time and the compilation within it."""
    from wrenchset.sweep.run import _chunk_args, _evaluate_chunk

    result, _ = small_run
    chunk, cols, seconds, compiled = _evaluate_chunk(*_chunk_args(result.plan, 1))
    assert chunk == 1 and len(cols["pose"]) == 97
    assert np.isfinite(seconds) and 0 <= compiled <= seconds
    assert 0 <= result.compile_seconds <= result.compute_seconds
    assert result.evaluation_seconds == pytest.approx(result.compute_seconds - result.compile_seconds)


def test_resume_recomputes_only_missing_chunks(small_run, tmp_path):
    first, _ = small_run
    out = tmp_path / "resume"
    plan = plan_sweep(CONFIG, SMALL)
    run_sweep(plan, out, workers=1)
    store = ChunkStore(out / "sweep")
    store.chunk_path(2).unlink()
    store.chunk_path(4).write_bytes(b"torn")
    stamps = {c: store.chunk_path(c).stat().st_mtime_ns for c in (0, 1, 3)}
    seen = []
    again = run_sweep(plan, out, workers=1, progress=lambda done, total: seen.append((done, total)))
    assert again.computed == [2, 4]
    assert set(again.reused) == set(range(plan.chunks)) - {2, 4}
    assert {c: store.chunk_path(c).stat().st_mtime_ns for c in stamps} == stamps
    assert_same_columns(first.columns, again.columns)
    missing = sum(stop - start for start, stop in map(plan.chunk_range, (2, 4)))
    assert seen[0] == (plan.total - missing, plan.total) and seen[-1] == (plan.total, plan.total)


def _exit_once(marker: str) -> str:
    """Unpickled in a worker: the first time anywhere, kill that worker."""
    try:
        os.close(os.open(marker, os.O_CREAT | os.O_EXCL))
    except FileExistsError:
        return marker
    os._exit(3)


class _CrashOnce:
    def __init__(self, marker: str):
        self.marker = marker

    def __reduce__(self):
        return _exit_once, (self.marker,)


def test_a_crashed_worker_is_replaced_and_its_chunk_run_again(small_run, tmp_path, caplog):
    """Two local worker processes, one of which dies on its first chunk: the
    pool is replaced, and the result is the in-process one.
    """
    first, _ = small_run
    plan = plan_sweep(CONFIG, SMALL)
    fragile = plan.robot.with_changes(raw={"crash": _CrashOnce(str(tmp_path / "crashed"))})
    plan = dataclasses.replace(plan, robot=fragile)
    again = run_sweep(plan, tmp_path / "out", workers=2)
    assert (tmp_path / "crashed").exists()
    assert any("a worker process died" in r.getMessage() for r in caplog.records)
    assert again.computed == list(range(plan.chunks))
    assert_same_columns(first.columns, again.columns)
    # the workers' compilation comes back with their chunks
    assert 0 <= again.compile_seconds <= again.compute_seconds


def test_another_sweep_in_the_same_folder_is_refused(small_run, tmp_path):
    _, out = small_run
    with pytest.raises(SweepError, match=r"resolution 7 \(asked: 8\).*another output folder"):
        run_sweep(plan_sweep(CONFIG, SweepSettings(resolution=8, orientations="0,0,0;0,0,10", chunk_size=97,
                                                   elastic_samples=12)), out)
    changed = tmp_path / "robocrane_6x6.yaml"
    changed.write_text(CONFIG.read_text().replace("mass: 50.0", "mass: 60.0"))
    with pytest.raises(SweepError, match="robot file"):
        run_sweep(plan_sweep(changed, SMALL), out)


def test_sigkill_mid_run_then_resume(tmp_path):
    """A run killed with SIGKILL keeps its finished chunks; the same sweep resumes
    them without recomputing and ends with the uninterrupted result.
    """
    settings = SweepSettings(resolution=15, chunk_size=100, elastic_samples=20)
    out = tmp_path / "killed"
    script = ("from wrenchset.sweep import SweepSettings, plan_sweep, run_sweep\n"
              f"s = SweepSettings(**{settings.to_dict()!r})\n"
              f"run_sweep(plan_sweep({str(CONFIG)!r}, s), {str(out)!r}, workers=1)\n")
    proc = subprocess.Popen([sys.executable, "-c", script], cwd=tmp_path)
    chunks = out / "sweep"
    deadline = time.monotonic() + 60
    try:
        while len(list(chunks.glob("chunk-*.npz"))) < 3:
            assert proc.poll() is None, "the sweep ended before it could be killed"
            assert time.monotonic() < deadline
            time.sleep(0.005)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    plan = plan_sweep(CONFIG, settings)
    stored = {p.name: p.stat().st_mtime_ns for p in chunks.glob("chunk-*.npz")}
    assert 3 <= len(stored) < plan.chunks
    resumed = run_sweep(plan, out, workers=1)
    assert len(resumed.reused) == len(stored) and len(resumed.computed) == plan.chunks - len(stored)
    assert {n: (chunks / n).stat().st_mtime_ns for n in stored} == stored
    fresh = run_sweep(plan, tmp_path / "fresh", workers=1)
    assert_same_columns(fresh.columns, resumed.columns)
