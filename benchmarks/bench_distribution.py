"""Speed and memory of the tension distribution on the shipped 8-cable robot.

Poses are drawn uniformly in the workspace box of ``configs/suspended_8x6.yaml``
(orientation uniform in +-0.05 rad, the minimal payload); the objective is
``min-norm`` with its default reference (the middle of the bounds).  Measured
side by side in one run, medians over ``--repeat`` runs:

* the native batch (W_u, f_cab and the bounds built inside the compiled
  kernel), its CPU time per pose, the whole ``ws.distribute()`` result
  (cable states and unstrained lengths computed in the same pass), and the
  bounds alone for comparison;
* a cvxpy (DPP) and a qpsolvers/daqp per-pose loop on the first ``--subset``
  poses (their problem data prepared in batch beforehand and not timed), with
  their ratio to native and their largest difference from it, then the same
  solvers behind ``TensionSolver.solve`` (each call against the solver alone
  on the same data: ``benchmarks/bench_planning.py``);
* one planning ``TensionSolver.solve()`` call from Python;
* the peak memory of the 10^6-pose batch, in a fresh subprocess;
* the import and first call of two fresh processes (numba's cache: the
  second must not recompile), and of two ``wrenchset distribute`` commands.

    .venv/bin/python benchmarks/bench_distribution.py [--poses 1000000] [--subset 300] [--repeat 5]

Targets: native >= 2,000,000 poses/s on 2 cores; planning solve() <= 10 us;
peak memory of the 10^6 batch <= 1 GB.  The native batch is timed twice, in
turn in every round: by default (from ``SPECIALIZE_BATCH`` poses the kernel
compiled for the robot's m and n) and with ``specialize=False`` (compiled
for n only).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
import timeit
from pathlib import Path

import numba
import numpy as np

import wrenchset as ws
from timing import dpp_min_norm, side_by_side
from wrenchset._jit import njit
from wrenchset.bounds import cable_bounds_into, tension_bounds
from wrenchset.distribution import TensionSolver
from wrenchset.distribution import _kernels as K
from wrenchset.distribution.native import LANES, SPECIALIZE_BATCH, solve_native
from wrenchset.distribution.native_kernel import unconstrained_minimum
from wrenchset.distribution.native_layout import work_arrays
from wrenchset.distribution.native_pose import robot_arrays
from wrenchset.pose_core import balance_residual, columns_into, pose_chords

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "configs" / "suspended_8x6.yaml"
TARGETS = {"native": 2_000_000, "planning_us": 10.0, "memory_mb": 1024.0}


def workspace_poses(robot: ws.Robot, count: int, seed: int = 0) -> ws.Poses:
    rng = np.random.default_rng(seed)
    lo, hi = robot.workspace.bounds
    return ws.as_poses(rng.uniform(lo, hi, (count, 3)), rng.uniform(-0.05, 0.05, (count, 3)))


def time_batch(fn, repeat: int):
    """Median wall and CPU seconds of ``fn()`` over ``repeat`` runs, and its last value."""
    wall, cpu = [], []
    for _ in range(repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        value = fn()
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return float(np.median(wall)), float(np.median(cpu)), value


def pose_programs(robot, poses, fe):
    """Per-pose data of the QP in the chord forces t, built in batch by the numpy paths:
    W_u (P, n, m), f_e - f_cab (P, n), bounds (P, m) x 2, Hessian diagonal and linear term (P, m).
    """
    g = ws.chord_geometry(robot, poses)
    W = ws.wrench_matrix(robot, geometry=g, basis="chord")
    rhs = fe - ws.cable_weight_wrench(robot, geometry=g)
    b = tension_bounds(robot, g)
    c = g.cos_beta
    ref = c * 0.5 * (b.t_lo + b.t_hi)
    return W, rhs, b.t_lo, b.t_hi, 2.0 * c * c, -2.0 * c * ref, c


def cvxpy_loop(programs, count: int, scale: float):
    """A DPP cvxpy problem built once, a new pose = new parameter values (Clarabel,
    tight tolerances, forces in units of ``scale`` [N] so that they are of order one).
    """
    import cvxpy as cp

    W, rhs, lo, hi, hdiag, q, c = (x[:count] for x in programs)
    rhs, lo, hi, q = rhs / scale, lo / scale, hi / scale, q / scale
    eps = ws.tol.solver_accuracy
    n, m = W.shape[1:]
    prob, t, (pW, pb, plo, phi, psq, pq) = dpp_min_norm(n, m)
    out = np.full((count, m), np.nan)

    def solve(p):
        pW.value, pb.value, plo.value, phi.value = W[p], rhs[p], lo[p], hi[p]
        psq.value, pq.value = np.sqrt(hdiag[p]), q[p]
        prob.solve(solver=cp.CLARABEL, tol_gap_abs=eps, tol_gap_rel=eps, tol_feas=eps)
        return scale * t.value if prob.status == "optimal" else None

    solve(0)  # canonicalisation, not timed
    start = time.perf_counter()
    for p in range(count):
        x = solve(p)
        if x is not None:
            out[p] = c[p] * x
    return (time.perf_counter() - start) / count, out


def qpsolvers_loop(programs, count: int, solver: str = "daqp"):
    """``qpsolvers.solve_qp`` per pose on the prepared dense matrices."""
    import qpsolvers

    W, rhs, lo, hi, hdiag, q, c = (x[:count] for x in programs)
    out = np.full((count, W.shape[2]), np.nan)
    H = [np.diag(h) for h in hdiag]
    start = time.perf_counter()
    for p in range(count):
        x = qpsolvers.solve_qp(H[p], q[p], A=W[p], b=rhs[p], lb=lo[p], ub=hi[p], solver=solver)
        if x is not None:
            out[p] = c[p] * x
    return (time.perf_counter() - start) / count, out


def api_loop(robot, solver: str, pose6: np.ndarray):
    """Seconds per pose of ``TensionSolver(solver).solve`` called pose after pose."""
    ts = TensionSolver(robot, "min-norm", solver)
    ts.solve(pose6[0])
    start = time.perf_counter()
    for pose in pose6:
        ts.solve(pose)
    return (time.perf_counter() - start) / len(pose6)


def planning_call_us(robot, pose6: np.ndarray, repeat: int) -> float:
    ts = TensionSolver(robot)
    pose = np.ascontiguousarray(pose6[0])
    ts.solve(pose)
    number = 5000
    runs = timeit.repeat(lambda: ts.solve(pose), number=number, repeat=max(repeat, 5))
    return float(np.median(runs)) / number * 1e6


_MEMORY_SCRIPT = """
import tracemalloc
import numpy as np, wrenchset as ws
from wrenchset.distribution.native import solve_native


