"""Planning and running a workspace sweep, resumably, on local processes or Dask.

A sweep evaluates every lattice point of the robot's workspace region at every
orientation of a set (:func:`plan_sweep`).  Its poses are cut into chunks of
``settings.chunk_size``; each chunk is evaluated by
:func:`~wrenchset.sweep.evaluate.evaluate_poses` in a worker and stored, when
it finishes, by the process that runs the sweep (:class:`ChunkStore`).

Resumption is automatic: running the same sweep into the same folder again
skips the chunks already stored and computes only the others, so a run that
was interrupted (Ctrl-C, SIGKILL, a crashed worker) is finished by the same
command.  A folder holding another robot file's or other settings' sweep is
refused (:class:`~wrenchset.exceptions.SweepError`).  The result does not
depend on how the chunks were run: in this process, on local workers or on a
Dask cluster, the same function computes the same numbers.
"""

from __future__ import annotations

import logging
import math
import multiprocessing
import os
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from .. import __version__
from .._jit import compile_seconds
from .._optional import check_extra, require
from ..exceptions import SweepError
from ..robot import Robot, load_robot
from ..workspace import RegionLattice, lattice_poses, parse_orientations, region_lattice
from .evaluate import evaluate_poses
from .settings import SweepSettings, fingerprint
from .store import ChunkStore

__all__ = ["SweepPlan", "SweepResult", "plan_sweep", "run_sweep", "Progress"]

log = logging.getLogger(__name__)

#: ``progress(done, total)``: poses finished so far (stored), of all poses.
Progress = Callable[[int, int], None]

#: a chunk whose evaluation broke the worker pool this many times is given up.
_CRASH_RETRIES = 3


@dataclass(frozen=True, eq=False)
class SweepPlan:
    """A sweep fixed, before any computation.

    Attributes
    ----------
    robot : Robot
    robot_text : str
        The robot file's text (what the fingerprint hashes).
    settings : SweepSettings
    lattice : RegionLattice
    orientations : ndarray (O, 3)
        [rad] the orientation set.
    """

    robot: Robot
    robot_text: str
    settings: SweepSettings
    lattice: RegionLattice
    orientations: np.ndarray

    @property
    def total(self) -> int:
        """Number of poses: lattice points times orientations."""
        return len(self.lattice.points) * len(self.orientations)

    @property
    def chunks(self) -> int:
        return max(1, math.ceil(self.total / self.settings.chunk_size))

    def chunk_range(self, chunk: int) -> tuple[int, int]:
        start = chunk * self.settings.chunk_size
        return start, min(self.total, start + self.settings.chunk_size)

    @property
    def fingerprint(self) -> str:
        return fingerprint(self.robot_text, self.settings)

    def manifest(self) -> dict:
        return {
            "fingerprint": self.fingerprint,
            "robot_file": self.robot.source,
            "robot_name": self.robot.name,
            "settings": self.settings.to_dict(),
            "poses": self.total,
            "chunks": self.chunks,
            "wrenchset": __version__,
        }


@dataclass(eq=False)
class SweepResult:
    """What a sweep produced.

    Attributes
    ----------
    plan : SweepPlan
    columns : dict of str to ndarray
        The per-pose table, pose order, one array (P,) per column.
    computed, reused : list of int
        Chunks computed by this run, and chunks found already stored.
    wall_seconds : float
        [s] duration of this run.
    compute_seconds : float
        [s] time of the chunks' evaluation, summed over every chunk however
        many runs and processes it took; compilation included.
    compile_seconds : float
        [s] the part of ``compute_seconds`` spent compiling wrenchset's
        kernels (in whichever process ran the chunk).
    """

    plan: SweepPlan
    columns: dict[str, np.ndarray]
    computed: list[int] = field(default_factory=list)
    reused: list[int] = field(default_factory=list)
    wall_seconds: float = 0.0
    compute_seconds: float = 0.0
    compile_seconds: float = 0.0

    @property
    def evaluation_seconds(self) -> float:
        """[s] ``compute_seconds`` less the compilation within it."""
        return max(0.0, self.compute_seconds - self.compile_seconds)

    def table(self):
        """The per-pose table as a :class:`pandas.DataFrame`."""
        pd = require("pandas", "report", "SweepResult.table()")
        return pd.DataFrame(self.columns)


