"""What a workspace report will cost, known before it starts.

:func:`estimate_report` counts the poses of a sweep from the robot file's
region and the settings alone, without building the lattice (which is what
a too fine ``resolution`` would fail to allocate), and from that count
estimates the memory, the disk space and the time of the sweep and of the
report's files.  :func:`check_limits` compares the estimate with limits that
:func:`default_limits` takes from the machine (its memory, the free space
where the report goes) and returns what is over them.

The figures per pose were measured on this project's reports
(``benchmarks/bench_report.py``; ``docs/cli.md`` gives the commands); they
are estimates, right to within a factor of about two.
"""

from __future__ import annotations

import math
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..robot import CylinderRegion, Robot
from ..tolerances import tol
from ..workspace import parse_orientations, require_workspace
from .settings import SweepSettings

__all__ = ["ReportEstimate", "ReportLimits", "estimate_report", "estimate_comparison", "default_limits",
           "check_limits", "sweep_size"]

#: [B] memory per point of the lattice's bounding box while the sweep is planned: three meshgrid
#: arrays and their stacked copy (float64), the inside mask and the region test's temporaries.
PLAN_BYTES_PER_BOX_POINT = 64
#: [B] memory per pose of the kept lattice points and their indices.
PLAN_BYTES_PER_POINT = 48
#: memory per pose while the report is written, in units of the per-pose table's bytes: the chunks
#: read back and their concatenation, the aggregates per lattice point, the tables' writers.
MEMORY_TABLE_FACTOR = 3.0
#: [B] memory of a report command before any pose: Python, numpy, numba, matplotlib, plotly, pyarrow.
MEMORY_BASE = 400e6
#: [B] per pose of the CSV per float column (shortest round-trip text and the comma), per other column.
CSV_BYTES_PER_FLOAT, CSV_BYTES_PER_OTHER = 17.5, 7.0
#: Parquet bytes per byte of the per-pose table (snappy; measured 29.5 MB at 97,336 poses, 8 cables).
PARQUET_FACTOR = 0.65
#: [B] the files whose size does not follow the poses: report.html (plotly.js), maps, meshes.
DISK_BASE = 8e6
#: [poses/s] one core's rate of the per-pose evaluation on the shipped 8-cable robot.
POSES_PER_SECOND_PER_CORE = 20_000.0
#: [s] per pose of writing the report (tables, aggregates), on one core.
WRITE_SECONDS_PER_POSE = 15e-6
#: [s] of a report that do not follow the poses: imports, the maps, the page.
SECONDS_BASE = 5.0


@dataclass(frozen=True)
class ReportEstimate:
    """The size of a workspace report, before it starts.

    Attributes
    ----------
    poses : int
        Poses of the sweep: lattice points inside the region times orientations.
    box_points : int
        Points of the lattice over the region's bounding box (what planning allocates).
    orientations : int
    memory_bytes : float
        [B] peak memory of the command, the larger of planning and writing.
    disk_bytes : float
        [B] the stored chunks and the report's files.
    seconds : float
        [s] wall time of the sweep and the report on ``workers`` cores.
    workers : int
        Cores the sweep runs on (0: the estimate does not count them).
    """

    poses: int
    box_points: int
    orientations: int
    memory_bytes: float
    disk_bytes: float
    seconds: float
    workers: int

    def text(self) -> str:
        """One line: ``97,336 poses: about 0.6 GB of memory, 0.2 GB of disk, 10 s on 2 cores``."""
        cores = f" on {self.workers} core{'s' if self.workers > 1 else ''}" if self.workers else ""
        return (f"{self.poses:,} poses: about {_size(self.memory_bytes)} of memory, {_size(self.disk_bytes)} of "
                f"disk, {_duration(self.seconds)}{cores}")


@dataclass(frozen=True)
class ReportLimits:
    """Above these a report is not started unless asked for (``wrenchset report --yes``).

    Attributes
    ----------
    memory_bytes, disk_bytes : float
        [B]
    seconds : float
        [s]
    """

    memory_bytes: float
    disk_bytes: float
    seconds: float