def peak_rss_mb():  # VmHWM: this process's peak resident set (ru_maxrss would include the parent's)
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmHWM")) / 1024

robot = ws.load_robot({config!r})
rng = np.random.default_rng(0)
lo, hi = robot.workspace.bounds
poses = ws.as_poses(rng.uniform(lo, hi, ({count}, 3)), rng.uniform(-0.05, 0.05, ({count}, 3)))
fe = ws.external_wrench(robot, poses)
solve_native(robot, poses[:64], fe[:64])
base = peak_rss_mb()
tracemalloc.start()
sol = solve_native(robot, poses, fe, objective="min-norm")
peak = tracemalloc.get_traced_memory()[1]
print({{"tracemalloc_mb": peak / 2**20, "rss_mb": peak_rss_mb(), "rss_before_mb": base,
        "inputs_mb": (poses.position.nbytes + poses.rpy.nbytes + fe.nbytes) / 2**20}})
"""

_FIRST_CALL_SCRIPT = """
import time
start = time.perf_counter()
import numpy as np, wrenchset as ws
from wrenchset.distribution.native import solve_native, PoseSolver
from wrenchset.distribution.native_kernel import solve_block
from wrenchset.distribution.native_pose import solve_pose_into
robot = ws.load_robot({config!r})
solve_native(robot, ws.as_poses([[0.0, 0.0, 10.0]]), specialize=False)
solve_native(robot, ws.as_poses([[0.0, 0.0, 10.0]]), specialize=True)
PoseSolver(robot).solve(np.array([0.0, 0.0, 10.0, 0.0, 0.0, 0.0]))
elapsed = time.perf_counter() - start
misses = sum(solve_block.stats.cache_misses.values()) + sum(solve_pose_into.stats.cache_misses.values())
print({{"seconds": elapsed, "cache_misses": misses}})
"""


@njit
def _stage_kernel(position, rpy, fe, anchors, attachments, w, tension_min, tension_max, rows, upto, block):
    """The stages of the native pose solve, cumulatively up to ``upto`` (0: geometry and W_u;
    1: + bounds, a group at a time; 2: + elimination, a group of LANES poses at a time; 3: + reduced QP and its
    Cholesky; 4: + dual active set; 5: + residual, a group at a time), in the kernel's own loop
    over groups of poses, so that differences of CPU time give each stage.
    """
    P, m, n = position.shape[0], anchors.shape[0], rows.shape[0]
    sink = np.zeros(P)
    for blk in range((P + block - 1) // block):  # one thread: the stages are timed on one
        pw, gw = work_arrays(m, n, LANES)  # as in the batch kernel
        R3, arm, chord, W, rhs, L, c, s, lo, hi = pw.R3, pw.arm, pw.chord, pw.W, pw.rhs, pw.L, pw.c, pw.s, pw.lo, pw.hi
        fcab = pw.fcab
        h, g, Z, t0, G, a, J, Rg, y, t = pw.h, pw.g, pw.Z, pw.t0, pw.G, pw.a, pw.J, pw.Rg, pw.y, pw.t
        dv, z, r, u, active, in_set = pw.dv, pw.z, pw.r, pw.u, pw.active, pw.in_set
        U, b, perm, X, ratio, big, factor, pivot, mask = gw.U, gw.b, gw.perm, gw.X, gw.ratio, gw.big, gw.factor, \
            gw.pivot, gw.mask
        W_l, rhs_l, fe_l, t_l, res = gw.W_l, gw.rhs_l, gw.fe_l, gw.t_l, gw.lane_res
        bounds_l, cable_l, bcode_l = gw.bounds_l, gw.cable_l, gw.bcode_l
        for i in range(m):
            for l in range(LANES):
                cable_l[0, i, l], cable_l[1, i, l], cable_l[2, i, l] = w[i], tension_min[i], tension_max[i]
        flat = m * LANES
        for group in range(blk * block, min(P, (blk + 1) * block), LANES):
            count = min(LANES, P - group, (blk + 1) * block - group)
            for lane in range(count):
                p = group + lane
                pose_chords(position[p], rpy[p], anchors, attachments, R3, arm, chord)
                for k in range(n):
                    rhs[k] = fe[p, k]
                columns_into(arm, chord, w, rows, W, fcab, L, c, s)
                for k in range(n):
                    rhs[k] -= fcab[k]
                for k in range(n):
                    rhs_l[k, lane] = b[k, lane] = rhs[k]
                    fe_l[k, lane] = fe[p, k]
                    for i in range(m):
                        W_l[k, i, lane] = U[k, i, lane] = W[k, i]
                for i in range(m):
                    bounds_l[2, i, lane], bounds_l[3, i, lane], bounds_l[4, i, lane] = c[i], s[i], L[i]
            if upto >= 1:
                cable_bounds_into(bounds_l[4].reshape(flat), bounds_l[2].reshape(flat), bounds_l[3].reshape(flat),
                                  cable_l[0].reshape(flat), cable_l[1].reshape(flat), cable_l[2].reshape(flat),
                                  (0.0, 0.125), bounds_l[0].reshape(flat), bounds_l[1].reshape(flat),
                                  bcode_l.reshape(flat))
            if upto >= 2:
                K.null_space(U, b, perm, X, ratio, big, factor, pivot, mask, ratio.shape[0])
            for lane in range(count):
                x = W_l[0, 0, lane] + bounds_l[1, 0, lane] + ratio[lane]
                if upto >= 3:
                    K.scatter_null_space(perm, X, lane, Z, t0)
                    for i in range(m):
                        lo[i] = bounds_l[0, i, lane]
                        hi[i] = bounds_l[1, i, lane]
                        ci = bounds_l[2, i, lane]
                        h[i] = ci * ci
                        g[i] = -ci * ci * 0.5 * (lo[i] + hi[i])
                    K.reduced_objective(Z, t0, h, g, G, a)
                    K.inverse_cholesky(G, J, 1e-12)
                    unconstrained_minimum(J, a, y)
                    x += y[0]
                if upto >= 4:
                    K.dual_active_set(Z, t0, lo, hi, J, Rg, y, t, dv, z, r, u, active, in_set, 1e-9 * hi[0], 100)
                    for i in range(m):
                        t_l[i, lane] = t[i]
                    x += t[0]
                sink[group + lane] = x
            if upto >= 5:
                balance_residual(W_l, t_l, rhs_l, fe_l, res, ratio.shape[0])
                for lane in range(count):
                    sink[group + lane] += res[0, lane]
    return sink


STAGES = ("geometry and W_u (pose_chords, columns_into)", "bounds (cable_bounds_into, a group at once)",
          f"elimination (null_space, {LANES} poses at once)", "t0 and Z of the pose, reduced QP and Cholesky",
          "dual active set",
          "equilibrium residual (a group at once)")


def stage_costs(robot, poses, fe, repeat: int) -> tuple[list[float], float]:
    """CPU ns per pose of each stage of the pose solve on one thread (differences of cumulative
    runs, taken in turn in every round so that a change of machine load hits them alike), and of
    the full solve_native on one thread beside them (both with m read at run time, as
    ``specialize=False``).
    """
    args = (np.ascontiguousarray(poses.position), np.ascontiguousarray(poses.rpy), np.ascontiguousarray(fe),
            *robot_arrays(robot), np.array(robot.wrench_rows, dtype=np.int64))
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        for upto in range(len(STAGES)):
            _stage_kernel(*(a[:64] if k < 3 else a for k, a in enumerate(args)), upto, 256)
        runs = [[] for _ in range(len(STAGES) + 1)]
        for _ in range(repeat):
            for upto in range(len(STAGES)):
                runs[upto].append(time_batch(lambda upto=upto: _stage_kernel(*args, upto, 256), 1)[1])
            runs[-1].append(time_batch(lambda: solve_native(robot, poses, fe, specialize=False), 1)[1])
    finally:
        numba.set_num_threads(threads)
    per_pose = [float(np.median(r)) / len(poses) * 1e9 for r in runs]
    return list(np.diff(per_pose[:-1], prepend=0.0)), per_pose[-1]


def subprocess_dict(code: str) -> dict:
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    return eval(out.stdout.strip().splitlines()[-1])  # noqa: S307 - our own script's dict


def cli_seconds() -> float:
    exe = Path(sys.executable).with_name("wrenchset")
    start = time.perf_counter()
    subprocess.run([str(exe), "distribute", str(CONFIG), "--position", "0", "0", "10", "--json"],
                   capture_output=True, check=True, cwd=ROOT)
    return time.perf_counter() - start


def row(name: str, value: str, note: str = "") -> None:
    print(f"  {name:<46s} {value:>16s}  {note}")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=10**6)
    parser.add_argument("--subset", type=int, default=300, help="poses of the cvxpy and daqp per-pose loops")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--config", default=str(CONFIG))
    args = parser.parse_args(argv)

    robot = ws.load_robot(args.config)
    poses = workspace_poses(robot, args.poses)
    fe = ws.external_wrench(robot, poses)
    pose6 = np.column_stack([poses.position, poses.rpy])
    threads = numba.get_num_threads()
    print(f"robot {robot.name} ({robot.m} cables, {robot.n} DOF), {args.poses:,} poses, min-norm, "
          f"{threads} numba threads, {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f}")

    solve_native(robot, poses[:4096], fe[:4096], specialize=False)  # load the caches
    solve_native(robot, poses[:4096], fe[:4096], specialize=True)
    tension_bounds(robot, poses[:4096])
    sol = solve_native(robot, poses, fe, objective="min-norm")
    runs = side_by_side({"default": lambda: solve_native(robot, poses, fe, objective="min-norm"),
                         "generic": lambda: solve_native(robot, poses, fe, objective="min-norm",
                                                         specialize=False)}, args.repeat, warm_up=False)
    wall, cpu = runs["default"]
    g_wall, g_cpu = runs["generic"]
    b_wall, b_cpu, _ = time_batch(lambda: tension_bounds(robot, poses), args.repeat)
    ws.distribute(robot, poses[:4096])
    d_wall, d_cpu, _ = time_batch(lambda: ws.distribute(robot, poses), args.repeat)
    status = np.bincount(sol.status, minlength=5)
    print(f"\nnative batch (medians of {args.repeat} rounds, the two kernels in turn in each)")
    kernel = "m and n compiled in" if args.poses >= SPECIALIZE_BATCH else "n compiled in"
    for name, (w_, c_) in ((f"native solve_native, W_x and bounds included ({kernel})", (wall, cpu)),
                           (f"  specialize=False (n = {robot.n} compiled in, m read at run time)", (g_wall, g_cpu))):
        rate = args.poses / w_
        row(name, f"{rate:,.0f} /s", f"target >= {TARGETS['native']:,} /s: "
            f"{'met' if rate >= TARGETS['native'] else 'NOT met'}; CPU {c_ / args.poses * 1e9:,.0f} ns per pose")
    row("  threads / CPU time per pose, default", f"{threads * args.poses / cpu:,.0f} /s",
        "the rate with every core free")
    row("  poses optimal / infeasible / singular", f"{status[0]} / {status[1] + status[2]} / {status[3]}")
    row("  active-set iterations: mean / max", f"{sol.iterations.mean():.2f} / {sol.iterations.max()}")
    row("  worst equilibrium residual (relative)", f"{np.nanmax(sol.residual):.1e}")
    row("ws.distribute(): the whole DistributionResult", f"{args.poses / d_wall:,.0f} /s",
        f"CPU {d_cpu / args.poses * 1e9:,.0f} ns per pose (+ tau_z, tensions, arc and unstrained lengths)")
    row("bounds alone (tension_bounds), for comparison", f"{args.poses / b_wall:,.0f} /s",
        f"CPU {b_cpu / args.poses * 1e9:,.0f} ns per pose")

    stage_poses = min(args.poses, 200_000)
    print(f"\nstages of the pose solve on one thread, CPU per pose ({stage_poses:,} poses, m read at run time, "
          "medians of rounds that run every stage in turn)")
    stages, full = stage_costs(robot, poses[:stage_poses], fe[:stage_poses], args.repeat)
    for name, ns in zip(STAGES, stages, strict=True):
        row(f"  {name}", f"{ns:,.0f} ns")
    row("  sum of the stages", f"{sum(stages):,.0f} ns")
    row("  solve_native(specialize=False) on one thread", f"{full:,.0f} ns",
        f"{1e9 / full:,.0f} poses/s per thread")

    count = min(args.subset, args.poses)
    native_per_pose = wall / args.poses
    programs = pose_programs(robot, poses[:count], fe[:count])
    native_tau = sol.tau_x[:count]
    print(f"\nper-pose loops on the first {count} poses (problem data prepared in batch beforehand, not timed)")
    scale = float(robot.tension_max.max())
    for name, loop in (("cvxpy (DPP, Clarabel) loop", lambda p, k: cvxpy_loop(p, k, scale)),
                       ("qpsolvers daqp loop", qpsolvers_loop)):
        per_pose, tau = loop(programs, count)
        both = sol.optimal[:count] & np.isfinite(tau).all(axis=1)
        diff = np.abs(tau[both] - native_tau[both]).max() / np.abs(native_tau[both]).max()
        row(name, f"{1 / per_pose:,.0f} /s",
            f"native batch {per_pose / native_per_pose:,.0f}x faster; max |dtau_x| / max tau_x = {diff:.1e}")
    api = min(count, 100)
    for solver in ("cvxpy", "qpsolvers:daqp"):
        per_pose = api_loop(robot, solver, pose6[:api])
        row(f"TensionSolver('{solver}').solve loop ({api} poses)", f"{1 / per_pose:,.0f} /s",
            f"native batch {per_pose / native_per_pose:,.0f}x faster")

    us = planning_call_us(robot, pose6, args.repeat)
    print("\nplanning")
    row("TensionSolver.solve(pose), one call from Python", f"{us:.2f} us",
        f"target <= {TARGETS['planning_us']:g} us: {'met' if us <= TARGETS['planning_us'] else 'NOT met'}")

    mem = subprocess_dict(_MEMORY_SCRIPT.format(config=args.config, count=args.poses))
    print(f"\nmemory of the {args.poses:,}-pose batch (fresh subprocess)")
    row("tracemalloc peak during solve_native", f"{mem['tracemalloc_mb']:,.0f} MB")
    row("peak RSS of the whole process (VmHWM)", f"{mem['rss_mb']:,.0f} MB",
        f"target <= {TARGETS['memory_mb']:g} MB: {'met' if mem['rss_mb'] <= TARGETS['memory_mb'] else 'NOT met'}"
        f" (before the batch {mem['rss_before_mb']:,.0f} MB; poses and f_e {mem['inputs_mb']:,.0f} MB)")

    print("\nstart-up: import + first call in fresh processes (numba cache)")
    for k in (1, 2):
        first = subprocess_dict(_FIRST_CALL_SCRIPT.format(config=args.config))
        row(f"process {k}: import, load robot, batch (both kernels) + planning call", f"{first['seconds']:.2f} s",
            f"compiled (cache misses): {first['cache_misses']}")
    for k in (1, 2):
        row(f"`wrenchset distribute ... --json`, run {k}", f"{cli_seconds():.2f} s")


if __name__ == "__main__":
    main()
