"""Timing shared by the benchmark scripts."""

from __future__ import annotations

import time

import numpy as np


def side_by_side(fns: dict, repeat: int, warm_up: bool = True) -> dict[str, tuple[float, float]]:
    """Median wall and process-CPU time [s] of each function, run in turn in
    every round (so that a change of machine load hits them all alike), after
    a warm-up call of each unless ``warm_up`` is False.
    """
    if warm_up:
        for fn in fns.values():
            fn()
    wall = {k: [] for k in fns}
    cpu = {k: [] for k in fns}
    for _ in range(repeat):
        for k, fn in fns.items():
            c0, t0 = time.process_time(), time.perf_counter()
            fn()
            wall[k].append(time.perf_counter() - t0)
            cpu[k].append(time.process_time() - c0)
    return {k: (float(np.median(wall[k])), float(np.median(cpu[k]))) for k in fns}


def dpp_min_norm(n: int, m: int):
    """The DPP cvxpy problem of one pose's min-norm QP in the chord forces,
    ``min 1/2 |sqrt_p * u|^2 + q u  s.t.  W u = b, lo <= u <= hi``: returns
    (problem, u, (W, b, lo, hi, sqrt_p, q)), the last its parameters.
    """
    import cvxpy as cp

    u = cp.Variable(m)
    W, b, lo, hi = cp.Parameter((n, m)), cp.Parameter(n), cp.Parameter(m), cp.Parameter(m)
    sqrt_p, q = cp.Parameter(m, nonneg=True), cp.Parameter(m)
    prob = cp.Problem(cp.Minimize(0.5 * cp.sum_squares(cp.multiply(sqrt_p, u)) + q @ u),
                      [W @ u == b, u >= lo, u <= hi])
    assert prob.is_dpp()
    return prob, u, (W, b, lo, hi, sqrt_p, q)
