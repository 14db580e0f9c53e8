"""Speed of the available wrench set, side by side with pycapacity.

Run:  .venv/bin/python benchmarks/bench_aws.py [--repeat N] [--poses P8 P12]

1. One pose from Python: ``available_wrench_set`` (geometry, W_u, f_cab, force
   bounds), its facets and vertices, and one 3-D mesh (the force slice at zero
   moment; the force projection beside it), for the 8-cable robot
   ``configs/suspended_8x6.yaml`` and a 12-cable robot built here.  Beside it,
   pycapacity's hyperplane shifting (``hyper_plane_shift_method``) on the same
   W_u and chord-force bounds: its facets alone, no offset, no vertices.
   Targets: 1 ms (m = 8), 10 ms (m = 12).
2. Capacity margin of the robot's default required set, batched over random
   poses of the workspace box (``capacity_margin``, one compiled kernel).
   Targets: 500,000 poses/s (m = 8), 20,000 poses/s (m = 12).

Every figure is a median over repeats, after a warm-up call (JIT compile,
caches); the pycapacity column is measured in the same run.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
import yaml

import wrenchset as ws
from wrenchset.aws import available_wrench_set, capacity_margin, force_projection, force_slice

ROOT = Path(__file__).resolve().parents[1]
MASTS = [(20.0, 15.0), (-20.0, 15.0), (-20.0, -15.0), (20.0, -15.0)]


def suspended_8() -> ws.Robot:
    return ws.load_robot(ROOT / "configs" / "suspended_8x6.yaml")


def suspended_12() -> ws.Robot:
    """The 8-cable robot with a third winch on each mast, 1 m below the others,
    pulling the platform's bottom corner on its own side (0.5 m below the
    centre of mass), so that the platform is also held from below its centre."""
    data = yaml.safe_load((ROOT / "configs" / "suspended_8x6.yaml").read_text())
    data["cable"]["axial_stiffness"] = float(data["cable"]["axial_stiffness"])  # YAML 1.1 reads 1.131e7 as text
    data["name"] = "suspended-12x6"
    for k, (x, y) in enumerate(MASTS):
        data["cables"].append({"name": f"M{k + 1}-3", "anchor": [x, y, 24.0],
                               "attachment": [0.8 * np.sign(x), 0.6 * np.sign(y), -0.5]})
    return ws.robot_from_mapping(data, source="<bench 12-cable>")


def median_time(fn, repeat: int) -> float:
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def polytope(robot: ws.Robot, position):
    aws = available_wrench_set(robot, position)
    aws.normals, aws.offsets, aws.vertices  # noqa: B018 - computed on first use
    return aws


def one_pose(robot: ws.Robot, position, view: str):
    def run():
        aws = polytope(robot, position)
        return force_slice(aws) if view == "slice" else force_projection(aws)
    return run


def pycapacity_facets(robot: ws.Robot, position):
    from pycapacity.algorithms import hyper_plane_shift_method

    aws = available_wrench_set(robot, position)
    W, lo, hi = aws.wrench_matrix, aws.t_min, aws.t_max
    return lambda: hyper_plane_shift_method(W, lo, hi)


def workspace_poses(robot: ws.Robot, count: int, seed: int = 0) -> np.ndarray:
    lo, hi = robot.workspace.bounds
    return np.random.default_rng(seed).uniform(lo, hi, size=(count, 3))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=200, help="repeats of the one-pose timings")
    parser.add_argument("--poses", type=int, nargs=2, default=(400_000, 40_000), metavar=("P8", "P12"),
                        help="batch sizes of the margin timings")
    args = parser.parse_args()
    robots = [(suspended_8(), args.poses[0], 1e-3, 500_000), (suspended_12(), args.poses[1], 1e-2, 20_000)]
    centre = [0.0, 0.0, 10.0]
    print(f"machine: {os.cpu_count()} cores, numba threads {ws.aws.kernels.nb.get_num_threads()}")
    print()
    print("one pose at (0, 0, 10) m from Python, median of "
          f"{args.repeat} [ms]: the AWS with its facets and vertices, each 3-D mesh from it, and the total")
    head = (f"{'robot':16} {'m':>3} {'facets':>6} {'verts':>6} {'AWS':>8} {'slice':>8} {'proj.':>8} "
            f"{'total':>8} {'pycapacity':>11} {'ratio':>6} {'target':>7}")
    print(head)
    print("-" * len(head))
    for robot, _, target, _ in robots:
        aws = polytope(robot, centre)
        t_aws = median_time(lambda: polytope(robot, centre), args.repeat)
        t_slice = median_time(lambda: force_slice(aws), args.repeat)
        t_proj = median_time(lambda: force_projection(aws), args.repeat)
        t_total = median_time(one_pose(robot, centre, "slice"), args.repeat)
        t_pyc = median_time(pycapacity_facets(robot, centre), max(5, args.repeat // 10))
        print(f"{robot.name:16} {robot.m:3d} {len(aws.normals):6d} {len(aws.vertices):6d} {1e3 * t_aws:8.3f} "
              f"{1e3 * t_slice:8.3f} {1e3 * t_proj:8.3f} {1e3 * t_total:8.3f} {1e3 * t_pyc:11.3f} "
              f"{t_total / t_pyc:6.3f} {1e3 * target:7.1f}")
    print("total: AWS + facets + vertices + slice mesh, timed together; "
          "ratio: total over pycapacity's facets alone (same W_u and bounds)")
    print()
    print("capacity margin of the default required set, random poses of the workspace box, median of 5")
    head = f"{'robot':16} {'m':>3} {'poses':>8} {'time [s]':>9} {'poses/s':>11} {'feasible':>9} {'target':>9}"
    print(head)
    print("-" * len(head))
    for robot, count, _, rate in robots:
        poses = workspace_poses(robot, count)
        capacity_margin(robot, poses[:256])  # compile outside the timing
        t = median_time(lambda: capacity_margin(robot, poses), 5)
        result = capacity_margin(robot, poses)
        print(f"{robot.name:16} {robot.m:3d} {count:8d} {t:9.4f} {count / t:11,.0f} "
              f"{np.mean(result.feasible):9.1%} {rate:9,d}")


if __name__ == "__main__":
    main()
