"""Start-up costs a new user meets: the import, quick commands, first runs from an empty compile cache.

    .venv/bin/python benchmarks/bench_startup.py [--repeat 3] [--only NAMES] [--python PATH] [--root PATH]

Every figure is measured in a child process, as CPU seconds (user + sys of
the child and of the children it waited for, from ``getrusage(RUSAGE_CHILDREN)``
deltas) and wall seconds, beside ``python -c "import numpy"`` measured in the
same run.  The children run ``--python`` (default: this interpreter) in the
tree ``--root`` (default: the repository holding this script) with
``PYTHONPATH=<root>``, so that its package and its ``configs/`` are the ones
under test, and with ``NUMBA_CACHE_DIR`` set to a temporary folder (wrenchset
keys its compile cache under it, see ``wrenchset/_jit.py``): a fresh, empty one
for a cold run, else a warm one.  ``--only`` takes a comma list of:

* ``import``: ``python -c "import wrenchset"``.  Target: at most 0.3 s of CPU
  above ``import numpy``;
* ``help``, ``check``: ``python -m wrenchset --help`` and ``wrenchset check
  configs/suspended_8x6.yaml``.  Target: at most 0.5 s of CPU each;
  these three and the numpy line are medians over ``--repeat`` rounds that run
  them in turn, after a warm-up run of each (warm cache);
* ``distribute``, ``aws``, ``report``: the first run from an empty cache of
  ``wrenchset distribute configs/suspended_8x6.yaml --position 5 5 10 --json``,
  ``wrenchset aws configs/suspended_8x6.yaml --position 0 0 10 --json`` and
  ``wrenchset report configs/suspended_8x6.yaml --out DIR`` (a new DIR for
  every run, so that no stored chunk is reused), then the median of
  ``--repeat`` runs with the same, now warm, cache; the compile cost is the
  first run's CPU minus the warm runs'.  Targets on the compile cost: at most
  8 s (distribute), 10 s (aws), 20 s (report).  The cold report takes several
  minutes;
* ``planning``: a fresh process imports wrenchset, loads the robot and makes
  its first ``TensionSolver(robot).solve([5, 5, 10, 0, 0, 0])``, from an empty
  cache and then warm (median of ``--repeat``);
* ``warmup``: ``wrenchset warmup`` from an empty cache ("not available" when
  ``python -m wrenchset warmup --help`` fails), then in that cache each of the
  three commands above, its first run beside the median of ``--repeat`` more:
  warmup must leave nothing to compile (the first run's CPU is within 0.5 s +
  10 % of the warm runs').

By default all of them run.  A child that fails or runs over 15 minutes is
reported with the last lines of its stderr, and the benchmark goes on.  The
machine (cores, load average before and after), the Python, numba's version
and the tree under test are printed first.  The temporary folders are
removed at the end.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CONFIG = "configs/suspended_8x6.yaml"
TIMEOUT = 15 * 60  # [s] per child
NAMES = ("import", "help", "check", "distribute", "aws", "report", "planning", "warmup")
#: [s] of CPU: above ``import numpy`` (import), in all (help, check), of compilation (the others)
TARGETS = {"import": 0.3, "help": 0.5, "check": 0.5, "distribute": 8.0, "aws": 10.0, "report": 20.0}
#: a run after warmup compiles nothing when its CPU is within this of the warm runs': [s] + fraction
CLOSE = (0.5, 0.10)

_PLANNING = (
    "import wrenchset as ws\n"
    "from wrenchset.distribution import TensionSolver\n"
    f"robot = ws.load_robot({CONFIG!r})\n"
    "print(TensionSolver(robot).solve([5, 5, 10, 0, 0, 0]))\n"
)


@dataclass
class Run:
    cpu: float  # [s] user + sys of the child and its waited-for children
    wall: float  # [s]
    ok: bool
    stderr: str = ""
    why: str = ""  # the failure, when not ok
    stdout: str = ""


class Bench:
    """Runs the children: ``python`` in ``root``, with PYTHONPATH and NUMBA_CACHE_DIR set."""

    def __init__(self, python: str, root: Path, tmp: Path) -> None:
        self.python, self.root, self.tmp = python, root, tmp
        self._folders = 0

    def folder(self, name: str) -> Path:
        """A new, empty folder under the benchmark's temporary folder."""
        self._folders += 1
        path = self.tmp / f"{self._folders:02d}-{name}"
        path.mkdir()
        return path

    def run(self, args: list[str], cache: Path, timeout: float = TIMEOUT) -> Run:
        env = dict(os.environ)
        env["NUMBA_CACHE_DIR"] = str(cache)
        env["PYTHONPATH"] = os.pathsep.join([str(self.root)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        why = ""
        try:
            proc = subprocess.Popen([self.python, *args], cwd=self.root, env=env, stdin=subprocess.DEVNULL,
                                    stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
        except OSError as exc:
            return Run(0.0, 0.0, False, why=f"could not start: {exc}")
        try:
            out, err = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            try:
                os.killpg(proc.pid, signal.SIGKILL)  # the child and any worker it started
            except ProcessLookupError:
                pass
            out, err = proc.communicate()
            why = f"timed out after {timeout:.0f} s"
        wall = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        if not why and proc.returncode != 0:
            why = f"exit status {proc.returncode}"
        return Run(cpu, wall, not why, err.decode(errors="replace"), why, out.decode(errors="replace"))


def median_run(runs: list[Run]) -> Run | None:
    """Median CPU and wall of the runs that succeeded, None when none did."""
    good = [r for r in runs if r.ok]
    if not good:
        return None
    return Run(statistics.median(r.cpu for r in good), statistics.median(r.wall for r in good), True)


def failed(label: str, run: Run, lines: int = 12) -> None:
    print(f"  {label}: FAILED ({run.why}); last lines of its stderr:")
    tail = run.stderr.rstrip().splitlines()[-lines:] or ["(empty)"]
    for line in tail:
        print(f"      | {line}")


def row(name: str, run: Run | None, numpy: Run | None, note: str = "") -> None:
    """One figure: CPU and wall seconds, CPU above ``import numpy``'s, and a note."""
    if run is None:
        print(f"  {name:<52s} {'-':>8s} {'-':>8s} {'':>9s}  {note}")
        return
    above = f"{run.cpu - numpy.cpu:+9.2f}" if numpy is not None else f"{'-':>9s}"
    print(f"  {name:<52s} {run.cpu:8.2f} {run.wall:8.2f} {above}  {note}")


def header(title: str) -> None:
    print(f"\n{title}")
    print(f"  {'':<52s} {'CPU s':>8s} {'wall s':>8s} {'CPU-numpy':>9s}")


def verdict(value: float, target: float) -> str:
    return "met" if value <= target else "NOT met"


def command(name: str, out: Path | None = None) -> list[str]:
    if name == "distribute":
        return ["-m", "wrenchset", "distribute", CONFIG, "--position", "5", "5", "10", "--json"]
    if name == "aws":
        return ["-m", "wrenchset", "aws", CONFIG, "--position", "0", "0", "10", "--json"]
    if name == "report":
        return ["-m", "wrenchset", "report", CONFIG, "--out", str(out)]
    raise ValueError(name)


def mentions_compiling(run: Run) -> bool:
    return any("compiling" in line.lower() for line in run.stderr.splitlines())


def machine(bench: Bench) -> None:
    cores = os.cpu_count()
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else cores
    print(f"machine: {cores} cores ({usable} usable by this process), load average "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())} (1, 5, 15 min) before")
    probe = ("import sys, importlib.util, numba, numpy; "
             "print(sys.version.split()[0], numba.__version__, numpy.__version__, numba.config.NUMBA_NUM_THREADS, "
             "importlib.util.find_spec('wrenchset').origin)")
    run = bench.run(["-c", probe], bench.folder("probe"))
    if run.ok:
        py, nb, np_, threads, origin = run.stdout.split(maxsplit=4)
        print(f"python {py} ({bench.python}), numba {nb}, numpy {np_}, {threads} numba threads")
        print(f"wrenchset under test: {origin.strip()}")
    else:
        failed("probe of numba and wrenchset", run)
    try:
        rev = subprocess.run(["git", "-C", str(bench.root), "log", "-1", "--format=%h %s"], capture_output=True,
                             text=True, timeout=30).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(bench.root), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=30).stdout.strip()
        if rev:
            print(f"tree: {bench.root} at {rev[:90]}{' (with uncommitted changes)' if dirty else ''}")
    except (OSError, subprocess.SubprocessError):
        print(f"tree: {bench.root}")


def quick(bench: Bench, names: list[str], repeat: int) -> Run | None:
    """``import numpy`` and the selected quick figures, in turn in every round; returns numpy's median."""
    cases = {"numpy": ["-c", "import numpy"], "import": ["-c", "import wrenchset"],
             "help": ["-m", "wrenchset", "--help"], "check": ["-m", "wrenchset", "check", CONFIG]}
    cases = {k: v for k, v in cases.items() if k == "numpy" or k in names}
    warm = bench.folder("warm")
    runs: dict[str, list[Run]] = {k: [] for k in cases}
    for k, args in cases.items():  # warm-up, not timed: fills the warm cache and the file-system cache
        first = bench.run(args, warm)
        if not first.ok:
            runs[k].append(first)
    for _ in range(repeat):
        for k, args in cases.items():
            runs[k].append(bench.run(args, warm))
    numpy = median_run(runs["numpy"])
    header(f"import and quick commands (warm cache, medians of {repeat})")
    labels = {"numpy": 'python -c "import numpy" (the reference)', "import": 'python -c "import wrenchset"',
              "help": "wrenchset --help", "check": f"wrenchset check {CONFIG}"}
    for k in cases:
        for bad in (r for r in runs[k] if not r.ok):
            failed(labels[k], bad)
            break
        med = median_run(runs[k])
        note = ""
        if med is not None and k == "import" and numpy is not None:
            above = med.cpu - numpy.cpu
            note = f"target <= {TARGETS['import']:g} s CPU above numpy: {verdict(above, TARGETS['import'])}"
        elif med is not None and k in TARGETS:
            note = f"target <= {TARGETS[k]:g} s CPU: {verdict(med.cpu, TARGETS[k])}"
        row(labels[k], med, numpy, note)
    return numpy


def first_and_warm(bench: Bench, name: str, cache: Path, repeat: int) -> tuple[Run, list[Run]]:
    """The first run of a command in ``cache``, then the median of ``repeat`` more."""
    args = (lambda: command(name, bench.folder(f"{name}-out"))) if name == "report" else (lambda: command(name))
    first = bench.run(args(), cache)
    warm = [bench.run(args(), cache) for _ in range(repeat)] if first.ok else []
    return first, warm


def cold(bench: Bench, names: list[str], repeat: int, numpy: Run | None) -> None:
    label = {"distribute": "wrenchset distribute ... --position 5 5 10 --json",
             "aws": "wrenchset aws ... --position 0 0 10 --json", "report": f"wrenchset report {CONFIG}"}
    for name in (n for n in ("distribute", "aws", "report") if n in names):
        header(f"{label[name]}: from an empty compile cache, then warm (median of {repeat})")
        first, warm_runs = first_and_warm(bench, name, bench.folder(f"{name}-cold"), repeat)
        if not first.ok:
            failed("first run", first)
            row("first run, empty cache", None, numpy, "compile cost: n/a")
            continue
        for bad in (r for r in warm_runs if not r.ok):
            failed("warm run", bad)
            break
        warm = median_run(warm_runs)
        row("first run, empty cache", first, numpy)
        row("second run, warm cache", warm, numpy)
        if warm is None:
            row("compile cost = first - warm", None, None, "n/a")
            continue
        cost = first.cpu - warm.cpu
        print(f"  {'compile cost = first - warm (CPU)':<52s} {cost:8.2f} {first.wall - warm.wall:8.2f} {'':>9s}  "
              f"target <= {TARGETS[name]:g} s CPU: {verdict(cost, TARGETS[name])}")


def planning(bench: Bench, repeat: int, numpy: Run | None) -> None:
    header(f"planning: import, load the robot, first TensionSolver(robot).solve(pose) (warm: median of {repeat})")
    cache = bench.folder("planning-cold")
    first = bench.run(["-c", _PLANNING], cache)
    if not first.ok:
        failed("cold", first)
        return
    warm_runs = [bench.run(["-c", _PLANNING], cache) for _ in range(repeat)]
    for bad in (r for r in warm_runs if not r.ok):
        failed("warm", bad)
        break
    warm = median_run(warm_runs)
    row("fresh process, empty cache", first, numpy)
    row("fresh process, warm cache", warm, numpy)
    if warm is not None:
        print(f"  {'compile cost = cold - warm (CPU)':<52s} {first.cpu - warm.cpu:8.2f} "
              f"{first.wall - warm.wall:8.2f}")


def warmup(bench: Bench, repeat: int, numpy: Run | None) -> None:
    header("wrenchset warmup from an empty cache, then the three commands in that cache")
    probe = bench.run(["-m", "wrenchset", "warmup", "--help"], bench.folder("warmup-probe"))
    if not probe.ok:
        row("wrenchset warmup", None, numpy, f"not available (`python -m wrenchset warmup --help`: {probe.why})")
        return
    cache = bench.folder("warmup")
    run = bench.run(["-m", "wrenchset", "warmup"], cache)
    if not run.ok:
        failed("wrenchset warmup", run)
        return
    row("wrenchset warmup, empty cache", run, numpy)
    print(f"  after warmup, each command's first run beside the median of {repeat} more "
          f"(compiles nothing: within {CLOSE[0]:g} s + {CLOSE[1]:.0%} of CPU)")
    for name in ("distribute", "aws", "report"):
        first, warm_runs = first_and_warm(bench, name, cache, repeat)
        if not first.ok:
            failed(f"{name}, first run after warmup", first)
            continue
        for bad in (r for r in warm_runs if not r.ok):
            failed(f"{name}, warm run", bad)
            break
        warm = median_run(warm_runs)
        row(f"{name}: first run after warmup", first, numpy,
            "its stderr mentions compiling" if mentions_compiling(first) else "")
        if warm is None:
            continue
        excess = first.cpu - warm.cpu
        close = excess <= CLOSE[0] + CLOSE[1] * warm.cpu
        row(f"{name}: warm runs", warm, numpy,
            f"first - warm {excess:+.2f} s CPU: {'compiles nothing' if close else 'COMPILES (NOT met)'}")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs of each cheap figure, warm runs (median)")
    parser.add_argument("--only", metavar="NAMES", help=f"comma list among {','.join(NAMES)} (default all)")
    parser.add_argument("--python", default=sys.executable, help="interpreter of the children (default this one)")
    parser.add_argument("--root", type=Path, default=ROOT,
                        help="tree whose package and configs/ are measured (default this repository)")
    args = parser.parse_args(argv)
    names = list(NAMES) if not args.only else [n.strip() for n in args.only.split(",") if n.strip()]
    unknown = [n for n in names if n not in NAMES]
    if unknown:
        parser.error(f"--only: unknown {', '.join(unknown)} (choose among {', '.join(NAMES)})")
    if args.repeat < 1:
        parser.error("--repeat must be at least 1")
    root = args.root.resolve()
    if not (root / CONFIG).is_file():
        parser.error(f"--root {root}: no {CONFIG} there")

    tmp = Path(tempfile.mkdtemp(prefix="bench_startup-"))
    try:
        bench = Bench(args.python, root, tmp)
        machine(bench)
        start = time.perf_counter()
        numpy = quick(bench, names, args.repeat)
        cold(bench, names, args.repeat, numpy)
        if "planning" in names:
            planning(bench, args.repeat, numpy)
        if "warmup" in names:
            warmup(bench, args.repeat, numpy)
        print(f"\nload average {' '.join(f'{x:.2f}' for x in os.getloadavg())} (1, 5, 15 min) after; "
              f"{time.perf_counter() - start:.0f} s in all")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