def _box_axes(robot: Robot, resolution: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The lattice axes of :func:`wrenchset.workspace.region_lattice` (small: ``resolution`` each)."""
    lo, hi = require_workspace(robot).bounds
    return tuple(np.linspace(lo[k], hi[k], resolution) if hi[k] > lo[k] else np.array([lo[k]]) for k in range(3))


def _layer_points(region, x: np.ndarray, y: np.ndarray) -> int:
    """Lattice points of one horizontal layer inside ``region``, counted along each row."""
    if isinstance(region, CylinderRegion):
        reach = (region.radius + tol.coincide) ** 2 - (x - region.center[0]) ** 2
        half = np.sqrt(np.maximum(reach, 0.0))
        cy = region.center[1]
        per_row = np.searchsorted(y, cy + half, side="right") - np.searchsorted(y, cy - half, side="left")
        return int(np.sum(np.where(reach >= 0, per_row, 0)))
    # a box keeps every point; an unknown region at most its bounding box
    return len(x) * len(y)


def sweep_size(robot: Robot, settings: SweepSettings) -> tuple[int, int, int]:
    """Poses, bounding-box lattice points and orientations of the sweep, counted without the lattice.

    A box region keeps every point; a cylinder the points of each layer whose
    distance to the axis is at most the radius (counted along each lattice
    row, so in ``O(resolution)`` memory).

    Raises
    ------
    PoseError
        No workspace region, or invalid settings.
    """
    region = require_workspace(robot)
    x, y, z = _box_axes(robot, settings.resolution)
    box = len(x) * len(y) * len(z)
    orientations = len(parse_orientations(settings.orientations))
    return _layer_points(region, x, y) * len(z) * orientations, box, orientations


def _table_bytes(m: int) -> tuple[int, int, int]:
    """Bytes per pose of the sweep's columns, float columns and other columns (:mod:`.evaluate`)."""
    floats = 6 + 2 + 5 + 4 * m  # x..yaw, margins, peaks, validity, elastic errors; tension and length x2
    others = 1 + 4 + 2  # pose; four flags; two status labels
    return 8 * floats + 8 + 4 + 2 * 48, floats, others


def estimate_report(robot: Robot, settings: SweepSettings, workers: int | None = None) -> ReportEstimate:
    """Estimate the poses, memory, disk space and time of a workspace report.

    Parameters
    ----------
    robot
        The robot (its workspace region and number of cables).
    settings
        The sweep's settings.
    workers : int, optional
        Cores the sweep runs on (default: every core).

    Returns
    -------
    ReportEstimate

    Raises
    ------
    PoseError
        No workspace region.

    Notes
    -----
    Memory: ``max(64 B x box points + 48 B x poses, 400 MB + 3 x table)``,
    the table being ``212 + 32 m`` bytes per pose (m cables).  Disk: the
    table stored as chunks, as Parquet (0.65 of it) and as CSV (17.5 B per
    float column, 7 B per other column), plus 8 MB.  Time: the poses at
    20,000 poses/s per core, 15 us per pose of writing, plus 5 s.
    """
    poses, box, orientations = sweep_size(robot, settings)
    table, floats, others = _table_bytes(robot.m)
    plan = PLAN_BYTES_PER_BOX_POINT * box + PLAN_BYTES_PER_POINT * poses // max(orientations, 1)
    memory = max(float(plan), MEMORY_BASE + MEMORY_TABLE_FACTOR * table * poses)
    csv = poses * (CSV_BYTES_PER_FLOAT * floats + CSV_BYTES_PER_OTHER * others)
    disk = table * poses * (1.0 + PARQUET_FACTOR) + csv + DISK_BASE
    cores = max(1, int(workers or os.cpu_count() or 1))
    seconds = SECONDS_BASE + poses / (POSES_PER_SECOND_PER_CORE * cores) + poses * WRITE_SECONDS_PER_POSE
    return ReportEstimate(int(poses), int(box), int(orientations), memory, float(disk), seconds, cores)


#: [B] memory per pose of a model comparison (three statics results, the errors, the maps), and before any.
COMPARE_BYTES_PER_POSE, COMPARE_MEMORY_BASE = 4000.0, 350e6
#: [B] disk per pose of a comparison (poses.csv) and of its five maps.
COMPARE_DISK_PER_POSE, COMPARE_DISK_BASE = 200.0, 2e6
#: [s] per pose of the three models (the elastic catenary most of it), and before any.
COMPARE_SECONDS_PER_POSE, COMPARE_SECONDS_BASE = 50e-6, 5.0


def estimate_comparison(robot: Robot, resolution: int) -> ReportEstimate:
    """Estimate the poses, memory, disk space and time of a model comparison
    (:func:`wrenchset.report.compare_models` and its files) on a section at ``resolution``.

    Notes
    -----
    Memory ``350 MB + 4 kB`` per pose (and the section's lattice, 64 B per
    point), disk ``2 MB + 200 B`` per pose, time ``5 s + 50 us`` per pose.
    """
    region = require_workspace(robot)
    x, y, _ = _box_axes(robot, resolution)
    box = len(x) * len(y)
    poses = _layer_points(region, x, y)
    memory = COMPARE_MEMORY_BASE + COMPARE_BYTES_PER_POSE * poses + PLAN_BYTES_PER_BOX_POINT * box
    disk = COMPARE_DISK_BASE + COMPARE_DISK_PER_POSE * poses
    seconds = COMPARE_SECONDS_BASE + COMPARE_SECONDS_PER_POSE * poses
    return ReportEstimate(int(poses), int(box), 1, float(memory), float(disk), float(seconds), 0)


def _physical_memory() -> float | None:
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


def _free_space(folder: Path) -> float | None:
    """[B] free on the file system of ``folder`` or of its nearest existing ancestor."""
    path = Path(os.path.abspath(folder))
    for candidate in (path, *path.parents):
        if candidate.exists():
            try:
                return float(shutil.disk_usage(candidate).free)
            except OSError:
                return None
    return None


def default_limits(out: str | Path, seconds: float = 3600.0) -> ReportLimits:
    """Half of the machine's memory, the free space where ``out`` is, and ``seconds`` (default an hour).

    A limit that cannot be read is infinite.
    """
    memory = _physical_memory()
    free = _free_space(Path(out))
    return ReportLimits(math.inf if memory is None else memory / 2, math.inf if free is None else free, seconds)


def check_limits(estimate: ReportEstimate, limits: ReportLimits) -> list[str]:
    """What of ``estimate`` is over ``limits``, one phrase each (empty: nothing)."""
    over = []
    if estimate.memory_bytes > limits.memory_bytes:
        over.append(f"{_size(estimate.memory_bytes)} of memory (the limit is {_size(limits.memory_bytes)}, half "
                    f"of this machine's)")
    if estimate.disk_bytes > limits.disk_bytes:
        over.append(f"{_size(estimate.disk_bytes)} of disk ({_size(limits.disk_bytes)} free there)")
    if estimate.seconds > limits.seconds:
        over.append(f"{_duration(estimate.seconds)} (the limit is {_duration(limits.seconds)})")
    return over


def _size(n: float) -> str:
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{n / 1e6:.2g} MB"


def _duration(s: float) -> str:
    if s >= 86400 * 2:
        return f"{s / 86400:.3g} days"
    if s >= 7200:
        return f"{s / 3600:.3g} h"
    if s >= 120:
        return f"{s / 60:.3g} min"
    return f"{s:.2g} s"
