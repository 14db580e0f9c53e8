"""Speed of the square statics of the Robocrane 6-6 robot, per cable model.

Poses are drawn uniformly in the robot's cylindrical workspace (zero
orientation, payload uniform between its bounds).  Each model is first run on
a small batch so that compilation (or loading numba's cache) is not timed;
the figures are medians over ``--repeat`` runs on the full batch.

    .venv/bin/python benchmarks/bench_statics.py [--repeat 5] [--linear 1000000] [--catenary 10000]

Targets: parabolic statics of 10^6 poses in at most 1 s, elastic catenary of
10^4 poses in at most 1 s (at least 10,000 poses/s).
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numba
import numpy as np

import wrenchset as ws

ROOT = Path(__file__).resolve().parents[1]
TARGETS = {"parabolic": (10**6, 1.0), "elastic-catenary": (10**4, 1.0)}  # (poses, at most [s])


def workspace_poses(robot: ws.Robot, count: int, seed: int = 0) -> tuple[ws.Poses, np.ndarray]:
    rng = np.random.default_rng(seed)
    region = robot.workspace
    angle = rng.uniform(0.0, 2.0 * np.pi, count)
    radius = region.radius * np.sqrt(rng.uniform(0.0, 1.0, count))
    z0, z1 = region.z_range
    position = np.column_stack([region.center[0] + radius * np.cos(angle),
                                region.center[1] + radius * np.sin(angle), rng.uniform(z0, z1, count)])
    return ws.as_poses(position), rng.uniform(robot.payload_min, robot.payload_max, count)


def time_model(robot, model, poses, payload, repeat):
    ws.solve_statics(robot, poses[:8], model=model, payload=payload[:8])  # compile / load the cache
    ws.solve_statics(robot, poses[:2048], model=model, payload=payload[:2048])  # start the thread pool
    seconds, cpu = [], []
    for _ in range(repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        result = ws.solve_statics(robot, poses, model=model, payload=payload)
        seconds.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return np.array(seconds), float(np.median(cpu)), result


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--linear", type=int, default=10**6, help="poses for massless and parabolic")
    parser.add_argument("--catenary", type=int, default=10**4, help="poses for both catenaries")
    parser.add_argument("--config", default=str(ROOT / "configs" / "robocrane_6x6.yaml"))
    args = parser.parse_args(argv)

    robot = ws.load_robot(args.config)
    print(f"robot {robot.name}, {numba.get_num_threads()} numba threads ({numba.threading_layer()} after the "
          f"first kernel), {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}")
    header = (f"{'model':<18}{'poses':>9}{'median s':>10}{'min s':>8}{'max s':>8}{'cpu s':>7}{'poses/s':>12}"
              f"{'us/pose':>9}{'ok %':>7}{'Newton it':>11}{'target s':>10}{'met':>5}")
    print(header)
    print("-" * len(header))
    per_pose = {}
    for model, count in (("massless", args.linear), ("parabolic", args.linear),
                         ("catenary", args.catenary), ("elastic-catenary", args.catenary)):
        poses, payload = workspace_poses(robot, count)
        seconds, cpu, result = time_model(robot, model, poses, payload, args.repeat)
        med = float(np.median(seconds))
        per_pose[model] = med / count
        iters = result.iterations
        newton = f"{iters.mean():.2f}/{iters.max()}" if iters.max() else "-"
        size, target = TARGETS.get(model, (None, None))
        met = "-" if count != size else ("yes" if med <= target else "NO")
        print(f"{model:<18}{count:>9}{med:>10.3f}{seconds.min():>8.3f}{seconds.max():>8.3f}{cpu:>7.2f}"
              f"{count / med:>12.3g}"
              f"{1e6 * med / count:>9.3f}{100 * result.ok.mean():>7.1f}{newton:>11}"
              f"{'' if count != size else f'{target:.1f}':>10}{met:>5}")
    print(f"elastic catenary / parabolic time per pose: {per_pose['elastic-catenary'] / per_pose['parabolic']:.0f}x")
    print("median/min/max s: wall-clock seconds per call (medians over the runs); cpu s: median process CPU "
          "seconds (all threads; on an idle machine the wall time of a parallel run is about cpu s / threads).")
    print("Newton it: mean/max iterations from the parabolic start.")


if __name__ == "__main__":
    main()
