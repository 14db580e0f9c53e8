"""Compile, ahead of use, every kernel that the shipped commands use.

numba compiles a kernel at its first call and caches it on disk (see
:mod:`wrenchset._jit`); :func:`warm_up` makes those first calls on small
robots of each kind (spatial with 6 DOF, point-mass and planar with 3), with
as many cables as DOF and with more, through the same library functions the
commands call: the statics with the four cable models and the model
comparison, the tension distribution (both native objectives, the batch and
the one-pose planning path with the native, qpsolvers and cvxpy backends, the elastic-catenary check), the available
wrench set with its meshes and the capacity margin, and the report's per-pose
evaluation.  Robots given to it also get the batch distribution kernel
compiled for their number of cables (``solver="native:specialize"``, which
large batches use by default).

``wrenchset warmup`` runs it; ``./venv-run`` runs it once after installing.
"""

from __future__ import annotations

import hashlib
import logging
import sys
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ._jit import cache_dir, compile_seconds
from .exchange.robot_reader import robot_from_mapping
from .robot import Robot

__all__ = ["WarmupReport", "warm_up", "builtin_robots", "marker_path"]

log = logging.getLogger(__name__)

# The shipped robots' geometry (configs/), and their square variants with a cable fewer.
_CABLE = {"linear_density": 0.58, "axial_stiffness": 1.131e7, "tension": {"min": 100.0, "max": 18000.0}}
_SPATIAL_8 = (
    ([20.0, 14.5, 25.0], [0.8, -0.6, 0.5]), ([19.5, 15.0, 25.0], [-0.8, 0.6, 0.5]),
    ([-20.0, 14.5, 25.0], [-0.8, -0.6, 0.5]), ([-19.5, 15.0, 25.0], [0.8, 0.6, 0.5]),
    ([-20.0, -14.5, 25.0], [-0.8, 0.6, 0.5]), ([-19.5, -15.0, 25.0], [0.8, -0.6, 0.5]),
    ([20.0, -14.5, 25.0], [0.8, 0.6, 0.5]), ([19.5, -15.0, 25.0], [-0.8, -0.6, 0.5]))
_SPATIAL_6 = (
    ([-6.982, -4.0, 8.0], [-0.693, 0.4, 0.0]), ([-6.982, -4.0, 8.0], [0.0, -0.8, 0.0]),
    ([6.982, -4.0, 8.0], [0.0, -0.8, 0.0]), ([6.982, -4.0, 8.0], [0.693, 0.4, 0.0]),
    ([0.0, 8.0, 8.0], [0.693, 0.4, 0.0]), ([0.0, 8.0, 8.0], [-0.693, 0.4, 0.0]))
_POINT = ([65.0, 45.0, 45.0], [-65.0, 45.0, 45.0], [-65.0, -45.0, 45.0], [65.0, -45.0, 45.0])
_PLANAR = (([-6.0, 0.0, 8.0], [0.5, 0.0, 0.3]), ([6.0, 0.0, 8.0], [-0.5, 0.0, 0.3]),
           ([-6.0, 0.0, 0.0], [0.5, 0.0, -0.3]), ([6.0, 0.0, 0.0], [-0.5, 0.0, -0.3]))


def _robot(name: str, motion: str, cables: list[dict], box, mass: float) -> dict:
    return {"name": name, "motion": motion, "cable": _CABLE, "cables": cables,
            "platform": {"mass": mass, "payload": {"min": 0.0, "max": 0.5 * mass}},
            "workspace": {"box": {"min": box[0], "max": box[1]}}}


def marker_path() -> Path:
    """The file that says this warm-up ran for this version of the kernels, of this module, of Python
    and of this copy of the package (numba's cache files are keyed on the source files' paths too).
    """
    here = Path(__file__).resolve()
    key = hashlib.sha256(str(here.parent).encode() + b"\0" + here.read_bytes()).hexdigest()[:12]
    return cache_dir() / f"warm-py{sys.version_info[0]}{sys.version_info[1]}-{key}"


def builtin_robots() -> list[Robot]:
    """The robots :func:`warm_up` compiles for: the shipped ones (spatial with 8 and 6 cables,
    point-mass and planar with 4) and point-mass and planar ones with 3 cables.
    """
    specs = [
        _robot("warmup-spatial-8", "spatial", [{"anchor": a, "attachment": b} for a, b in _SPATIAL_8],
               ([-15.0, -10.0, 3.0], [15.0, 10.0, 20.0]), 300.0),
        _robot("warmup-spatial-6", "spatial", [{"anchor": a, "attachment": b} for a, b in _SPATIAL_6],
               ([-1.5, -1.5, 0.0], [1.5, 1.5, 5.0]), 50.0),
        _robot("warmup-point-4", "point", [{"anchor": a} for a in _POINT], ([-50.0, -30.0, 5.0], [50.0, 30.0, 30.0]),
               25.0),
        _robot("warmup-point-3", "point", [{"anchor": a} for a in _POINT[:3]], ([-20.0, 0.0, 5.0], [0.0, 20.0, 30.0]),
               25.0),
        _robot("warmup-planar-4", "planar", [{"anchor": a, "attachment": b} for a, b in _PLANAR],
               ([-4.0, 0.0, 1.5], [4.0, 0.0, 6.5]), 40.0),
        _robot("warmup-planar-3", "planar", [{"anchor": a, "attachment": b} for a, b in _PLANAR[:3]],
               ([-3.0, 0.0, 1.5], [3.0, 0.0, 6.5]), 40.0),
    ]
    return [robot_from_mapping(spec, source=f"<{spec['name']}>") for spec in specs]


