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

3. The margin kernel's stages on one thread, in CPU ns per pose: geometry
   and W_u, chord-force bounds, the scaled AWS and required set, the basis
   elimination, the facet enumeration with the support functions.

Every figure is a median over repeats, after a warm-up call (JIT compile,
caches).  The one-pose columns are run in turn in every round, so that a
change of machine load hits them alike, and shown as wall (process CPU)
time; the pycapacity column is measured in the same run.  The margin rates
are wall time; their CPU ns/pose (process CPU over every thread, divided by
the poses) is less sensitive to other work on the machine: on an idle
machine with c cores the rate is at most c / (CPU time per pose).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import numba as nb
import numpy as np
import yaml

import wrenchset as ws
from timing import side_by_side
from wrenchset._jit import njit
from wrenchset.aws import as_required, available_wrench_set, capacity_margin, force_projection, force_slice
from wrenchset.aws import margin_kernel as MK
from wrenchset.aws import pose_kernels as PK
from wrenchset.aws import tableau as TK
from wrenchset.aws.available import characteristic_length_for, wrench_scale
from wrenchset.aws.margin import kernel_required
from wrenchset.aws.zonotope import index_sets
from wrenchset.bounds import cable_bounds_into
from wrenchset.pose_core import columns_into, pose_chords

ROOT = Path(__file__).resolve().parents[1]
MASTS = [(20.0, 15.0), (-20.0, 15.0), (-20.0, -15.0), (20.0, -15.0)]


def suspended_8() -> ws.Robot:
    return ws.load_robot(ROOT / "configs" / "suspended_8x6.yaml")


def suspended_12() -> ws.Robot:
    """The 8-cable robot with a third winch on each mast, 1 m below the others,
    pulling the platform's bottom corner on its own side (0.5 m below the
    centre of mass), so that the platform is also held from below its centre.
    """
    data = yaml.safe_load((ROOT / "configs" / "suspended_8x6.yaml").read_text())
    data["cable"]["axial_stiffness"] = float(data["cable"]["axial_stiffness"])  # YAML 1.1 reads 1.131e7 as text
    data["name"] = "suspended-12x6"
    for k, (x, y) in enumerate(MASTS):
        data["cables"].append({"name": f"M{k + 1}-3", "anchor": [x, y, 24.0],
                               "attachment": [0.8 * np.sign(x), 0.6 * np.sign(y), -0.5]})
    return ws.robot_from_mapping(data, source="<bench 12-cable>")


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
    W, lo, hi = aws.wrench_matrix, aws.t_lo, aws.t_hi
    return lambda: hyper_plane_shift_method(W, lo, hi)


#: the stages of the margin kernel, each timed with every stage before it
STAGES = ("geometry + W_u, f_cab", "chord-force bounds", "scaled AWS + required set", "basis elimination",
          "facet enumeration + supports")


@njit
def _margin_stages(upto, position, rpy, anchors, attachments, w, tension_min, tension_max, rows, dscale, Jall, Joff,
                   rowsets, drop, counts, req_centre, req_gens, req_verts, req_box, force_centre, force_gens,
                   force_point, rank_tol):
    """The margin kernel's per-pose work on one thread, stopped after stage
    ``upto`` (index into STAGES); returns a checksum so nothing is optimised away.
    """
    P, m = position.shape[0], anchors.shape[0]
    n = rows.shape[0]
    ng = req_gens.shape[0] + force_gens.shape[0]
    kv = req_verts.shape[0]
    extra = 1 + ng + kv
    R, arm, chord, W, fcab, L, c, s, t_lo, t_hi, code = PK.cable_scratch(m, n)
    hlen, active, centre = np.empty(m), np.empty(m, dtype=np.bool_), np.empty(n)
    X = np.empty((n, m + extra + n))
    row_of, col_of_row, done, _, ref, HB, HN, activeN, nonbasis, minors, y = TK.tableau_scratch(m, n, rowsets.shape[1])
    TN, weight, acc, rf = MK.facet_scratch(m, n, extra)
    pos, ang, w6 = np.empty(3), np.empty(3), np.empty(6)
    box = dscale * req_box
    total = 0.0
    for p in range(P):
        for k in range(3):
            pos[k] = position[p, k]
            ang[k] = rpy[p, k]
        pose_chords(pos, ang, anchors, attachments, R, arm, chord)
        columns_into(arm, chord, w, rows, W, fcab, L, c, s)
        if upto == 0:
            total += W[0, 0]
            continue
        cable_bounds_into(L, c, s, w, tension_min, tension_max, (0.0, 0.125), t_lo, t_hi, code)
        if code.any() or upto == 1:
            total += t_hi[0]
            continue
        total += PK.scaled_zonotope_into(W, fcab, t_lo, t_hi, dscale, X, hlen, active, centre)
        PK.required_into(R, rows, dscale, centre, req_centre, req_gens, req_verts, force_centre, force_gens,
                        force_point, X, m, w6)
        if upto == 2:
            continue
        if TK.tableau_into(X, m, active, rank_tol, row_of, col_of_row, done) < n or upto == 3:
            total += X[0, 0]
            continue
        nnb = TK.split_basis(X, m, row_of, col_of_row, hlen, active, TN, ref, HB, HN, activeN, nonbasis)
        for r in range(n):
            for e in range(extra + n):
                TN[r, nnb + e] = X[r, m + e]
        total += MK.facet_minimum(Joff.shape[0] - 1, Jall, Joff, rowsets, drop, counts, TN, nnb, ng, kv, ref, HB, HN,
                                 activeN, box, rank_tol, minors, y, weight, acc, rf)
    return total


