"""Work split between threads (wrenchset.parallel)."""

from __future__ import annotations

import time

import numba
import numpy as np
import pytest

from wrenchset.parallel import SERIAL_BATCH, chunk_size, run_chunks


@pytest.mark.parametrize("total, chunk", [(5000, 333), (5000, 5000), (SERIAL_BATCH - 1, 10), (0, 10)])
def test_every_item_is_done_once(total, chunk):
    seen = np.zeros(total, dtype=int)

    def task(first, last):
        seen[first:last] += 1

    run_chunks(task, total, chunk)
    assert (seen == 1).all()


def test_an_error_in_a_chunk_is_raised():
    def task(first, last):
        if first >= 2000:
            raise ValueError(f"chunk at {first}")

    with pytest.raises(ValueError, match="chunk at"):
        run_chunks(task, 5000, 1000)


def test_chunks_not_started_are_dropped_after_an_error():
    started = []

    def task(first, last):
        started.append(first)
        time.sleep(0.002)
        if first == 0:
            raise ValueError("first chunk")

    with pytest.raises(ValueError, match="first chunk"):
        run_chunks(task, 200 * SERIAL_BATCH, SERIAL_BATCH)
    assert len(started) < 100


@pytest.mark.parametrize("chunk", [0, -3])
def test_chunk_must_be_positive(chunk):
    with pytest.raises(ValueError, match="chunk: expected a whole number"):
        run_chunks(lambda first, last: None, 10, chunk)


def test_chunk_size_gives_each_thread_several_chunks():
    threads = numba.get_num_threads()
    assert chunk_size(10**6) == min(16384, -(-10**6 // (8 * threads)))
    assert chunk_size(100) == 256 and chunk_size(10**9) == 16384


ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]


class _NoThreads:
    """Stands in for the thread pool: a batch that should run on the calling thread never makes one."""

    def __init__(self, *args, **kwargs):
        raise AssertionError("a small batch started threads")


def _batch_calls(robot, poses):
    import wrenchset as ws
    from wrenchset.aws import capacity_margin

    return {
        "geometry": ws.chord_geometry(robot, poses).length,
        "bounds": ws.tension_bounds(robot, poses).t_hi,
        "margin": capacity_margin(robot, poses).margin,
        "distribution": ws.distribute(robot, poses).tau_x,
    }


def test_one_pose_runs_on_the_calling_thread(monkeypatch, suspended):
    import wrenchset as ws
    from wrenchset import parallel

    monkeypatch.setattr(parallel, "ThreadPoolExecutor", _NoThreads)
    values = _batch_calls(suspended, ws.as_poses([[5.0, 5.0, 10.0]]))
    assert all(np.isfinite(v).all() for v in values.values())
    crane = ws.load_robot(ROOT / "configs" / "robocrane_6x6.yaml")
    assert list(ws.solve_statics(crane, [[0.5, 0.2, 1.0]], model="parabolic").status_labels()) == ["ok"]


def test_a_batch_in_chunks_gives_the_serial_results(suspended, monkeypatch):
    """Shared between threads a chunk at a time, every batch kernel gives what one call over the whole
    batch on one thread gives, to the bit (a batch that ends in a part chunk and a part group of poses).
    """
    import wrenchset as ws
    from wrenchset import parallel

    count = 3 * SERIAL_BATCH + 37
    rng = np.random.default_rng(3)
    lo, hi = suspended.workspace.bounds
    poses = ws.as_poses(rng.uniform(lo, hi, (count, 3)), rng.uniform(-0.05, 0.05, (count, 3)))
    threaded = _batch_calls(suspended, poses)
    previous = numba.get_num_threads()
    numba.set_num_threads(1)
    from wrenchset.distribution import native

    one_chunk = lambda total, *args, **kwargs: max(total, 1)  # noqa: E731
    monkeypatch.setattr(parallel, "chunk_size", one_chunk)
    monkeypatch.setattr(native, "chunk_size", one_chunk)
    try:
        serial = _batch_calls(suspended, poses)
    finally:
        numba.set_num_threads(previous)
    for name in threaded:
        np.testing.assert_array_equal(threaded[name], serial[name], err_msg=name)
