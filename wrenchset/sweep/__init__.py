"""Workspace sweeps: every pose of a lattice over the workspace region at every
orientation of a set, evaluated chunk by chunk, stored atomically, resumable (a stored
chunk is reused only once verified to be the plan's), on local worker processes or a
Dask cluster.

    >>> from wrenchset.sweep import SweepSettings, plan_sweep, run_sweep
    >>> plan = plan_sweep("configs/robocrane_6x6.yaml", SweepSettings(resolution=11))
    >>> result = run_sweep(plan, "reports/robocrane_6x6/workspace")   # doctest: +SKIP
    >>> result.table()                                                 # doctest: +SKIP

:func:`~wrenchset.sweep.estimate.estimate_report` tells what a sweep and its
report will cost before either starts.  The names are imported on first use,
so that the estimate does not load the evaluation's kernels.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import attach

if TYPE_CHECKING:
    from .columns import column_kinds
    from .estimate import ReportEstimate, estimate_report
    from .evaluate import check_columns, evaluate_poses, sample_mask
    from .run import Progress, SweepPlan, SweepResult, plan_sweep, run_sweep, stored_settings
    from .settings import SweepSettings, code_version, fingerprint
    from .store import BadChunk, ChunkStore, StoredChunk, atomic_write_bytes

__all__ = [
    "BadChunk",
    "ChunkStore",
    "Progress",
    "ReportEstimate",
    "SweepPlan",
    "SweepResult",
    "SweepSettings",
    "StoredChunk",
    "atomic_write_bytes",
    "check_columns",
    "code_version",
    "column_kinds",
    "estimate_report",
    "evaluate_poses",
    "fingerprint",
    "plan_sweep",
    "run_sweep",
    "sample_mask",
    "stored_settings",
]

__getattr__, __dir__ = attach(__name__, {
    "BadChunk": ".store",
    "ChunkStore": ".store",
    "StoredChunk": ".store",
    "atomic_write_bytes": ".store",
    "Progress": ".run",
    "SweepPlan": ".run",
    "SweepResult": ".run",
    "plan_sweep": ".run",
    "run_sweep": ".run",
    "stored_settings": ".run",
    "SweepSettings": ".settings",
    "code_version": ".settings",
    "fingerprint": ".settings",
    "check_columns": ".evaluate",
    "column_kinds": ".columns",
    "evaluate_poses": ".evaluate",
    "sample_mask": ".evaluate",
    "ReportEstimate": ".estimate",
    "estimate_report": ".estimate",
})