def stage_profile(robot: ws.Robot, poses: np.ndarray, repeat: int = 5) -> list[float]:
    """CPU ns per pose of each margin stage on one thread (differences of
    cumulative timings, medians of ``repeat``).
    """
    R = as_required(robot, None)
    args = (np.ascontiguousarray(poses), np.zeros_like(poses), robot.anchors, robot.attachments,
            np.ascontiguousarray(robot.weight_per_length, dtype=float),
            np.ascontiguousarray(robot.tension_min, dtype=float), np.ascontiguousarray(robot.tension_max, dtype=float),
            np.array(robot.wrench_rows, dtype=np.int64), wrench_scale(robot, characteristic_length_for(robot)),
            *index_sets(robot.m, robot.n), *kernel_required(R), ws.tol.flat)
    cumulative = []
    for upto in range(len(STAGES)):
        cpu = side_by_side({"stage": lambda upto=upto: _margin_stages(upto, *args)}, repeat)["stage"][1]
        cumulative.append(cpu / len(poses) * 1e9)
    return [cumulative[0]] + [b - a for a, b in zip(cumulative, cumulative[1:], strict=False)]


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
    print(f"machine: {os.cpu_count()} cores, numba threads {nb.get_num_threads()}, "
          f"load average {os.getloadavg()[0]:.2f}")
    print()
    print("one pose at (0, 0, 10) m from Python, medians of "
          f"{args.repeat} rounds [ms], wall (process CPU): the AWS with its facets and vertices, each 3-D mesh "
          "from it, and the total")
    head = (f"{'robot':16} {'m':>3} {'facets':>6} {'verts':>6} {'AWS':>15} {'slice':>15} {'proj.':>15} "
            f"{'total':>15} {'pycapacity':>11} {'ratio':>6} {'target':>7}")
    print(head)
    print("-" * len(head))
    for robot, _, target, _ in robots:
        aws = polytope(robot, centre)
        t = side_by_side({"aws": lambda robot=robot: polytope(robot, centre),
                          "slice": lambda aws=aws: force_slice(aws), "proj": lambda aws=aws: force_projection(aws),
                          "total": one_pose(robot, centre, "slice")},
                         args.repeat)
        t_pyc = side_by_side({"pyc": pycapacity_facets(robot, centre)}, max(5, args.repeat // 10))["pyc"][0]
        cells = " ".join(f"{1e3 * t[k][0]:7.3f} ({1e3 * t[k][1]:5.3f})" for k in ("aws", "slice", "proj", "total"))
        print(f"{robot.name:16} {robot.m:3d} {len(aws.normals):6d} {len(aws.vertices):6d} {cells} "
              f"{1e3 * t_pyc:11.3f} {t['total'][0] / t_pyc:6.3f} {1e3 * target:7.1f}")
    print("total: AWS + facets + vertices + slice mesh, timed together; "
          "ratio: total over pycapacity's facets alone (same W_u and bounds, wall times)")
    print()
    print("capacity margin of the default required set, random poses of the workspace box, median of 5")
    head = (f"{'robot':16} {'m':>3} {'poses':>8} {'time [s]':>9} {'poses/s':>11} {'CPU ns/pose':>12} "
            f"{'feasible':>9} {'target':>9}")
    print(head)
    print("-" * len(head))
    for robot, count, _, rate in robots:
        poses = workspace_poses(robot, count)
        capacity_margin(robot, poses[:256])  # compile outside the timing
        t = side_by_side({"margin": lambda robot=robot, poses=poses: capacity_margin(robot, poses)}, 5)["margin"]
        result = capacity_margin(robot, poses)
        print(f"{robot.name:16} {robot.m:3d} {count:8d} {t[0]:9.4f} {count / t[0]:11,.0f} {1e9 * t[1] / count:12,.0f} "
              f"{np.mean(result.feasible):9.1%} {rate:9,d}")
    print("CPU ns/pose: process CPU time over every thread / poses (less sensitive to machine load than wall time)")
    print()
    print("margin stages on one thread, CPU ns/pose (each stage timed with those before it; differences)")
    head = f"{'robot':16} " + " ".join(f"{s:>{max(len(s), 8)}}" for s in STAGES) + f" {'sum':>8}"
    print(head)
    print("-" * len(head))
    for robot, count, _, _ in robots:
        stages = stage_profile(robot, workspace_poses(robot, min(count, 50_000 if robot.m <= 8 else 5_000)))
        print(f"{robot.name:16} " + " ".join(f"{v:>{max(len(s), 8)},.0f}" for s, v in zip(STAGES, stages, strict=True))
              + f" {sum(stages):8,.0f}")


if __name__ == "__main__":
    main()
