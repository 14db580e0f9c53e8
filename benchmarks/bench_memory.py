"""Peak memory of one batch call of the library, per pose, against the size of its result.

Each call runs in its own process (``--calls`` picks them), first on 10 poses so that the
compiled kernels are loaded, then on the whole batch; the figure is the growth of the
process's peak resident memory during the batch call, from ``getrusage``.

    .venv/bin/python benchmarks/bench_memory.py [--poses 1000000] [--calls distribute statics margin catenary]

``distribute`` and ``margin`` use the 8-cable ``configs/suspended_8x6.yaml``, ``statics`` the
parabolic statics of ``configs/robocrane_6x6.yaml`` and ``catenary`` (not run by default: it is
the slowest) its elastic-catenary statics; poses are uniform in a box inside the
workspace, zero orientation.
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CALLS = ("distribute", "statics", "margin", "catenary")
DEFAULT_CALLS = ("distribute", "statics", "margin")


def _result_bytes(obj, seen: set[int]) -> int:
    """Bytes of the numpy arrays reachable from ``obj`` through attributes (each array once)."""
    if id(obj) in seen:
        return 0
    seen.add(id(obj))
    if isinstance(obj, np.ndarray):
        return obj.nbytes
    return sum(_result_bytes(v, seen) for v in (getattr(obj, "__dict__", None) or {}).values())


def measure(call: str, poses: int) -> str:
    import wrenchset as ws
    from wrenchset.aws import capacity_margin

    square = call in ("statics", "catenary")
    config = "robocrane_6x6.yaml" if square else "suspended_8x6.yaml"
    robot = ws.load_robot(ROOT / "configs" / config)
    lo, hi = ([-2, -2, 0.5], [2, 2, 4.5]) if square else ([-10, -8, 4], [10, 8, 18])
    position = np.random.default_rng(0).uniform(lo, hi, (poses, 3))
    run = {"distribute": lambda p: ws.distribute(robot, p, payload=100),
           "statics": lambda p: ws.solve_statics(robot, p, model="parabolic", payload=100),
           "margin": lambda p: capacity_margin(robot, p),
           "catenary": lambda p: ws.solve_statics(robot, p, model="elastic-catenary", payload=100)}[call]
    run(position[:10])
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # [kB]
    result = run(position)
    grown = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) * 1024
    kept = _result_bytes(result, set())
    return (f"{call:<10} {poses:>10,} poses: peak +{grown / 1e6:7.0f} MB ({grown / poses:5.0f} B/pose), "
            f"of which the result {kept / 1e6:6.0f} MB ({kept / poses:5.0f} B/pose)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=1_000_000)
    parser.add_argument("--calls", nargs="+", choices=CALLS, default=list(DEFAULT_CALLS))
    parser.add_argument("--one", choices=CALLS, help=argparse.SUPPRESS)  # the child process
    args = parser.parse_args()
    if args.one:
        print(measure(args.one, args.poses), flush=True)
        return
    for call in args.calls:
        subprocess.run([sys.executable, __file__, "--one", call, "--poses", str(args.poses)], check=True)


if __name__ == "__main__":
    main()
