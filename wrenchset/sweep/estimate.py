"""What a workspace report will cost, known before it starts.

:func:`estimate_report` counts the poses of a sweep from the robot file's
region and the settings alone, without building the lattice (which is what
a too fine ``resolution`` would fail to allocate), and from that count
estimates the memory, the disk space and the time of the sweep and of the
report's files.  :func:`check_limits` compares the estimate with limits that
:func:`default_limits` takes from the machine (its memory, the free space
where the report goes) and returns what is over them.

The figures per pose were measured on reports of the shipped robots
(``docs/cli.md``, "The size estimate", gives the runs and how they compare);
they are estimates, right to within a factor of about two.
"""

from __future__ import annotations

import math
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._files import nearest_existing
from ..regions import CylinderRegion
from ..robot import Robot
from ..tolerances import tol
from ..workspace import lattice_axes, parse_orientations, require_workspace
from .columns import COLUMN_DTYPES, column_kinds
from .settings import SweepSettings

__all__ = ["ReportEstimate", "ReportLimits", "estimate_report", "estimate_comparison", "default_limits",
           "check_limits", "sweep_size"]

#: [B] memory per point of the lattice's bounding box while the sweep is planned: three meshgrid
#: arrays and their stacked copy (float64), the inside mask and the region test's temporaries.
PLAN_BYTES_PER_BOX_POINT = 64
#: [B] memory per pose of the kept lattice points and their indices.
PLAN_BYTES_PER_POINT = 48
#: [B] per pose of a status column (its text label).
STATUS_BYTES = 48
#: memory per pose while the report is written, in units of the per-pose table's bytes: the chunks
#: read back and their concatenation, the aggregates per lattice point, the tables' writers.
MEMORY_TABLE_FACTOR = 3.0
#: [B] memory of a report command before any pose: Python, numpy, numba, matplotlib, plotly, pyarrow.
MEMORY_BASE = 400e6
#: [B] memory of each local worker process before its chunk; its chunk, in units of the chunk's table bytes.
WORKER_BASE, WORKER_TABLE_FACTOR = 250e6, 4.0
#: [B] per pose of the CSV per float column (shortest round-trip text and the comma), per other column.
CSV_BYTES_PER_FLOAT, CSV_BYTES_PER_OTHER = 17.5, 7.0
#: Parquet bytes per byte of the per-pose table (snappy; measured 29.5 MB at 97,336 poses, 8 cables).
PARQUET_FACTOR = 0.65
#: [B] the files whose size does not follow the poses: report.html (plotly.js), maps, meshes.
DISK_BASE = 8e6
#: [poses/s] per core of the per-pose evaluation on the shipped 8-cable robot (the kernels of one
#: process use every core, so the rate is the machine's whatever the number of workers).
POSES_PER_SECOND_PER_CORE = 10_000.0
#: [s] per pose of writing the report (tables, aggregates).
WRITE_SECONDS_PER_POSE = 15e-6
#: [s] of a report that do not follow the poses: imports, the maps, meshes and AWS views, the page.
SECONDS_BASE = 12.0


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
        [s] wall time of the sweep and the report on this machine's cores.
    workers : int
        Local worker processes counted in the memory (1: the command's own process).
    """

    poses: int
    box_points: int
    orientations: int
    memory_bytes: float
    disk_bytes: float
    seconds: float
    workers: int

    def costs(self) -> str:
        """``about 537 MB of memory, 165 MB of disk, 22 s``."""
        return (f"about {_size(self.memory_bytes)} of memory, {_size(self.disk_bytes)} of disk, "
                f"{_duration(self.seconds)}")

    def text(self) -> str:
        """``97,336 poses: about 537 MB of memory, 165 MB of disk, 22 s``."""
        return f"{self.poses:,} poses: {self.costs()}"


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
    x, y, z = lattice_axes(region, (settings.resolution,) * 3)
    box = len(x) * len(y) * len(z)
    orientations = len(parse_orientations(settings.orientations))
    return _layer_points(region, x, y) * len(z) * orientations, box, orientations


def _table_bytes(m: int) -> tuple[int, int, int]:
    """Bytes per pose of the sweep's columns (:func:`~.columns.column_kinds`), its float columns and its
    other columns.
    """
    kinds = list(column_kinds(m).values())
    floats = sum(COLUMN_DTYPES.get(kind) == np.float64 for kind in kinds)
    size = sum(STATUS_BYTES if kind == "status" else COLUMN_DTYPES[kind].itemsize for kind in kinds)
    return size, floats, len(kinds) - floats


def estimate_report(robot: Robot, settings: SweepSettings, workers: int | None = None) -> ReportEstimate:
    """Estimate the poses, memory, disk space and time of a workspace report.

    Parameters
    ----------
    robot
        The robot (its workspace region and number of cables).
    settings
        The sweep's settings.
    workers : int, optional
        Local worker processes (default: one per core; 1 runs the sweep in this process).

    Returns
    -------
    ReportEstimate

    Raises
    ------
    PoseError
        No workspace region.

    Notes
    -----
    Memory: ``max(64 B x box points + 48 B x points, 400 MB + 3 x table)``,
    the table being ``212 + 32 m`` bytes per pose (m cables), plus, with
    more than one worker, ``250 MB + 4 x`` a chunk's table per worker.
    Disk: the table stored as chunks, as Parquet (0.65 of it) and as CSV
    (17.5 B per float column, 7 B per other column), plus 8 MB.  Time: the
    poses at 10,000 poses/s per core, 15 us per pose of writing, plus 12 s.
    """
    poses, box, orientations = sweep_size(robot, settings)
    table, floats, others = _table_bytes(robot.m)
    plan = PLAN_BYTES_PER_BOX_POINT * box + PLAN_BYTES_PER_POINT * poses // max(orientations, 1)
    cores = max(1, os.cpu_count() or 1)
    workers = max(1, min(int(workers or cores), -(-poses // settings.chunk_size)))
    memory = max(float(plan), MEMORY_BASE + MEMORY_TABLE_FACTOR * table * poses)
    if workers > 1:
        memory += workers * (WORKER_BASE + WORKER_TABLE_FACTOR * table * settings.chunk_size)
    csv = poses * (CSV_BYTES_PER_FLOAT * floats + CSV_BYTES_PER_OTHER * others)
    disk = table * poses * (1.0 + PARQUET_FACTOR) + csv + DISK_BASE
    seconds = SECONDS_BASE + poses / (POSES_PER_SECOND_PER_CORE * cores) + poses * WRITE_SECONDS_PER_POSE
    return ReportEstimate(int(poses), int(box), int(orientations), memory, float(disk), seconds, workers)


#: [B] memory per pose of a model comparison (three statics results, the errors, the maps), and before any.
COMPARE_BYTES_PER_POSE, COMPARE_MEMORY_BASE = 4000.0, 350e6
#: [B] disk per pose of a comparison (poses.csv), and of its five maps and summary.
COMPARE_DISK_PER_POSE, COMPARE_DISK_BASE = 180.0, 0.5e6
#: [s] per pose of the three models (the elastic catenary most of it), and before any.
COMPARE_SECONDS_PER_POSE, COMPARE_SECONDS_BASE = 50e-6, 5.0


def estimate_comparison(robot: Robot, resolution: int) -> ReportEstimate:
    """Estimate the poses, memory, disk space and time of a model comparison
    (:func:`wrenchset.report.compare_models` and its files) on a section at ``resolution``.

    Notes
    -----
    Memory ``350 MB + 4 kB`` per pose (and the section's lattice, 64 B per
    point), disk ``0.5 MB + 180 B`` per pose, time ``5 s + 50 us`` per pose.
    """
    region = require_workspace(robot)
    x, y, _ = lattice_axes(region, (resolution,) * 3)
    box = len(x) * len(y)
    poses = _layer_points(region, x, y)
    memory = COMPARE_MEMORY_BASE + COMPARE_BYTES_PER_POSE * poses + PLAN_BYTES_PER_BOX_POINT * box
    disk = COMPARE_DISK_BASE + COMPARE_DISK_PER_POSE * poses
    seconds = COMPARE_SECONDS_BASE + COMPARE_SECONDS_PER_POSE * poses
    return ReportEstimate(int(poses), int(box), 1, float(memory), float(disk), float(seconds), 1)


def _physical_memory() -> float | None:
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


def _free_space(folder: Path) -> float | None:
    """[B] free on the file system of ``folder`` or of its nearest existing ancestor."""
    try:
        return float(shutil.disk_usage(nearest_existing(folder)).free)
    except OSError:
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
