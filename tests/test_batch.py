"""Batch calls solved a chunk of poses at a time (wrenchset.batch) give the whole-batch results."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import wrenchset as ws
import wrenchset.batch as batch
from wrenchset.aws import capacity_margin
from wrenchset.distribution import DistributionStatus
from wrenchset.cables.base import StaticsStatus

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
#: poses per chunk in these tests: neither m, n nor 9 (the rows of a cable state), so that no array
#: of another length looks like one of a chunk's poses
CHUNK = 701


@pytest.fixture(scope="module")
def suspended() -> ws.Robot:
    return ws.load_robot(CONFIGS / "suspended_8x6.yaml")


def _positions(P: int, lo, hi, nan_row: int | None = None) -> np.ndarray:
    position = np.random.default_rng(3).uniform(lo, hi, (P, 3))
    if nan_row is not None:
        position[nan_row, 1] = np.nan
    return position


def _assert_same(chunked, whole, skip=("solve_time",)) -> None:
    """Every array of two results (nested dataclasses included) equal to the bit, NaN at the same places."""
    assert type(chunked) is type(whole)
    for f in dataclasses.fields(whole):
        a, b = getattr(chunked, f.name), getattr(whole, f.name)
        if f.name in skip:
            assert np.shape(a) == np.shape(b)
        elif isinstance(b, np.ndarray):
            assert a.dtype == b.dtype, f.name
            np.testing.assert_array_equal(a, b, err_msg=f.name)
        elif dataclasses.is_dataclass(b):
            _assert_same(a, b, skip)
        else:
            assert a == b, f.name


def _both(monkeypatch, call):
    whole = call()
    monkeypatch.setattr(batch, "BATCH_CHUNK", CHUNK)
    return call(), whole


@pytest.mark.parametrize("solver", ["native", "qpsolvers:daqp"])
def test_distribute_in_chunks_equals_the_whole_batch(monkeypatch, suspended, solver):
    if solver != "native":
        pytest.importorskip("qpsolvers")
    P = 3000 if solver == "native" else 1500
    position = _positions(P, [-10, -8, 4], [10, 8, 18], nan_row=P - 5)  # in the last chunk
    chunked, whole = _both(monkeypatch, lambda: ws.distribute(suspended, position, payload=100, solver=solver))
    _assert_same(chunked, whole)
    assert len(chunked) == P
    assert chunked.status[P - 5] == DistributionStatus.INVALID and chunked.reason[P - 5] != ""
    assert np.isnan(chunked.tau_x[P - 5]).all()
    ok = chunked.status == DistributionStatus.OPTIMAL
    assert ok.sum() > P // 2 and np.isfinite(chunked.tau_x[ok]).all()


def test_distribute_with_a_check_in_chunks(monkeypatch, suspended):
    position = _positions(1600, [-10, -8, 4], [10, 8, 18], nan_row=1500)
    chunked, whole = _both(monkeypatch, lambda: ws.distribute(suspended, position, payload=100,
                                                              check="elastic-catenary"))
    _assert_same(chunked, whole)
    assert chunked.check is not None and chunked.check.residual.shape == (1600,)


def test_distribute_in_chunks_runs_the_kernel_the_whole_batch_chooses(monkeypatch, suspended):
    from wrenchset.distribution.backends import native_backend

    seen = []
    real = native_backend.solve_native
    monkeypatch.setattr(native_backend, "SPECIALIZE_BATCH", 2000)
    monkeypatch.setattr(native_backend, "solve_native", lambda *a, **kw: seen.append(kw["specialize"]) or real(*a, **kw))
    monkeypatch.setattr(batch, "BATCH_CHUNK", CHUNK)
    ws.distribute(suspended, _positions(2100, [-10, -8, 4], [10, 8, 18]), payload=100)
    assert seen == [True, True, True]
    seen.clear()
    ws.distribute(suspended, _positions(1900, [-10, -8, 4], [10, 8, 18]), payload=100)
    assert seen == [False, False, False]


@pytest.mark.parametrize("model", ["parabolic", "elastic-catenary"])
def test_solve_statics_in_chunks_equals_the_whole_batch(monkeypatch, robocrane, model):
    P = 3000 if model == "parabolic" else 1500
    position = _positions(P, [-2, -2, 0.5], [2, 2, 4.5], nan_row=P - 3)
    chunked, whole = _both(monkeypatch, lambda: ws.solve_statics(robocrane, position, model=model, payload=100))
    _assert_same(chunked, whole, skip=())
    assert chunked.status[P - 3] == StaticsStatus.INVALID
    assert chunked.reason[P - 3] != "" and np.isnan(chunked.cables.tau_x[P - 3]).all()
    assert chunked.ok.sum() > P // 2


def test_capacity_margin_in_chunks_equals_the_whole_batch(monkeypatch, suspended):
    P = 2500
    position = _positions(P, [-10, -8, 4], [10, 8, 18], nan_row=2000)
    chunked, whole = _both(monkeypatch, lambda: capacity_margin(suspended, position))
    _assert_same(chunked, whole)
    assert np.isnan(chunked.margin[2000]) and not chunked.feasible[2000]
    assert np.isfinite(chunked.margin[:2000]).all() and chunked.feasible.sum() > 0


def test_chunked_gathers_per_pose_arrays_and_keeps_the_rest(monkeypatch):
    @dataclasses.dataclass
    class Part:
        label: str
        values: np.ndarray
        shared: np.ndarray

    calls = []

    def solve(start, stop):
        calls.append((start, stop, batch.batch_size(stop - start)))
        return Part(f"x{start}", np.arange(start, stop, dtype=np.int16)[:, None] * np.array([1, 2], dtype=np.int16), np.arange(3.0))

    monkeypatch.setattr(batch, "BATCH_CHUNK", 4)
    out = batch.chunked(10, solve)
    assert calls == [(0, 4, 10), (4, 8, 10), (8, 10, 10)]
    np.testing.assert_array_equal(out.values, np.arange(10)[:, None] * [1, 2])
    assert out.values.dtype == np.int16 and out.label == "x0"
    np.testing.assert_array_equal(out.shared, [0.0, 1.0, 2.0])
    assert batch.batch_size(7) == 7  # outside a chunked call: the call's own size


def test_chunked_keeps_one_array_where_a_chunk_holds_one_twice(monkeypatch):
    @dataclasses.dataclass
    class Part:
        a: np.ndarray
        b: np.ndarray

    def solve(start, stop):
        values = np.arange(start, stop, dtype=float)
        return Part(values, values)

    monkeypatch.setattr(batch, "BATCH_CHUNK", 3)
    out = batch.chunked(8, solve)
    assert out.a is out.b
    np.testing.assert_array_equal(out.a, np.arange(8.0))
