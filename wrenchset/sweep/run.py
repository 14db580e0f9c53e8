"""Planning and running a workspace sweep, resumably, on local processes or Dask.

A sweep evaluates every lattice point of the robot's workspace region at every
orientation of a set (:func:`plan_sweep`).  Its poses are cut into chunks of
``settings.chunk_size``; each chunk is evaluated by
:func:`~wrenchset.sweep.evaluate.evaluate_poses` in a worker and stored, when
it finishes, by the process that runs the sweep (:class:`ChunkStore`).

Resumption is automatic: running the same sweep into the same folder again
skips the chunks already stored and computes only the others, so a run that
was interrupted (Ctrl-C, SIGTERM, SIGKILL, a crashed worker) is finished by
the same command.  A stored chunk is reused only when it is verified to be
the plan's (:func:`_verified_chunk`); any other chunk file is computed again,
with a warning that names it and says why.  A folder holding another robot
file's or other settings' sweep is refused
(:class:`~wrenchset.exceptions.SweepError`); one holding this sweep computed
by another version of the evaluation (:func:`~wrenchset.sweep.settings.code_version`),
or chunk files without a manifest, has its chunks computed again.  The
gathered table is checked to hold every pose id once.  The result does not
depend on how the chunks were run: in this process, on local workers or on a
Dask cluster, the same function computes the same numbers.

Local worker processes exit as soon as the process that runs the sweep stops
early or dies (they watch a pipe whose other end only it holds, and their
parent process id).
"""

from __future__ import annotations

import contextlib
import functools
import logging
import math
import multiprocessing
import multiprocessing.connection
import os
import re
import signal
import threading
import time
from collections.abc import Callable, Generator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import numpy as np

from .. import __version__
from .._optional import check_extra, require
from ..exceptions import SweepError
from ..exchange.robot_file import parse_robot_yaml, read_robot_file
from ..exchange.robot_reader import robot_from_mapping
from ..poses import Poses
from ..robot import Robot
from ..statics import require_in_plane
from ..workspace import RegionLattice, lattice_poses, parse_orientations, region_lattice
from .evaluate import check_columns, evaluate_poses
from .settings import SweepSettings, code_version, fingerprint, robot_digest
from .store import BadChunk, ChunkStore, StoredChunk

__all__ = ["SweepPlan", "SweepResult", "plan_sweep", "run_sweep", "Progress"]

log = logging.getLogger(__name__)

#: ``progress(done, total)``: poses finished so far (stored), of all poses.
Progress = Callable[[int, int], None]