def plan_sweep(config: str | Path, settings: SweepSettings | None = None) -> SweepPlan:
    """Read the robot file and fix the sweep's poses.

    Raises
    ------
    ConfigError
        The robot file is invalid.
    PoseError
        It has no workspace region, or the settings are invalid.
    """
    settings = settings or SweepSettings()
    robot = load_robot(config)
    text = Path(config).read_text(encoding="utf-8")
    lattice = region_lattice(robot, settings.resolution)
    return SweepPlan(robot, text, settings, lattice, parse_orientations(settings.orientations))


def stored_settings(folder: str | Path) -> SweepSettings | None:
    """The settings of the sweep stored in a report folder, if any."""
    manifest = ChunkStore(Path(folder) / "sweep").read_manifest()
    return None if manifest is None else SweepSettings.from_dict(manifest["settings"])


def _claim(store: ChunkStore, plan: SweepPlan) -> None:
    """Make ``store`` the plan's, or refuse when it holds another sweep."""
    old = store.read_manifest()
    new = plan.manifest()
    if old is None:
        store.write_manifest(new)
        return
    if old.get("fingerprint") == new["fingerprint"]:
        return
    what = []
    if old.get("robot_file") != new["robot_file"] or old.get("robot_name") != new["robot_name"]:
        what.append(f"robot file {old.get('robot_file')!r} ({old.get('robot_name')}), "
                    f"not {new['robot_file']!r} ({new['robot_name']})")
    diff = [f"{k} {old.get('settings', {}).get(k)!r} (asked: {v!r})" for k, v in new["settings"].items()
            if old.get("settings", {}).get(k) != v]
    if diff:
        what.append("settings " + ", ".join(diff))
    if not what:
        what.append("the same robot file name, but its contents changed")
    raise SweepError(f"{store.folder.parent}: holds the sweep of another robot or other settings: "
                     f"{'; '.join(what)}. Choose another output folder (--out), or delete "
                     f"{store.folder} to start this sweep there")


# --------------------------------------------------------------------------- chunk work
def _evaluate_chunk(robot: Robot, chunk: int, position: np.ndarray, rpy: np.ndarray, start: int, total: int,
                    samples: int):
    """The task a worker runs: evaluate one chunk; return its columns, its time [s]
    and the part of it spent compiling kernels [s]."""
    from ..poses import Poses

    c0, t0 = compile_seconds(), time.perf_counter()
    cols = evaluate_poses(robot, Poses(position, rpy), np.arange(start, start + len(position)), total, samples)
    seconds = time.perf_counter() - t0
    # The compile clock counts the whole process: on a worker that runs chunks
    # on several threads it may take in another chunk's compilation, so it is
    # held to this chunk's own time.
    return chunk, cols, seconds, min(seconds, max(0.0, compile_seconds() - c0))


def _chunk_args(plan: SweepPlan, chunk: int) -> tuple:
    start, stop = plan.chunk_range(chunk)
    poses = lattice_poses(plan.lattice, plan.orientations, start, stop)
    return (plan.robot, chunk, poses.position, poses.rpy, start, plan.total, plan.settings.elastic_samples)


def _init_worker(threads: int) -> None:
    import numba

    numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))


def _run_serial(plan: SweepPlan, todo: list[int]) -> Iterable[tuple]:
    for chunk in todo:
        yield _evaluate_chunk(*_chunk_args(plan, chunk))


def _run_local_pool(plan: SweepPlan, todo: list[int], workers: int) -> Iterable[tuple]:
    """Chunks on ``workers`` local processes; a pool broken by a crashed worker
    is replaced and its unfinished chunks submitted again."""
    threads = max(1, (os.cpu_count() or 1) // workers)
    pending = list(todo)
    crashes: dict[int, int] = {}
    context = multiprocessing.get_context("spawn")  # numba's thread pools do not survive fork
    while pending:
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_init_worker,
                                   initargs=(threads,))
        futures = {}
        try:
            window = iter(list(pending))
            # Keep a bounded number of chunks in flight, so memory follows the chunk size.
            for chunk in window:
                futures[pool.submit(_evaluate_chunk, *_chunk_args(plan, chunk))] = chunk
                if len(futures) >= 2 * workers:
                    break
            while futures:
                done, _ = wait(futures, return_when=FIRST_COMPLETED)
                for fut in done:
                    chunk = futures.pop(fut)
                    result = fut.result()
                    pending.remove(chunk)
                    yield result
                    nxt = next(window, None)
                    if nxt is not None:
                        futures[pool.submit(_evaluate_chunk, *_chunk_args(plan, nxt))] = nxt
        except BrokenProcessPool:
            for chunk in futures.values():
                crashes[chunk] = crashes.get(chunk, 0) + 1
                if crashes[chunk] >= _CRASH_RETRIES:
                    raise SweepError(f"chunk {chunk} (poses {plan.chunk_range(chunk)}) crashed its worker "
                                     f"{crashes[chunk]} times; the chunks finished so far are stored, and "
                                     "the same command resumes the sweep") from None
            log.warning("a worker process died; restarting the pool for %d chunks", len(pending))
        finally:
            pool.shutdown(wait=False, cancel_futures=True)


