"""Compilation of wrenchset's numba kernels: the cache, its key, and what a user is told.

Every kernel is compiled with :func:`njit`, which is ``numba.njit`` with
``cache=True`` and ``error_model="numpy"``, and one difference: the compiled
code goes into a cache folder of wrenchset's own whose name holds a hash of
the sources of every kernel module (and of :mod:`wrenchset.status`, whose codes
the kernels read as constants) and the numba version,

    <base>/numba-<numba version>-<12 hex digits>/

with ``<base>`` the ``NUMBA_CACHE_DIR`` of the environment when it is set,
else ``$XDG_CACHE_HOME/wrenchset`` (``~/.cache/wrenchset``).  numba's own
check of a cached kernel looks only at the file that defines it, so a change
to a function it calls in another module would leave it stale; with the hash
in the folder's name, any change to any kernel module opens a new, empty
folder.  The folder lies in the user's cache, so a read-only install
(site-packages of a system Python, a wheel) caches like a clone.  The other
numba code of the process keeps its own ``numba.config.CACHE_DIR``: it is set
only while a kernel is declared.

A kernel that is not in the cache is compiled at its first call.  The
outermost such compilation is logged once, before it starts, on the logger
``wrenchset.jit`` at level INFO (the command line prints it on stderr); the
seconds spent compiling are added up in :func:`compile_seconds`.
``wrenchset warmup`` (:mod:`wrenchset.warmup`) compiles everything the shipped
commands use, ahead of time.

This module imports numba only when a kernel is declared, so that
:func:`cache_dir` costs no more than reading the kernel sources.
"""

from __future__ import annotations

import functools
import hashlib
import logging
import os
import re
import tempfile
import threading
import time
from collections.abc import Callable, Iterable
from importlib import metadata
from pathlib import Path
from typing import Any

__all__ = ["bound_call", "cache_dir", "compile_seconds", "kernel_sources", "njit", "source_digest"]

log = logging.getLogger("wrenchset.jit")

_PACKAGE = Path(__file__).resolve().parent
#: a module is a kernel module when it imports numba, or imports from this module at its top (a
#: module that only reads the cache's name there counts too: a recompilation, never a stale kernel)
_KERNEL_MARK = re.compile(rb"^(\s*import numba|from \.+_jit import )", re.MULTILINE)
#: modules without kernels whose integers the kernels read as constants (numba freezes a global
#: when it compiles): part of the cache's key, so that a changed code is never a stale kernel
FROZEN_CONSTANTS = ("status.py",)


def kernel_sources() -> list[Path]:
    """The package's modules that declare or call compiled kernels, sorted."""
    return sorted(p for p in _PACKAGE.rglob("*.py") if _KERNEL_MARK.search(p.read_bytes()))


def source_digest(paths: Iterable[Path]) -> str:
    """SHA-256 (hex) of modules of the package: each one's path in the package and its bytes, in the order given."""
    digest = hashlib.sha256()
    for path in paths:
        digest.update(path.relative_to(_PACKAGE).as_posix().encode())
        digest.update(b"\0")
        digest.update(path.read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()


@functools.lru_cache(maxsize=1)
def cache_dir() -> Path:
    """The folder of the compiled kernels of this version of the sources (see the module notes)."""
    try:
        numba_version = metadata.version("numba")
    except metadata.PackageNotFoundError:  # pragma: no cover - numba is a dependency
        numba_version = "unknown"
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "wrenchset")
    sources = kernel_sources() + [_PACKAGE / name for name in FROZEN_CONSTANTS]
    name = f"numba-{numba_version}-{source_digest(sources)[:12]}"
    folder = Path(base) / name
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        # numba would otherwise fall back, silently, to a __pycache__ beside the sources, whose
        # check sees no change in another module: a folder of the same key elsewhere instead
        fallback = Path(tempfile.gettempdir()) / f"wrenchset-{_user()}" / name
        log.warning("cannot write the kernel cache %s (%s); using %s", folder, exc.strerror or exc, fallback)
        fallback.mkdir(parents=True, exist_ok=True)
        folder = fallback
    return folder


def _user() -> str:
    try:
        return str(os.getuid())
    except AttributeError:  # pragma: no cover - not on POSIX
        return os.environ.get("USERNAME", "user")


def njit(function: Callable | None = None, **options: Any) -> Any:
    """``numba.njit(cache=True, error_model="numpy", **options)``, cached in :func:`cache_dir`.

    Used as ``@njit`` or ``@njit(nogil=True)``; ``function`` may also be a
    dispatcher, whose Python function is then compiled anew with ``options``.
    """
    if function is None:
        return functools.partial(njit, **options)
    import numba

    _listen()
    function = getattr(function, "py_func", function)
    if numba.config.DISABLE_JIT:
        return function
    config = numba.config
    folder = str(cache_dir())
    # numba's cache locator reads the folder when the dispatcher is made, and keeps it; the lock keeps
    # two threads that import kernel modules at once from restoring each other's setting
    with _lock:
        previous = config.CACHE_DIR
        config.CACHE_DIR = folder
        try:
            dispatcher = _dispatcher_class()(py_func=function, locals={},
                                             targetoptions={"nopython": True, "error_model": "numpy", **options})
            dispatcher.enable_caching()
        finally:
            config.CACHE_DIR = previous
    return dispatcher