#: a chunk whose evaluation broke the worker pool this many times is given up.
_CRASH_RETRIES = 3
#: [s] how often a local worker checks that its parent process is alive (besides watching its pipe)
_WATCH_SECONDS = 1.0
#: exit status of a local worker that ends because the sweep's process stopped or died
_ORPHANED_EXIT = 75
#: [s] how long the sweep's process waits for a worker to end before it kills it
_JOIN_SECONDS = 5.0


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
        """Number of chunks of the sweep (at least 1)."""
        return max(1, math.ceil(self.total / self.settings.chunk_size))

    def chunk_range(self, chunk: int) -> tuple[int, int]:
        """The poses ``start:stop`` of chunk number ``chunk``."""
        start = chunk * self.settings.chunk_size
        return start, min(self.total, start + self.settings.chunk_size)

    @functools.cached_property
    def fingerprint(self) -> str:
        """:func:`~wrenchset.sweep.fingerprint` of the robot file's text and the settings."""
        return fingerprint(self.robot_text, self.settings)

    def manifest(self, chunk_sha256: dict[int, str] | None = None) -> dict:
        """The store's manifest, with the content hashes of the chunks stored (chunk id to SHA-256)."""
        return {
            "fingerprint": self.fingerprint,
            "robot_file": self.robot.source,
            "robot_name": self.robot.name,
            "robot_sha256": robot_digest(self.robot_text),
            "settings": self.settings.to_dict(),
            "code_version": code_version(),
            "poses": self.total,
            "chunks": self.chunks,
            "wrenchset": __version__,
            "chunk_sha256": {str(c): h for c, h in sorted((chunk_sha256 or {}).items())},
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
        It has no workspace region, the settings are invalid, or the robot is
        planar and an orientation has a roll or a yaw.
    """
    settings = settings or SweepSettings()
    text, source = read_robot_file(config)  # read once: the fingerprint hashes the text the robot comes from
    robot = robot_from_mapping(parse_robot_yaml(text, source), source=source)
    orientations = parse_orientations(settings.orientations)
    # refused here, before any work, as every pose of the sweep would be
    require_in_plane(robot, Poses(np.zeros_like(orientations), orientations), what="orientations")
    lattice = region_lattice(robot, settings.resolution)
    return SweepPlan(robot, text, settings, lattice, orientations)


def stored_settings(folder: str | Path) -> SweepSettings | None:
    """The settings of the sweep stored in a report folder, if any.

    Raises
    ------
    SweepError
        The folder's manifest cannot be read, or holds no valid settings.
    """
    store = ChunkStore(Path(folder) / "sweep")
    manifest = store.read_manifest()
    if manifest is None:
        return None
    try:
        return SweepSettings.from_dict(manifest.get("settings"))
    except SweepError as exc:
        raise SweepError(f"{store.manifest_path}: {exc}; delete {store.folder} to start the sweep again") from None


def _claim(store: ChunkStore, plan: SweepPlan) -> dict[int, str]:
    """Make ``store`` the plan's, or refuse when it holds another sweep; returns the content hashes
    of the chunks the manifest records (chunk id to SHA-256), which may be reused.
    """
    old = store.read_manifest()
    new = plan.manifest()
    if old is None:
        stale = store.discard_chunks()
        if stale:
            log.warning("%s: %d chunk file(s) but no manifest, so nothing says what they hold: not used "
                        "(deleted); computing every chunk", store.folder, stale)
        store.write_manifest(new)
        return {}
    if old.get("fingerprint") == new["fingerprint"]:
        return _recorded_hashes(old, plan.chunks)
    _refuse_another_sweep(store, old, new)
    stale = store.discard_chunks()
    log.warning("%s: the %d stored chunk(s) were computed by another version of the evaluation (%s; this is "
                "%s): not used (deleted); computing every chunk", store.folder, stale,
                str(old.get("code_version") or f"wrenchset {old.get('wrenchset')}")[:40], new["code_version"])
    store.write_manifest(new)
    return {}


def _refuse_another_sweep(store: ChunkStore, old: dict, new: dict) -> None:
    """Raise when the stored sweep ``old`` is of another robot file or of other settings than ``new``."""
    what = []
    if old.get("robot_file") != new["robot_file"] or old.get("robot_name") != new["robot_name"]:
        what.append(f"robot file {repr(old.get('robot_file'))[:60]} ({str(old.get('robot_name'))[:40]}), "
                    f"not {new['robot_file']!r} ({new['robot_name']})")
    elif old.get("robot_sha256", new["robot_sha256"]) != new["robot_sha256"]:
        what.append("the same robot file name, but its contents changed")
    stored = old.get("settings")
    if not isinstance(stored, dict):
        stored = {}
    diff = [f"{k} {repr(stored.get(k))[:30]} (asked: {v!r})" for k, v in new["settings"].items()
            if stored.get(k) != v]
    if diff:
        what.append("settings " + ", ".join(diff))
    if what:
        raise SweepError(f"{store.folder.parent}: holds the sweep of another robot or other settings: "
                         f"{'; '.join(what)}. Choose another output folder (--out), or delete "
                         f"{store.folder} to start this sweep there")


def _recorded_hashes(manifest: dict, chunks: int) -> dict[int, str]:
    """The manifest's content hashes of chunks ``0`` to ``chunks - 1`` (entries of another form are left
    out: their chunks are computed again).
    """
    recorded = manifest.get("chunk_sha256")
    hashes = {}
    for key, value in (recorded.items() if isinstance(recorded, dict) else ()):
        if isinstance(key, str) and key.isdigit() and int(key) < chunks and isinstance(value, str) \
                and re.fullmatch(r"[0-9a-f]{64}", value):
            hashes[int(key)] = value
    return hashes


def _verified_chunk(store: ChunkStore, plan: SweepPlan, chunk: int, hashes: dict[int, str]) -> StoredChunk:
    """The stored chunk ``chunk``, when it is the plan's: the bytes the manifest recorded, of this sweep,
    its poses (ids, positions and orientations) and the columns :func:`evaluate_poses` gives.

    Raises
    ------
    FileNotFoundError
        It is not stored.
    BadChunk
        It is not the plan's chunk (the message says why).
    """
    first, stop = plan.chunk_range(chunk)
    stored = store.read_chunk(chunk, sha256=hashes.get(chunk), fingerprint=plan.fingerprint, first=first, stop=stop)
    problem = check_columns(stored.columns, plan.robot.m, first, stop)
    if problem is None:
        poses = lattice_poses(plan.lattice, plan.orientations, first, stop)
        cols = stored.columns
        if not (np.array_equal(np.stack([cols[k] for k in ("x", "y", "z")], axis=1), poses.position)
                and np.array_equal(np.stack([cols[k] for k in ("roll", "pitch", "yaw")], axis=1), poses.rpy)):
            problem = "its positions or orientations are not the plan's poses"
    if problem is not None:
        raise BadChunk(problem)
    return stored


def _reusable(store: ChunkStore, plan: SweepPlan, hashes: dict[int, str]) -> list[int]:
    """The chunks stored and verified (:func:`_verified_chunk`); each other chunk file found is named in a
    warning, with why, and its hash dropped from ``hashes``.
    """
    reused = []
    for chunk in range(plan.chunks):
        try:
            _verified_chunk(store, plan, chunk, hashes)
        except FileNotFoundError:
            continue
        except BadChunk as exc:
            first, stop = plan.chunk_range(chunk)
            log.warning("%s: chunk %d (poses %d to %d): %s; computing it again", store.chunk_path(chunk), chunk,
                        first, stop - 1, exc)
            hashes.pop(chunk, None)
            continue
        reused.append(chunk)
    return reused


# --------------------------------------------------------------------------- chunk work
def compile_seconds() -> float:
    """[s] spent compiling wrenchset's kernels in this process so far (:func:`wrenchset._jit.compile_seconds`)."""
    from .._jit import compile_seconds as seconds  # here, not at the top: this module declares no kernel

    return seconds()


