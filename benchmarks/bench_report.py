"""Sweep throughput and peak memory of ``wrenchset report`` sweeps.

    .venv/bin/python benchmarks/bench_report.py [--sizes 1e4,1e5,1e6] [--repeat 3]

For each size, a fresh process sweeps the 8-cable robot's workspace box on a
lattice of about that many poses, without the elastic-catenary sample, and
prints two rows:

* ``core``: per pose, the capacity margin and feasibility of the whole
  required wrench set (payload range, disturbances) and one min-norm tension
  distribution (heaviest payload), chunk by chunk;
* ``sweep``: the report's whole per-pose evaluation (the core, plus the
  massless verdict and the distribution at the lightest payload) through
  :func:`wrenchset.sweep.run_sweep`, chunks stored to disk as they finish,
  in this process (``workers=1``: numba uses every core) or on local worker
  processes.

Throughput is the median over ``--repeat`` runs in the same process after a
warm-up; the peak resident memory is the process's (and, for worker runs, its
largest worker's), which should follow the chunk size, not the number of poses.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "configs" / "suspended_8x6.yaml"


def _resolution_for(poses: float) -> int:
    return max(2, int(round(poses ** (1 / 3))))


def _child(size: float, repeat: int, chunk: int, workers: int) -> dict:
    from wrenchset.aws import capacity_margin
    from wrenchset.distribution import distribute
    from wrenchset.robot import load_robot
    from wrenchset.sweep import SweepSettings, plan_sweep, run_sweep
    from wrenchset.workspace import lattice_poses

    robot = load_robot(CONFIG)
    settings = SweepSettings(resolution=_resolution_for(size), chunk_size=chunk, elastic_samples=0)
    plan = plan_sweep(CONFIG, settings)

    def core():
        for c in range(plan.chunks):
            poses = lattice_poses(plan.lattice, plan.orientations, *plan.chunk_range(c))
            capacity_margin(robot, poses)
            distribute(robot, poses, payload=robot.payload_max, objective="min-norm")

    def sweep():
        with tempfile.TemporaryDirectory() as tmp:
            run_sweep(plan, tmp, workers=workers, gather=False)

    out = {"poses": plan.total, "chunk": chunk, "workers": workers}
    warm = lattice_poses(plan.lattice, plan.orientations, 0, min(plan.total, 1000))
    capacity_margin(robot, warm)
    distribute(robot, warm, payload=robot.payload_max, objective="min-norm")
    for name, fn in (("core", core), ("sweep", sweep)):
        times = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            fn()
            times.append(time.perf_counter() - t0)
        out[name] = float(np.median(times))
    out["rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    out["worker_rss_mb"] = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1e4,1e5,1e6", help="approximate numbers of poses")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--chunk", type=int, default=20_000, help="poses per chunk")
    parser.add_argument("--workers", type=int, default=1, help="sweep worker processes (1: in process)")
    parser.add_argument("--child", type=float, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child is not None:
        print(json.dumps(_child(args.child, args.repeat, args.chunk, args.workers)))
        return
    print(f"robot {CONFIG.name}, chunk {args.chunk} poses, {args.workers} sweep worker(s), "
          f"median of {args.repeat}")
    print(f"{'poses':>9} {'core [s]':>9} {'core poses/s':>13} {'sweep [s]':>10} {'sweep poses/s':>14} "
          f"{'peak RSS [MB]':>14} {'worker RSS [MB]':>16}")
    for size in (float(s) for s in args.sizes.split(",")):
        proc = subprocess.run([sys.executable, __file__, "--child", str(size), "--repeat", str(args.repeat),
                               "--chunk", str(args.chunk), "--workers", str(args.workers)],
                              capture_output=True, text=True, check=True)
        r = json.loads(proc.stdout.strip().splitlines()[-1])
        print(f"{r['poses']:>9,} {r['core']:>9.3f} {r['poses'] / r['core']:>13,.0f} {r['sweep']:>10.3f} "
              f"{r['poses'] / r['sweep']:>14,.0f} {r['rss_mb']:>14.0f} {r['worker_rss_mb']:>16.0f}")


if __name__ == "__main__":
    main()
