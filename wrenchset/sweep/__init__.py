"""Workspace sweeps: every pose of a lattice over the workspace region at every
orientation of a set, evaluated chunk by chunk, stored atomically, resumable (a stored
chunk is reused only once verified to be the plan's),
on local worker processes or a Dask cluster.

    >>> from wrenchset.sweep import SweepSettings, plan_sweep, run_sweep
    >>> plan = plan_sweep("configs/robocrane_6x6.yaml", SweepSettings(resolution=11))
    >>> result = run_sweep(plan, "reports/robocrane_6x6/workspace")   # doctest: +SKIP
    >>> result.table()                                                 # doctest: +SKIP
"""

from __future__ import annotations

from .evaluate import check_columns, column_kinds, evaluate_poses, sample_mask
from .run import Progress, SweepPlan, SweepResult, plan_sweep, run_sweep, stored_settings
from .settings import SweepSettings, code_version, fingerprint
from .store import BadChunk, ChunkStore, StoredChunk, atomic_write_bytes

__all__ = [
    "BadChunk",
    "ChunkStore",
    "Progress",
    "SweepPlan",
    "SweepResult",
    "SweepSettings",
    "StoredChunk",
    "atomic_write_bytes",
    "check_columns",
    "code_version",
    "column_kinds",
    "evaluate_poses",
    "fingerprint",
    "plan_sweep",
    "run_sweep",
    "sample_mask",
    "stored_settings",
]