def _evaluate_chunk(robot: Robot, chunk: int, position: np.ndarray, rpy: np.ndarray, start: int, total: int,
                    samples: int):
    """The task a worker runs: evaluate one chunk; return its columns, its time [s]
    and the part of it spent compiling kernels [s].
    """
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


def _init_worker(threads: int, lifeline) -> None:
    """Set up a local worker process: its share of the cores, and its watch on the sweep's process.

    Ctrl-C reaches the workers too (a terminal signals the whole process group): they ignore it,
    and end when the sweep's process, which handles it, closes their lifeline.
    """
    from ..parallel import set_threads

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    set_threads(threads)
    threading.Thread(target=_exit_with_driver, args=(lifeline, os.getppid()), name="wrenchset-lifeline",
                     daemon=True).start()


def _exit_with_driver(lifeline, parent: int) -> None:
    """In a worker: end the process as soon as the process that runs the sweep closes its end of the
    ``lifeline`` pipe (it does when it stops) or dies (the system closes it then; a SIGKILL too),
    or when the worker's parent process changes (then it died, whatever holds the pipe).
    """
    try:
        while True:
            if lifeline.poll(_WATCH_SECONDS):
                lifeline.recv_bytes()  # nothing is ever sent: this raises EOFError once the end is closed
            elif os.getppid() != parent:
                break
    except (EOFError, OSError):
        pass
    os._exit(_ORPHANED_EXIT)


def _worker_main(conn, lifeline, threads: int) -> None:
    """A local worker process: evaluate the chunks that come on ``conn`` and send back each one's
    ``(True, result)``, or ``(False, exception)``, until ``conn`` is closed.
    """
    _init_worker(threads, lifeline)
    while True:
        try:
            args = conn.recv()
        except (EOFError, OSError):
            return
        try:
            reply = (True, _evaluate_chunk(*args))
        except Exception as exc:  # noqa: BLE001 - the driver raises it
            reply = (False, exc)
        try:
            conn.send(reply)
        except (EOFError, OSError):
            return
        except Exception as exc:  # noqa: BLE001 - pickling fails before anything is written
            conn.send((False, SweepError(f"a worker cannot send back its chunk: {_first_line(exc)}")))


def _run_serial(plan: SweepPlan, todo: list[int]) -> Generator[tuple, None, None]:
    for chunk in todo:
        yield _evaluate_chunk(*_chunk_args(plan, chunk))