def _run_dask(plan: SweepPlan, todo: list[int], address: str, workers: int) -> Iterable[tuple]:
    """Chunks as tasks of a Dask distributed cluster (``"local"``: a new LocalCluster)."""
    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if address == "local":
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    else:
        client = Client(address)
    try:
        robot = client.scatter(plan.robot, broadcast=True)
        futures = []
        for chunk in todo:
            args = _chunk_args(plan, chunk)
            futures.append(client.submit(_evaluate_chunk, robot, *args[1:], key=f"wrenchset-chunk-{chunk}-"
                                         f"{plan.fingerprint[:12]}", retries=2))
        for fut in as_completed(futures):
            yield fut.result()
            fut.release()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


# --------------------------------------------------------------------------- driver
def run_sweep(plan: SweepPlan, out: str | Path, *, workers: int | None = None, dask: str | None = None,
              progress: Progress | None = None, gather: bool = True) -> SweepResult:
    """Run (or finish) a sweep into the report folder ``out``.

    Parameters
    ----------
    plan
        From :func:`plan_sweep`.
    out
        Report folder; the chunks go to ``out/sweep``.  Chunks already there
        from an earlier run of the same sweep are kept and not recomputed.
    workers : int, optional
        Local worker processes (default: one per core); 1 runs the chunks in
        this process.  With ``dask="local"``, the LocalCluster's workers.
    dask : str, optional
        Address of a Dask scheduler (``"tcp://host:8786"``) to run the chunks
        on, or ``"local"`` to start a LocalCluster.
    progress : callable, optional
        Called as ``progress(done, total)`` [poses] when chunks are stored.
    gather : bool
        Read the stored chunks back into ``result.columns`` (memory grows
        with the number of poses); False leaves ``columns`` empty, so that a
        sweep's memory is bounded by the chunk size.

    Raises
    ------
    SweepError
        ``out`` holds another sweep, or a chunk keeps crashing its worker.
    MissingDependencyError
        ``dask`` is given and the [dask] extra is not installed.
    """
    if dask is not None:
        check_extra("dask", "a sweep on Dask (run_sweep(dask=...))")
    t0 = time.perf_counter()
    store = ChunkStore(Path(out) / "sweep")
    _claim(store, plan)
    reused = store.finished(plan.chunks)
    todo = [c for c in range(plan.chunks) if c not in set(reused)]
    done = sum(stop - start for start, stop in map(plan.chunk_range, reused))
    if progress is not None:
        progress(int(done), plan.total)
    workers = workers or os.cpu_count() or 1
    if dask is not None:
        stream = _run_dask(plan, todo, dask, max(1, workers))
    elif workers > 1 and len(todo) > 1:
        stream = _run_local_pool(plan, todo, min(workers, len(todo)))
    else:
        stream = _run_serial(plan, todo)
    computed = []
    for chunk, cols, seconds, compiled in stream:
        store.write_chunk(chunk, cols, seconds, compiled)
        computed.append(chunk)
        done += len(cols["pose"])
        if progress is not None:
            progress(int(done), plan.total)
    columns, seconds, compiled = _gather(store, plan.chunks, gather)
    return SweepResult(plan, columns, sorted(computed), reused, time.perf_counter() - t0, seconds, compiled)


def _gather(store: ChunkStore, chunks: int, load: bool) -> tuple[dict[str, np.ndarray], float, float]:
    """The stored columns (when ``load``), and the chunks' compute and compile seconds summed."""
    parts, seconds, compiled = [], 0.0, 0.0
    for c in range(chunks):
        s, k = store.read_chunk_times(c)
        seconds += s
        compiled += k
        if load:
            parts.append(store.read_chunk(c)[0])
    if not parts:
        return {}, seconds, compiled
    keys = list(parts[0])
    return {k: np.concatenate([p[k] for p in parts]) for k in keys}, seconds, compiled