@dataclass(frozen=True)
class WarmupReport:
    """What :func:`warm_up` did.

    Attributes
    ----------
    seconds : float
        [s] wall time of the whole warm-up.
    compile_seconds : float
        [s] of it spent compiling (zero when every kernel was in the cache).
    steps : int
        Library calls made.
    cache : str
        The folder of the compiled kernels.
    """

    seconds: float
    compile_seconds: float
    steps: int
    cache: str


def warm_up(robots: Iterable[Robot] = (), *, on_step: Callable[[str], None] | None = None) -> WarmupReport:
    """Compile every kernel the shipped commands use (see the module notes).

    Parameters
    ----------
    robots
        Robots of the user's, whose batch distribution kernel is also
        compiled for their number of cables.
    on_step
        Called with a short description before each step (for progress).
    """
    from .exceptions import MissingDependencyError

    start, compiled = time.perf_counter(), compile_seconds()
    steps = 0
    for description, step in _steps(list(robots)):
        if on_step is not None:
            on_step(description)
        log.debug("warm-up: %s", description)
        try:
            with np.errstate(all="ignore"):
                step()
        except MissingDependencyError as exc:  # an extra not installed: its command cannot run either
            log.info("warm-up: %s skipped: %s", description, exc)
            continue
        steps += 1
    return WarmupReport(time.perf_counter() - start, compile_seconds() - compiled, steps, str(cache_dir()))


def _steps(extra: list[Robot]):
    from . import distribute, solve_statics
    from .aws import capacity_margin
    from .distribution import TensionSolver
    from .poses import as_poses
    from .workspace import require_workspace

    for robot in builtin_robots():
        lo, hi = require_workspace(robot).bounds
        rng = np.random.default_rng(0)
        poses = as_poses(rng.uniform(lo, hi, (4, 3)))
        centre = 0.5 * (lo + hi)
        name = robot.name
        if robot.m == robot.n:
            for model in ("massless", "parabolic", "catenary", "elastic-catenary"):
                yield f"{name}: statics, {model}", lambda r=robot, p=poses, mo=model: solve_statics(r, p, model=mo)
            yield f"{name}: model comparison", lambda r=robot: _compare(r)
            continue
        for objective in ("min-norm", "min-sum"):
            yield (f"{name}: distribution, {objective}",
                   lambda r=robot, p=poses, o=objective: distribute(r, p, objective=o, check="elastic-catenary"))
        pose6 = np.concatenate([centre, np.zeros(3)])
        for solver in ("native", "qpsolvers:clarabel", "cvxpy"):
            yield (f"{name}: planning solve, {solver}",
                   lambda r=robot, q=pose6, s=solver: TensionSolver(r, solver=s).solve(q))
        yield f"{name}: capacity margin", lambda r=robot, p=poses: capacity_margin(r, p)
        yield f"{name}: available wrench set", lambda r=robot, c=centre: _aws(r, c)
        yield f"{name}: report evaluation", lambda r=robot, p=poses: _evaluate(r, p)
    for robot in extra:
        if robot.m > robot.n:
            lo, hi = robot.workspace.bounds if robot.workspace is not None else (np.zeros(3), np.zeros(3))
            poses = as_poses(np.repeat(0.5 * (lo + hi)[None], 2, axis=0))
            yield (f"{robot.name}: distribution for {robot.m} cables",
                   lambda r=robot, p=poses: distribute(r, p, solver="native:specialize"))


def _aws(robot, centre):
    from .aws import available_wrench_set, force_projection, force_slice, wrench_set_view

    aws = available_wrench_set(robot, centre)
    aws.normals, aws.vertices  # noqa: B018 - computed on first use
    if robot.n == 6:
        force_slice(aws)
        force_projection(aws)
    else:
        wrench_set_view(aws)
    aws.margin()
    aws.feasible()


def _evaluate(robot, poses):
    from .sweep.evaluate import evaluate_poses

    evaluate_poses(robot, poses, np.arange(len(poses)), len(poses), len(poses))


def _compare(robot):
    from .report.compare import compare_models

    compare_models(robot, resolution=3)
