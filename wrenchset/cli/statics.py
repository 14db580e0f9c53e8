"""``wrenchset statics CONFIG --model M (--position X Y Z [--rpy R P Y] | --poses FILE.csv)``:
cable forces, tensions and lengths of a robot with as many cables as DOF.
"""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

import numpy as np

from ..exceptions import ModelError
from ._arg_types import payload_kg
from ._output import JsonStream, cell, stdout_errors
from ._poses_args import add_pose_arguments, pose_chunks_from_args

if TYPE_CHECKING:
    from ..cables import StaticsResult
    from ..robot import Robot

__all__ = ["add_parser", "run", "require_square", "statics_json", "statics_table", "MODEL_NAMES"]

#: the names of ``wrenchset.cables.MODELS``, in its order: the parser lists them without importing the
#: cable models and their kernels (the tests check that the two agree).
MODEL_NAMES = ("massless", "parabolic", "catenary", "elastic-catenary")


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add the ``statics`` sub-command to ``sub``, with :func:`run` as its ``func``."""
    p = sub.add_parser(
        "statics", help="cable forces and tensions of a robot with as many cables as DOF",
        description="Statics of a robot with as many cables as DOF (m = n) at one pose or at the poses "
                    "of a CSV file: tau_x, tau_z, the tension at both ends, the maximal tension, the cable "
                    "length and the validity ratio of every cable (SI units).")
    p.add_argument("config", help="robot file (YAML)")
    p.add_argument("--model", required=True, choices=MODEL_NAMES, help="cable model")
    p.add_argument("--payload", type=payload_kg, metavar="KG",
                   help="payload at the centre of mass [kg] (default: the robot's minimal payload)")
    add_pose_arguments(p)
    p.add_argument("--json", action="store_true", help="print JSON instead of a table (one line per pose)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print or write the statics at the poses ``args`` name; exit status 0.

    Errors are raised, for :func:`wrenchset.cli.main` to print as one line.
    """
    from ..exchange.robot_reader import load_robot
    from ..statics import solve_statics

    robot = load_robot(args.config)
    require_square(robot, args.config)
    payload = robot.payload_min if args.payload is None else args.payload
    stream, start = None, 0
    for poses in pose_chunks_from_args(args):
        # A pose that fails gets its status; the floating-point warnings it raises on the way say no more.
        with np.errstate(all="ignore"):
            result = solve_statics(robot, poses, model=args.model, payload=args.payload)
        with stdout_errors():
            if args.json:
                if stream is None:
                    stream = JsonStream(sys.stdout, _json_head(result, robot, payload))
                stream.write(result.to_records())
            else:
                print(statics_table(result, robot, payload, start=start, title=start == 0))
        start += len(poses)
    if stream is not None:
        with stdout_errors():
            stream.close()
    return 0


def require_square(robot: Robot, config: str) -> None:
    """Refuse a robot whose statics is not square, saying what to use instead."""
    if robot.m != robot.n:
        raise ModelError(f"{config}: {robot.name} has {robot.m} cables for {robot.n} DOF; the square statics "
                         f"needs as many cables as DOF. For a redundant robot choose a tension distribution "
                         f"with `wrenchset distribute {config}`")


def _json_head(result: StaticsResult, robot: Robot, payload: float) -> dict:
    return {"robot": robot.name, "model": result.model, "payload": payload}


def statics_json(result: StaticsResult, robot: Robot, payload: float) -> dict:
    """The JSON document of ``wrenchset statics --json`` (which writes it a chunk of poses at a time)."""
    return {**_json_head(result, robot, payload), "poses": result.to_records()}


_COLUMNS = (("tau_x", "tau_x [N]"), ("tau_z", "tau_z [N]"), ("tension_a", "T_A [N]"), ("tension_b", "T_B [N]"),
            ("tension_max", "T_max [N]"), ("length", "length [m]"), ("validity_ratio", "ratio (Eq 13)"))


def statics_table(result: StaticsResult, robot: Robot, payload: float, start: int = 0, title: bool = True) -> str:
    """A readable table per pose: one line per cable.

    ``start``: poses before these (numbered from ``start + 1``); ``title``:
    begin with the line naming robot, model and payload.
    """
    c = result.cables
    names = list(robot.cable_names)
    name_width = max(5, *(len(n) for n in names))
    head = f"{'cable':<{name_width}}" + "".join(f"{title:>15}" for _, title in _COLUMNS)
    lines = [f"{robot.name}: {result.model} cables, payload {payload:g} kg"] if title else []
    for p, label in enumerate(result.status_labels()):
        pos = " ".join(f"{v:g}" for v in result.poses.position[p])
        rpy = " ".join(f"{v:g}" for v in result.poses.rpy[p])
        if result.reason[p]:
            label += f" ({result.reason[p]})"
        lines += ["", f"pose {start + p + 1}: position [{pos}] m, rpy [{rpy}] rad: {label}", head]
        for i, name in enumerate(names):
            cells = "".join(cell(getattr(c, key)[p, i]) for key, _ in _COLUMNS)
            lines.append(f"{name:<{name_width}}{cells}")
    return "\n".join(lines)

