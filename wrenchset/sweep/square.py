"""Square robots (as many cables as DOF) without the general solvers.

With m = n the tension distribution is unique, the solution of Eq 26, and the
required wrench set is feasible exactly when it is at each of its vertices
(the chord forces are affine in the wrench, the tension bounds convex).  These
are the measures of :mod:`wrenchset.sweep.evaluate` for such robots when
:mod:`wrenchset.distribution` or :mod:`wrenchset.aws` is not available; the
capacity margin is then unknown (NaN).
"""

from __future__ import annotations

import itertools

import numpy as np

from ..cables import StaticsStatus, get_model
from ..exceptions import ModelError
from ..poses import Poses
from ..robot import Robot
from ..statics import external_wrench

__all__ = ["square_distribution", "square_capacity", "required_vertices"]


def _check_square(robot: Robot) -> None:
    if robot.m != robot.n:
        raise ModelError(f"{robot.name} has {robot.m} cables for {robot.n} DOF: its sweep needs "
                         "wrenchset.distribution and wrenchset.aws, which are not installed")


def square_distribution(robot: Robot, poses: Poses, payload: float):
    """Status labels (P,), ok (P,), tau_x, maximal tension, length (P, m)."""
    _check_square(robot)
    model = "massless" if np.all(robot.linear_density == 0.0) else "parabolic"
    res = get_model(model).square_statics(robot, poses, external_wrench(robot, poses, payload))
    c = res.cables
    within = np.all((c.tension_max >= robot.tension_min) & (c.tension_max <= robot.tension_max), axis=1)
    ok = res.ok & within
    # the labels of wrenchset.distribution.DistributionStatus
    labels = np.where(ok, "optimal", np.where(res.status == StaticsStatus.SINGULAR, "singular", "infeasible"))
    return labels, ok, c.tau_x, c.tension_max, c.length


def required_vertices(robot: Robot) -> list[tuple[float, np.ndarray]]:
    """(payload [kg], extra wrench (6,)) at every vertex of the required wrench set."""
    lo = getattr(robot, "disturbance_min", np.zeros(6))
    hi = getattr(robot, "disturbance_max", np.zeros(6))
    corners = [np.array(c) for c in itertools.product(*[(a,) if a == b else (a, b) for a, b in zip(lo, hi)])]
    extra = list(getattr(robot, "required_wrenches", np.zeros((0, 6))))
    payloads = sorted({robot.payload_min, robot.payload_max})
    return [(mp, w) for mp in payloads for w in corners + extra]


def square_capacity(robot: Robot, poses: Poses) -> tuple[np.ndarray, np.ndarray]:
    """Margin (NaN) and feasibility of the required wrench set, (P,) each."""
    _check_square(robot)
    model = get_model("massless" if np.all(robot.linear_density == 0.0) else "parabolic")
    feasible = np.ones(len(poses), dtype=bool)
    for payload, wrench in required_vertices(robot):
        res = model.square_statics(robot, poses, external_wrench(robot, poses, payload, wrench))
        t = res.cables.tension_max
        feasible &= (res.status == StaticsStatus.OK) & np.all(
            (t >= robot.tension_min) & (t <= robot.tension_max), axis=1)
    return np.full(len(poses), np.nan), feasible
