"""Batch calls solved a chunk of poses at a time (wrenchset.batch) give the whole-batch results."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import wrenchset as ws
import wrenchset.batch as batch
from wrenchset.cables import get_model
from wrenchset.cables.base import StaticsStatus

#: poses per chunk in these tests: neither m, n nor 9 (the rows of a cable state), so that no array
#: of another length looks like one of a chunk's poses
CHUNK = 701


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


def _both(monkeypatch, model, call):
    whole = call()
    monkeypatch.setattr(type(get_model(model)), "batch_chunk", CHUNK)
    return call(), whole


@pytest.mark.parametrize("model", ["parabolic", "elastic-catenary"])
def test_solve_statics_in_chunks_equals_the_whole_batch(monkeypatch, robocrane, model):
    P = 3000 if model == "parabolic" else 1500
    position = _positions(P, [-2, -2, 0.5], [2, 2, 4.5], nan_row=P - 3)
    chunked, whole = _both(monkeypatch, model, lambda: ws.solve_statics(robocrane, position, model=model, payload=100))
    _assert_same(chunked, whole, skip=())
    assert chunked.status[P - 3] == StaticsStatus.INVALID
    assert chunked.reason[P - 3] != "" and np.isnan(chunked.cables.tau_x[P - 3]).all()
    assert chunked.ok.sum() > P // 2


def test_chunked_gathers_per_pose_arrays_and_keeps_the_rest(monkeypatch):
    @dataclasses.dataclass
    class Part:
        label: str
        values: np.ndarray
        shared: np.ndarray

    calls = []

    def solve(start, stop):
        calls.append((start, stop))
        rows = np.arange(start, stop, dtype=np.int16)[:, None] * np.array([1, 2], dtype=np.int16)
        return Part(f"x{start}", rows, np.arange(3.0))

    monkeypatch.setattr(batch, "BATCH_CHUNK", 4)
    out = batch.chunked(10, solve)
    assert calls == [(0, 4), (4, 8), (8, 10)]
    np.testing.assert_array_equal(out.values, np.arange(10)[:, None] * [1, 2])
    assert out.values.dtype == np.int16 and out.label == "x0"
    np.testing.assert_array_equal(out.shared, [0.0, 1.0, 2.0])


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


def test_only_the_catenary_models_are_chunked():
    """The Newton solve's work arrays are several times its result: the catenaries go a chunk at a time;
    the linear models' kernels write only their result, which a chunk would only copy.
    """
    assert get_model("catenary").batch_chunk == get_model("elastic-catenary").batch_chunk == batch.BATCH_CHUNK
    assert get_model("parabolic").batch_chunk is None and get_model("massless").batch_chunk is None