@functools.lru_cache(maxsize=1)
def _dispatcher_class() -> type:
    """numba's CPU dispatcher, compiling a kernel called from another for the plain types of its
    arguments.

    numba types a constant argument (``f(x, 0)``, or a variable that only
    ever holds 0) as that literal value and compiles the callee once for
    each literal it meets: one kernel was compiled five times for one
    command.  A literal compiled in gains nothing here that the optimiser
    does not find itself once the callee is linked into its caller.
    """
    from numba.core import types
    from numba.core.registry import CPUDispatcher

    _listen()  # a kernel unpickled in a worker process compiles before any njit call there

    class Dispatcher(CPUDispatcher):
        def get_call_template(self, args, kws):
            return super().get_call_template(tuple(types.unliteral(a) for a in args),
                                             {k: types.unliteral(v) for k, v in kws.items()})

    Dispatcher.__name__ = Dispatcher.__qualname__ = "KernelDispatcher"
    Dispatcher.__module__ = __name__
    return Dispatcher


def __getattr__(name: str) -> Any:
    # pickle finds the dispatcher class by name (a kernel sent to a worker process)
    if name == "KernelDispatcher":
        return _dispatcher_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def bound_call(kernel: Any, args: tuple) -> Callable:
    """The compiled ``kernel`` for the types of ``args``, to be called without numba's type dispatch
    (a few microseconds saved a call: the arguments of later calls must have the same types).
    The kernel itself where there is no such overload (``NUMBA_DISABLE_JIT=1``).
    """
    import numba

    kernel(*args)  # compiles it, or loads it from the cache
    try:
        return kernel.get_overload(tuple(numba.typeof(a) for a in args))
    except (AttributeError, KeyError):
        return kernel


def compile_seconds() -> float:
    """Seconds [s] spent so far in this process compiling wrenchset's kernels (wall time, all threads)."""
    return _listener.seconds if _listener is not None else 0.0


class _CompileTimer:
    """Logs the first of a nest of compilations of wrenchset kernels, and times the nest."""

    def __init__(self) -> None:
        self.seconds = 0.0
        self.told = False
        self._local = threading.local()

    def on_start(self, event: Any) -> None:
        local = self._local
        depth = getattr(local, "depth", 0)
        local.depth = depth + 1
        if depth == 0:
            local.start = time.perf_counter()
            local.ours = _is_ours(event)
            if local.ours:
                # one line per process at INFO: a command compiles several kernels in a row
                level = logging.DEBUG if self.told else logging.INFO
                self.told = True
                log.log(level, "compiling %s, once (a command's kernels take %s of CPU; `wrenchset warmup` "
                        "compiles them all ahead)", _describe(event), _EXPECTED)

    def on_end(self, event: Any) -> None:
        local = self._local
        depth = getattr(local, "depth", 0)
        if depth == 0:  # a compilation that started before this listener was registered
            return
        local.depth = depth - 1
        if local.depth == 0 and local.ours:
            elapsed = time.perf_counter() - local.start
            self.seconds += elapsed
            function = event.data["dispatcher"].py_func
            log.debug("compiled %s.%s in %.1f s", function.__module__, function.__name__, elapsed)


#: what a command's kernels cost to compile, from ``benchmarks/bench_startup.py`` on 2 cores
_EXPECTED = "20 to 60 s"

_listener: _CompileTimer | None = None
_lock = threading.RLock()


def _listen() -> None:
    global _listener
    if _listener is not None:
        return
    with _lock:
        if _listener is not None:
            return
        from numba.core import event

        class Listener(_CompileTimer, event.Listener):
            pass

        listener = Listener()
        event.register("numba:compile", listener)
        _listener = listener


def _is_ours(event: Any) -> bool:
    function = getattr(event.data.get("dispatcher"), "py_func", None)
    return getattr(function, "__module__", "").startswith("wrenchset")


def _describe(event: Any) -> str:
    function = event.data["dispatcher"].py_func
    module = function.__module__.removeprefix("wrenchset.")
    label = _LABELS.get(module.split(".")[0], "wrenchset's kernels")
    return label


_LABELS = {
    "distribution": "the tension-distribution kernels",
    "aws": "the available-wrench-set kernels",
    "bounds": "the cable-force bound kernels",
    "statics": "the statics kernels",
    "cables": "the cable-model kernels",
    "geometry": "the geometry kernels",
    "poses": "the pose kernels",
    "sweep": "the workspace-sweep kernels",
}