@dataclass(eq=False)
class _LocalWorker:
    """A local worker process, the driver's end of its pipe, and the chunk it evaluates (None: idle)."""

    process: multiprocessing.process.BaseProcess
    conn: multiprocessing.connection.Connection
    chunk: int | None = None


def _run_local_pool(plan: SweepPlan, todo: list[int], workers: int) -> Generator[tuple, None, None]:
    """Chunks on ``workers`` local processes, one chunk at a time each; a worker that dies is replaced
    and its chunk computed again.

    Each worker has a pipe of its own to this process, so that one dying, even while it sends,
    leaves nothing half read.  Whenever the sweep stops (done, an exception, Ctrl-C, SIGTERM, the
    generator closed) the workers end at once, chunks in progress or not, and this process waits
    for them; should this process die, they end by themselves (:func:`_exit_with_driver`).
    """
    threads = max(1, (os.cpu_count() or 1) // workers)
    pending = list(todo)
    crashes: dict[int, int] = {}
    context = multiprocessing.get_context("spawn")  # numba's thread pools do not survive fork
    # The workers hold the reading end; this process alone holds the writing end, and never writes.
    lifeline, keep = context.Pipe(duplex=False)
    pool: list[_LocalWorker] = []

    def start() -> _LocalWorker:
        ours, theirs = context.Pipe()
        process = context.Process(target=_worker_main, args=(theirs, lifeline, threads),
                                  name="wrenchset-sweep-worker", daemon=True)
        process.start()
        theirs.close()
        worker = _LocalWorker(process, ours)
        pool.append(worker)
        return worker

    def hand_out(worker: _LocalWorker) -> None:
        if pending:
            worker.chunk = pending.pop(0)
            try:
                worker.conn.send(_chunk_args(plan, worker.chunk))
            except (BrokenPipeError, ConnectionResetError):
                pass  # it died: found below, with its chunk

    try:
        for _ in range(workers):
            hand_out(start())
        while True:
            busy = [w for w in pool if w.chunk is not None]
            if not busy:
                break
            ready = set(multiprocessing.connection.wait([w.conn for w in busy] + [w.process.sentinel for w in busy]))
            for worker in busy:
                if worker.conn not in ready and worker.process.sentinel not in ready:
                    continue
                try:
                    ok, result = worker.conn.recv()  # what it sent before it died is still read
                except (EOFError, OSError):
                    chunk = cast(int, worker.chunk)  # a busy worker's
                    worker.process.join()
                    worker.conn.close()
                    pool.remove(worker)
                    crashes[chunk] = crashes.get(chunk, 0) + 1
                    if crashes[chunk] >= _CRASH_RETRIES:
                        raise SweepError(f"chunk {chunk} (poses {plan.chunk_range(chunk)}) crashed its worker "
                                         f"{crashes[chunk]} times; the chunks finished so far are stored, and "
                                         "the same command resumes the sweep") from None
                    log.warning("a worker process died (exit status %s) on chunk %d; starting another, which "
                                "computes it again", worker.process.exitcode, chunk)
                    pending.insert(0, chunk)
                    hand_out(start())
                    continue
                if not ok:
                    raise result
                worker.chunk = None
                yield result
                hand_out(worker)
    finally:
        keep.close()  # every worker ends now, idle or not
        for worker in pool:
            worker.conn.close()
        for worker in pool:
            worker.process.join(_JOIN_SECONDS)
            if worker.process.exitcode is None:  # pragma: no cover - it ends at its closed lifeline
                worker.process.kill()
                worker.process.join()
        lifeline.close()


@contextlib.contextmanager
def _dask_client(address: str, workers: int):
    """A Dask client of the scheduler at ``address``, or of a new LocalCluster of ``workers`` processes
    (``"local"``), closed on leaving.

    Raises
    ------
    SweepError
        The scheduler cannot be reached (the message names the address and the cause).
    """
    from distributed import Client, LocalCluster

    if address == "local":
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        try:
            client = Client(cluster)
        except BaseException:
            cluster.close()
            raise
    else:
        cluster = None
        try:
            client = Client(address)
        except (OSError, TimeoutError, ValueError, TypeError) as exc:
            cause = _first_line(exc)
            root: BaseException = exc
            while (parent := root.__cause__ or root.__context__) is not None:
                root = parent
            if root is not exc and str(root).strip():
                cause += f" ({type(root).__name__}: {_first_line(root)})"
            raise SweepError(f"cannot reach a Dask scheduler at {address[:80]!r}: {cause}. Check the address "
                             "(tcp://HOST:PORT) and that the scheduler runs there, or use 'local' to start a "
                             "cluster on this machine") from None
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _first_line(exc: BaseException) -> str:
    """The first line of an exception's message, cut to 100 characters (its type's name when it has none)."""
    return (str(exc).strip().splitlines() or [type(exc).__name__])[0][:100]


def _run_dask(plan: SweepPlan, todo: list[int], client) -> Generator[tuple, None, None]:
    """Chunks as tasks of a Dask distributed cluster, through ``client``."""
    from distributed import as_completed

    robot = client.scatter(plan.robot, broadcast=True)
    futures = []
    for chunk in todo:
        args = _chunk_args(plan, chunk)
        futures.append(client.submit(_evaluate_chunk, robot, *args[1:], key=f"wrenchset-chunk-{chunk}-"
                                     f"{plan.fingerprint[:12]}", retries=2))
    for fut in as_completed(futures):
        yield fut.result()
        fut.release()


class _Interrupts:
    """While in it, SIGTERM raises KeyboardInterrupt as Ctrl-C (SIGINT) does, so that a sweep stopped
    by either keeps its finished chunks and ends its workers; inside :meth:`deferred` both wait until
    its end, so that a chunk is never stored without its hash recorded.  Only in the main thread
    (where Python runs signal handlers), and only for a signal at its default action (SIGINT at
    Python's): a program's own handlers are kept.
    """

    def __init__(self) -> None:
        self._previous: dict[int, Any] = {}
        self._deferring = 0
        self._pending: int | None = None

    def __enter__(self) -> _Interrupts:
        if threading.current_thread() is threading.main_thread():
            for signum, default in ((signal.SIGTERM, signal.SIG_DFL), (signal.SIGINT, signal.default_int_handler)):
                if signal.getsignal(signum) is default:
                    self._previous[signum] = signal.signal(signum, self._handle)
        return self

    def __exit__(self, *exc) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)

    def _handle(self, signum: int, frame) -> None:
        if self._deferring:
            self._pending = signum
            return
        raise KeyboardInterrupt(signal.Signals(signum).name)

    @contextlib.contextmanager
    def deferred(self):
        self._deferring += 1
        try:
            yield
        finally:
            self._deferring -= 1
        if self._pending is not None and not self._deferring:
            signum, self._pending = self._pending, None
            raise KeyboardInterrupt(signal.Signals(signum).name)


