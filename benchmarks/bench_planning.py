"""What one planning call costs against the solver it calls, on the shipped 8-cable robot.

``TensionSolver(robot, "min-norm", solver).solve(pose)`` for the per-pose
backends, beside the solver alone on the same pose's data, built beforehand
by the batched path (``distribution_problem(...).program(p)``) and not timed:

* ``qpsolvers:daqp`` against ``daqp.solve`` called directly on the arrays
  qpsolvers gives DAQP (box bounds, then the equalities W u = b), and
  against ``qpsolvers.solve_qp(..., solver="daqp")``, the call a qpsolvers
  user writes; target: at most 3x ``daqp.solve``;
* ``cvxpy`` (Clarabel) against the DPP re-solve alone: a parametrised
  problem of the same form canonicalised beforehand, then per pose its
  parameter values and ``prob.solve`` with the backend's solver options;
  target: at most 1.5x.

Poses are drawn uniformly in the workspace box of ``configs/suspended_8x6.yaml``
(orientation within +-0.05 rad, the minimal payload).  Every call is timed
on its own; the figures are medians over all the calls of ``--rounds``
rounds, each round running every contender over all the poses in turn, so
that a change of machine load hits them alike::

    .venv/bin/python benchmarks/bench_planning.py [--poses 40] [--rounds 25] [--cvxpy-rounds 5]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

import wrenchset as ws
from timing import dpp_min_norm
from wrenchset.distribution import TensionSolver, distribution_problem

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "configs" / "suspended_8x6.yaml"
TARGETS = {"daqp": 3.0, "cvxpy": 1.5}


def workspace_poses(robot: ws.Robot, count: int, seed: int = 0) -> np.ndarray:
    """(count, 6) poses [m, rad] in the robot's workspace box."""
    rng = np.random.default_rng(seed)
    lo, hi = robot.workspace.bounds
    return np.column_stack([rng.uniform(lo, hi, (count, 3)), rng.uniform(-0.05, 0.05, (count, 3))])


def medians(contenders: dict, count: int, rounds: int) -> dict[str, float]:
    """Median seconds of one call ``fn(p)`` of each contender, over ``rounds`` rounds of the ``count`` poses."""
    times: dict[str, list[float]] = {name: [] for name in contenders}
    for fn in contenders.values():  # warm-up: caches, first-call set-up
        fn(0)
    clock = time.perf_counter
    for _ in range(rounds):
        for name, fn in contenders.items():
            out = times[name]
            for p in range(count):
                start = clock()
                fn(p)
                out.append(clock() - start)
    return {name: float(np.median(t)) for name, t in times.items()}


def daqp_contenders(robot: ws.Robot, pose6: np.ndarray, programs: list) -> dict:
    import daqp
    import qpsolvers

    m, n = robot.m, robot.n
    sense = np.zeros(m + n, dtype=np.intc)
    sense[m:] = 5  # the equalities, after the m box bounds
    H = [np.diag(pr.P) for pr in programs]
    upper = [np.concatenate([pr.hi, pr.b]) for pr in programs]
    lower = [np.concatenate([pr.lo, np.full(n, -1e30)]) for pr in programs]
    solver = TensionSolver(robot, "min-norm", "qpsolvers:daqp")
    poses = [np.ascontiguousarray(p) for p in pose6]

    def direct(p):
        pr = programs[p]
        return daqp.solve(H[p], pr.q, pr.W, upper[p], lower[p], sense)

    def solve_qp(p):
        pr = programs[p]
        return qpsolvers.solve_qp(H[p], pr.q, A=pr.W, b=pr.b, lb=pr.lo, ub=pr.hi, solver="daqp")

    return {"TensionSolver('qpsolvers:daqp').solve": lambda p: solver.solve(poses[p]),
            "daqp.solve": direct,
            "qpsolvers.solve_qp(solver='daqp')": solve_qp}


def cvxpy_contenders(robot: ws.Robot, pose6: np.ndarray, programs: list) -> dict:
    from wrenchset.distribution.backends.cvxpy_backend import DEFAULT_SOLVER, _accuracy_options

    prob, u, (W, b, lo, hi, sqrt_p, q) = dpp_min_norm(robot.n, robot.m)
    options = _accuracy_options(DEFAULT_SOLVER)
    roots = [np.sqrt(pr.P) for pr in programs]
    solver = TensionSolver(robot, "min-norm", "cvxpy")
    poses = [np.ascontiguousarray(p) for p in pose6]

    def resolve(p):
        pr = programs[p]
        W.value, b.value, lo.value, hi.value = pr.W, pr.b, pr.lo, pr.hi
        sqrt_p.value, q.value = roots[p], pr.q
        prob.solve(solver=DEFAULT_SOLVER, warm_start=True, **options)
        return u.value

    resolve(0)  # canonicalisation, once
    return {"TensionSolver('cvxpy').solve": lambda p: solver.solve(poses[p]),
            "DPP re-solve alone": resolve}


def row(name: str, value: str, note: str = "") -> None:
    print(f"  {name:<52s} {value:>12s}  {note}")


def report(title: str, figures: dict[str, float], base: str, target: float, also: str | None = None) -> None:
    """Print each contender's median and the ratio of the first one to ``base`` (and to ``also``)."""
    print(title)
    ours = next(iter(figures))
    for name, seconds in figures.items():
        row(name, f"{seconds * 1e6:,.1f} us")
    ratio = figures[ours] / figures[base]
    verdict = "met" if ratio <= target else "NOT met"
    row(f"ratio to {base}", f"{ratio:.2f}x", f"target <= {target:g}x: {verdict}")
    if also is not None:
        row(f"ratio to {also}", f"{figures[ours] / figures[also]:.2f}x")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=40)
    parser.add_argument("--rounds", type=int, default=25, help="rounds of the DAQP contenders")
    parser.add_argument("--cvxpy-rounds", type=int, default=5, help="rounds of the cvxpy contenders")
    parser.add_argument("--config", default=str(CONFIG))
    args = parser.parse_args(argv)

    robot = ws.load_robot(args.config)
    pose6 = workspace_poses(robot, args.poses)
    problem = distribution_problem(robot, pose6[:, :3], pose6[:, 3:])
    feasible = problem.bounds.feasible
    pose6 = pose6[feasible]
    problem = distribution_problem(robot, pose6[:, :3], pose6[:, 3:])
    programs = [problem.program(p) for p in range(len(pose6))]
    count = len(pose6)
    print(f"robot {robot.name} ({robot.m} cables, {robot.n} DOF), {count} poses, min-norm, "
          f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f}; medians of single calls")

    daqp_figures = medians(daqp_contenders(robot, pose6, programs), count, args.rounds)
    report(f"\nDAQP ({args.rounds} rounds of {count} poses)", daqp_figures, "daqp.solve", TARGETS["daqp"],
           also="qpsolvers.solve_qp(solver='daqp')")
    cvxpy_figures = medians(cvxpy_contenders(robot, pose6, programs), count, args.cvxpy_rounds)
    report(f"\ncvxpy with Clarabel ({args.cvxpy_rounds} rounds of {count} poses)", cvxpy_figures,
           "DPP re-solve alone", TARGETS["cvxpy"])


if __name__ == "__main__":
    main()
