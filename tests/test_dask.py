"""Sweeps on a real Dask cluster give the local result, chunk for chunk."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wrenchset.sweep import SweepSettings, plan_sweep, run_sweep

distributed = pytest.importorskip("distributed")

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "robocrane_6x6.yaml"


def assert_same(a, b):
    assert list(a.columns) == list(b.columns)
    for k, v in a.columns.items():
        np.testing.assert_array_equal(v, b.columns[k], err_msg=k)


def test_cluster_at_an_address_with_two_workers_matches_a_local_run(tmp_path):
    """A real LocalCluster of two worker processes, reached by its address as
    ``--dask ADDRESS`` does (``--dask local`` starts the same kind of cluster).
    """
    plan = plan_sweep(CONFIG, SweepSettings(resolution=7, orientations="0,0,0;10,0,0", chunk_size=90,
                                            elastic_samples=8))
    local = run_sweep(plan, tmp_path / "local", workers=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            client.wait_for_workers(2, timeout=60)
        on_cluster = run_sweep(plan, tmp_path / "dask", dask=cluster.scheduler_address)
    assert plan.chunks >= 4 and on_cluster.computed == list(range(plan.chunks))
    assert_same(local, on_cluster)
    assert 0 <= on_cluster.compile_seconds <= on_cluster.compute_seconds


def test_dask_local_starts_its_own_cluster_and_matches_a_local_run(tmp_path):
    """``--dask local``: the sweep starts a LocalCluster itself and gives the local result."""
    plan = plan_sweep(CONFIG, SweepSettings(resolution=5, chunk_size=40, elastic_samples=4))
    local = run_sweep(plan, tmp_path / "local", workers=1)
    own = run_sweep(plan, tmp_path / "own", dask="local")
    assert plan.chunks >= 2 and own.computed == list(range(plan.chunks))
    assert_same(local, own)
