"""Sweep throughput, peak memory and report writing of ``wrenchset report``.

    .venv/bin/python benchmarks/bench_report.py [--sizes 1e4,1e5,1e6] [--report-sizes 1e4,1e5]
                                                [--repeat 3] [--workers 1]

For each size, a fresh process sweeps the 8-cable robot's workspace box on a
lattice of about that many poses, without the elastic-catenary sample, and
prints two timings:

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

At the ``--report-sizes``, the same process then times the report as
``wrenchset report`` makes it (with the default elastic sample): the sweep
with its table read back (``run_sweep(..., gather=True)``) and
``write_workspace_report`` (every output: tables, maps, meshes, HTML,
summaries), each the median of ``--repeat`` runs after a first one (whose
writing, which imports the plotting and table libraries, is printed too),
and their ratio, against the target: writing at most a third of the sweep's
time at 10^5 poses.  At the largest of them it then times each part of the
writing alone (the Arrow table, the CSV, the Parquet file, the summary, the
maps, the meshes, plotly.js), wall and CPU, medians of ``--repeat``.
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


def _parts(result, folder: Path, repeat: int) -> dict[str, list[float]]:
    """Median wall and CPU time [s] of each part of the writing, run alone, one after the other
    (the report runs the tables and plotly.js on other threads while it draws the maps).
    """
    from wrenchset._jit import cache_dir
    from wrenchset.report.figures import DEFAULT_DPI
    from wrenchset.report.html import packed_plotlyjs
    from wrenchset.report.summary import position_aggregates, summarize
    from wrenchset.report.tables import arrow_table, write_csv, write_parquet
    from wrenchset.report.workspace_report import _aws_meshes, _export, _maps, feasible_boundary_mesh

    table = arrow_table(result.columns)
    per_point = position_aggregates(result)
    summary = summarize(result)

    def meshes():
        boundary = feasible_boundary_mesh(result.plan.lattice, per_point["feasible"])
        if boundary is not None:
            _export(boundary, folder, "workspace")
        for label, mesh in _aws_meshes(result, summary, []):
            _export(mesh, folder, f"aws-{label}")

    parts = {
        "Arrow table of the columns": lambda: arrow_table(result.columns),
        "poses.csv": lambda: write_csv(table, folder / "poses.csv"),
        "poses.parquet": lambda: write_parquet(table, folder / "poses.parquet"),
        "summary and per-point aggregates": lambda: (summarize(result), position_aggregates(result)),
        "maps": lambda: _maps(result, per_point, folder, None, DEFAULT_DPI),
        "meshes (workspace boundary, AWS views)": meshes,
        "plotly.js, packed (from the cache)": lambda: packed_plotlyjs(cache_dir().parent),
    }
    out = {}
    for name, fn in parts.items():
        fn()
        wall, cpu = [], []
        for _ in range(repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            fn()
            wall.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
        out[name] = [float(np.median(wall)), float(np.median(cpu))]
    return out


def _report_times(plan, repeat: int, workers: int) -> dict:
    """Median wall times [s] of the report's sweep and of its writing, and
    the writing's CPU time [s] (every thread), after a first run; then the
    parts of the writing one by one.
    """
    from wrenchset.report.workspace_report import write_workspace_report
    from wrenchset.sweep import run_sweep

    sweep, write, cpu = [], [], []
    for i in range(repeat + 1):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            result = run_sweep(plan, tmp, workers=workers)
            t1, c1 = time.perf_counter(), time.process_time()
            write_workspace_report(result, tmp)
            t2, c2 = time.perf_counter(), time.process_time()
            if i == repeat:
                with tempfile.TemporaryDirectory() as parts_dir:
                    parts = _parts(result, Path(parts_dir), repeat)
        if i == 0:
            first = t2 - t1
            continue
        sweep.append(t1 - t0)
        write.append(t2 - t1)
        cpu.append(c2 - c1)
    return {"report_sweep": float(np.median(sweep)), "report_write": float(np.median(write)),
            "report_write_cpu": float(np.median(cpu)), "report_first_write": first, "report_parts": parts}


def _child(size: float, repeat: int, chunk: int, workers: int, report: bool) -> dict:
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
    if report:
        out.update(_report_times(plan_sweep(CONFIG, SweepSettings(resolution=settings.resolution,
                                                                  chunk_size=chunk)), repeat, workers))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1e4,1e5,1e6", help="approximate numbers of poses")
    parser.add_argument("--report-sizes", default="1e4,1e5",
                        help="of these sizes, those where the report's writing is timed too")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--chunk", type=int, default=20_000, help="poses per chunk")
    parser.add_argument("--workers", type=int, default=1, help="sweep worker processes (1: in process)")
    parser.add_argument("--child", type=float, help=argparse.SUPPRESS)
    parser.add_argument("--child-report", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child is not None:
        print(json.dumps(_child(args.child, args.repeat, args.chunk, args.workers, args.child_report)))
        return
    report_sizes = {float(s) for s in args.report_sizes.split(",") if s}
    print(f"robot {CONFIG.name}, chunk {args.chunk} poses, {args.workers} sweep worker(s), "
          f"median of {args.repeat}")
    print(f"{'poses':>9} {'core [s]':>9} {'core poses/s':>13} {'sweep [s]':>10} {'sweep poses/s':>14} "
          f"{'peak RSS [MB]':>14} {'worker RSS [MB]':>16}")
    reports = []
    for size in (float(s) for s in args.sizes.split(",")):
        command = [sys.executable, __file__, "--child", str(size), "--repeat", str(args.repeat),
                   "--chunk", str(args.chunk), "--workers", str(args.workers)]
        if size in report_sizes:
            command.append("--child-report")
        proc = subprocess.run(command, capture_output=True, text=True, check=True)
        r = json.loads(proc.stdout.strip().splitlines()[-1])
        print(f"{r['poses']:>9,} {r['core']:>9.3f} {r['poses'] / r['core']:>13,.0f} {r['sweep']:>10.3f} "
              f"{r['poses'] / r['sweep']:>14,.0f} {r['rss_mb']:>14.0f} {r['worker_rss_mb']:>16.0f}", flush=True)
        if "report_write" in r:
            reports.append((size, r))
    if not reports:
        return
    print(f"\nreport: sweep with its table read back, then every output written; median of {args.repeat} "
          "after a first run")
    print(f"{'poses':>9} {'sweep [s]':>10} {'write [s]':>10} {'write CPU [s]':>14} {'first write [s]':>16} "
          f"{'write/sweep':>12}  target: write <= 1/3 of the sweep at 10^5 poses")
    for size, r in reports:
        ratio = r["report_write"] / r["report_sweep"]
        verdict = ("met" if ratio <= 1 / 3 else "NOT met") if size == 1e5 else "-"
        print(f"{r['poses']:>9,} {r['report_sweep']:>10.3f} {r['report_write']:>10.3f} "
              f"{r['report_write_cpu']:>14.3f} {r['report_first_write']:>16.3f} {ratio:>12.2f}  {verdict}")
    size, r = reports[-1]
    print(f"\nparts of the writing at {r['poses']:,} poses, each alone, median of {args.repeat}")
    print(f"{'part':<40s} {'wall [s]':>9s} {'CPU [s]':>9s}")
    for name, (wall, cpu) in r["report_parts"].items():
        print(f"{name:<40s} {wall:>9.3f} {cpu:>9.3f}")


if __name__ == "__main__":
    main()