# --------------------------------------------------------------------------- driver
def run_sweep(plan: SweepPlan, out: str | Path, *, workers: int | None = None, dask: str | None = None,
              progress: Progress | None = None, gather: bool = True) -> SweepResult:
    """Run (or finish) a sweep into the report folder ``out``.

    Chunks already stored there by an earlier run of the same sweep are checked
    (the content hash the manifest recorded, the sweep's fingerprint and the pose
    range the chunk carries, its columns) and kept; a chunk file that fails a
    check is computed again, with a warning on this module's logger naming it and
    why.  Chunk files in a folder without a manifest are never used.  While the
    sweep runs in the main thread, SIGTERM stops it as Ctrl-C does: it raises
    KeyboardInterrupt, with the finished chunks stored and the worker processes
    ended.

    Parameters
    ----------
    plan
        From :func:`plan_sweep`.
    out
        Report folder; the chunks go to ``out/sweep``.
    workers : int, optional
        Local worker processes (default: one per core); 1 runs the chunks in
        this process.  With ``dask="local"``, the LocalCluster's workers.
    dask : str, optional
        Address of a Dask scheduler (``"tcp://host:8786"``) to run the chunks
        on, or ``"local"`` to start a LocalCluster.  It is reached before
        anything else is done.
    progress : callable, optional
        Called as ``progress(done, total)`` [poses] when chunks are stored.
    gather : bool
        Read the stored chunks back into ``result.columns`` (memory grows
        with the number of poses); False leaves ``columns`` empty, so that a
        sweep's memory is bounded by the chunk size.  Either way every chunk
        is checked again, and the pose ids of all of them must be the sweep's,
        each once.

    Raises
    ------
    SweepError
        ``out`` holds another sweep, a chunk keeps crashing its worker, the
        Dask scheduler cannot be reached, or a stored chunk changed while the
        sweep ran.
    MissingDependencyError
        ``dask`` is given and the [dask] extra is not installed.
    """
    if dask is not None:
        check_extra("dask", "a sweep on Dask (run_sweep(dask=...))")
    t0 = time.perf_counter()
    workers = workers or os.cpu_count() or 1
    with contextlib.ExitStack() as stack:
        interrupts = stack.enter_context(_Interrupts())
        client = stack.enter_context(_dask_client(dask, max(1, workers))) if dask is not None else None
        store = ChunkStore(Path(out) / "sweep")
        hashes = _claim(store, plan)
        reused = _reusable(store, plan, hashes)
        todo = [c for c in range(plan.chunks) if c not in set(reused)]
        done = sum(stop - start for start, stop in map(plan.chunk_range, reused))
        if progress is not None:
            progress(int(done), plan.total)
        if client is not None:
            stream = _run_dask(plan, todo, client)
        elif workers > 1 and len(todo) > 1:
            stream = _run_local_pool(plan, todo, min(workers, len(todo)))
        else:
            stream = _run_serial(plan, todo)
        computed = []
        with contextlib.closing(stream):
            for chunk, cols, seconds, compiled in stream:
                def record(digest: str, chunk: int = chunk) -> None:
                    hashes[chunk] = digest
                    store.write_manifest(plan.manifest(hashes))

                with interrupts.deferred():  # its hash recorded, then the file: a signal waits for both
                    store.write_chunk(chunk, cols, seconds, compiled, fingerprint=plan.fingerprint,
                                      first=plan.chunk_range(chunk)[0], record=record)
                computed.append(chunk)
                done += len(cols["pose"])
                if progress is not None:
                    progress(int(done), plan.total)
        columns, seconds, compiled = _gather(store, plan, hashes, gather)
    return SweepResult(plan, columns, sorted(computed), reused, time.perf_counter() - t0, seconds, compiled)


