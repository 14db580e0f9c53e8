"""``wrenchset distribute CONFIG (--position X Y Z [--rpy R P Y] | --poses FILE.csv) ...``:
tension distribution of a robot with at least as many cables as DOF.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from typing import TYPE_CHECKING

import numpy as np

from ..distribution.objectives import OBJECTIVES
from ._arg_types import payload_kg
from ._output import JsonStream, cell, stdout_errors
from ._poses_args import add_pose_arguments, pose_chunks_from_args

if TYPE_CHECKING:
    from ..distribution import DistributionResult
    from ..robot import Robot

__all__ = ["add_parser", "run", "distribution_json", "distribution_table"]


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add the ``distribute`` sub-command to ``sub``, with :func:`run` as its ``func``."""
    p = sub.add_parser(
        "distribute", help="tension distribution of a robot with m >= n cables",
        description="Cable forces that hold the platform within the tension limits (parabolic cables, Eq 22), "
                    "chosen by an objective, at one pose or at the poses of a CSV file (SI units).")
    p.add_argument("config", help="robot file (YAML)")
    add_pose_arguments(p)
    p.add_argument("--payload", type=payload_kg, metavar="KG",
                   help="payload at the centre of mass [kg] (default: the robot's minimal payload)")
    p.add_argument("--wrench", type=float, nargs=6, metavar=("FX", "FY", "FZ", "MX", "MY", "MZ"),
                   help="external wrench on the platform at O_B [N, N m], added to gravity")
    p.add_argument("--objective", choices=OBJECTIVES, default="min-norm",
                   help="min-norm: sum (tau_x - middle of its bounds)^2; min-sum: sum tau_x; min-max: the largest "
                        "chord force over its upper bound (default min-norm)")
    p.add_argument("--solver", default="native", metavar="SOLVER",
                   help="native (default), native:specialize or native:generic (always / never the kernel "
                        "compiled for the robot's m), cvxpy[:SOLVER] or qpsolvers:SOLVER")
    p.add_argument("--validity", action="store_true",
                   help="also require the validity criterion of Eq 13, tau_x >= rho g L")
    p.add_argument("--check", action="store_true",
                   help="check the distribution with the elastic catenary (residual wrench, tension error)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table (one line per pose)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print or write the tension distribution at the poses ``args`` name; exit status 0.

    Errors are raised, for :func:`wrenchset.cli.main` to print as one line.
    """
    from ..distribution import distribute
    from ..exchange.robot_reader import load_robot

    robot = load_robot(args.config)
    payload = robot.payload_min if args.payload is None else args.payload
    stream, start = None, 0
    for poses in pose_chunks_from_args(args):
        # A pose that fails gets its status; the floating-point warnings it raises on the way say no more.
        # Some solver libraries print banners on the C side: keep them off the standard output (JSON).
        with np.errstate(all="ignore"), _native_stdout_to_stderr():
            result = distribute(robot, poses, payload=args.payload, wrench=args.wrench, objective=args.objective,
                                solver=args.solver, validity=args.validity,
                                check="elastic-catenary" if args.check else None)
        with stdout_errors():
            if args.json:
                if stream is None:
                    stream = JsonStream(sys.stdout, _json_head(result, robot, payload))
                stream.write(_records(result, poses))
            else:
                print(distribution_table(result, robot, payload, poses, start=start, title=start == 0))
        start += len(poses)
    if stream is not None:
        with stdout_errors():
            stream.close()
    return 0


@contextlib.contextmanager
def _native_stdout_to_stderr():
    """Send what compiled libraries write to file descriptor 1 to standard error meanwhile."""
    sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:  # no real file descriptor (an embedding host): nothing to redirect
        yield
        return
    try:
        os.dup2(2, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def _json_head(result: DistributionResult, robot: Robot, payload: float) -> dict:
    return {"robot": robot.name, "objective": result.objective, "solver": result.solver, "payload": payload}


def _records(result: DistributionResult, poses) -> list[dict]:
    records = result.to_records()
    positions, rpys = poses.position.tolist(), poses.rpy.tolist()
    for p, rec in enumerate(records):
        rec["position"] = positions[p]
        rec["rpy"] = rpys[p]
    return records


def distribution_json(result: DistributionResult, robot: Robot, payload: float, poses) -> dict:
    """The JSON document of ``wrenchset distribute --json`` (which writes it a chunk of poses at a time)."""
    return {**_json_head(result, robot, payload), "poses": _records(result, poses)}


_COLUMNS = (("tau_x", "tau_x [N]"), ("tau_z", "tau_z [N]"), ("tension_max", "T_max [N]"), ("length", "length [m]"),
            ("unstrained_length", "payout [m]"))


def distribution_table(result: DistributionResult, robot: Robot, payload: float, poses, start: int = 0,
                       title: bool = True) -> str:
    """A readable table per pose: one line per cable.

    ``start``: poses before these (numbered from ``start + 1``); ``title``:
    begin with the line naming robot, objective, solver and payload.
    """
    from ..distribution import DistributionStatus

    names = list(robot.cable_names)
    width = max(5, *(len(n) for n in names))
    cols = list(_COLUMNS) + ([("check_t", "T_max cat [N]")] if result.check is not None else []) + [("active", "bound")]
    head = f"{'cable':<{width}}" + "".join(f"{title:>15}" for _, title in cols)
    lines = [f"{robot.name}: {result.objective} ({result.solver}), payload {payload:g} kg"] if title else []
    for p in range(len(result)):
        pos = " ".join(f"{v:g}" for v in poses.position[p])
        rpy = " ".join(f"{v:g}" for v in poses.rpy[p])
        label = DistributionStatus(int(result.status[p])).label
        if result.status[p] != DistributionStatus.OPTIMAL:
            label += f" ({result.reason[p]})"
        lines += ["", f"pose {start + p + 1}: position [{pos}] m, rpy [{rpy}] rad: {label}"]
        if not result.has_forces[p]:
            continue  # nothing to show: the forces of a pose that failed are NaN
        lines.append(head)
        for i, name in enumerate(names):
            cells = "".join(cell(getattr(result, key)[p, i]) for key, _ in _COLUMNS)
            if result.check is not None:
                cells += cell(result.check.tension_max[p, i])
            cells += f"{ {-1: 'lower', 0: '', 1: 'upper'}[int(result.active[p, i])]:>15}"
            lines.append(f"{name:<{width}}{cells}")
        lines.append(f"equilibrium residual {result.residual[p]:.3g}")
        if result.check is not None:
            ck = result.check
            lines.append(f"elastic catenary: residual wrench {ck.residual[p]:.3g} (relative), maximal tension "
                         f"error {ck.max_tension_error[p]:.3g} (relative)")
    return "\n".join(lines)