def _gather(store: ChunkStore, plan: SweepPlan, hashes: dict[int, str], load: bool
            ) -> tuple[dict[str, np.ndarray], float, float]:
    """The stored columns (when ``load``), and the chunks' compute and compile seconds summed.

    Every chunk is checked again (:func:`_verified_chunk`), and the pose ids of all of them
    (:func:`_check_pose_ids`).
    """
    parts, ids, seconds, compiled = [], [], 0.0, 0.0
    for c in range(plan.chunks):
        try:
            stored = _verified_chunk(store, plan, c, hashes)
        except (BadChunk, FileNotFoundError) as exc:
            why = "is gone" if isinstance(exc, FileNotFoundError) else f"changed: {exc}"
            raise SweepError(f"{store.chunk_path(c)}: chunk {c} {why}, after this run checked or stored it (is "
                             "another process writing to this folder?); run the same command again to "
                             "compute it anew") from None
        seconds += stored.seconds
        compiled += stored.compile_seconds
        ids.append(stored.columns["pose"])
        if load:
            parts.append(stored.columns)
    _check_pose_ids(np.concatenate(ids), plan.total, store)
    if not parts:
        return {}, seconds, compiled
    keys = list(parts[0])
    return {k: np.concatenate([p[k] for p in parts]) for k in keys}, seconds, compiled


def _check_pose_ids(ids: np.ndarray, total: int, store: ChunkStore) -> None:
    """Raise unless ``ids`` holds every pose id ``0`` to ``total - 1`` once (a guard against a bug of the
    sweep: each chunk's ids were checked before).
    """
    ids = np.asarray(ids, dtype=np.int64)
    inside = (ids >= 0) & (ids < total)
    counts = np.bincount(ids[inside], minlength=total)
    problems = []
    for what, bad in (("missing", np.flatnonzero(counts == 0)), ("repeated", np.flatnonzero(counts > 1)),
                      (f"outside 0 to {total - 1}", ids[~inside])):
        if bad.size:
            shown = ", ".join(map(str, bad[:5])) + (", ..." if bad.size > 5 else "")
            problems.append(f"{bad.size} {what} ({shown})")
    if problems:
        raise SweepError(f"{store.folder}: the gathered table is not the sweep's {total} poses once each: pose ids "
                         f"{'; '.join(problems)}. This is a bug of wrenchset; delete {store.folder} and run "
                         "again")
