"""The pose arguments shared by the commands that work at given poses:
``(--position X Y Z [--rpy R P Y] | --poses FILE.csv)``."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from ..exceptions import PoseError

if TYPE_CHECKING:
    from ..poses import Poses

__all__ = ["add_pose_arguments", "poses_from_args"]


def add_pose_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--position``/``--poses`` (one of them required) and ``--rpy`` to ``parser``."""
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument("--position", type=float, nargs=3, metavar=("X", "Y", "Z"), help="platform position [m]")
    where.add_argument("--poses", metavar="FILE.csv",
                       help="CSV file with a header and columns x, y, z [m], optionally roll, pitch, yaw [rad]")
    parser.add_argument("--rpy", type=float, nargs=3, metavar=("R", "P", "Y"),
                        help="roll, pitch, yaw [rad] with --position (default 0 0 0)")


def poses_from_args(args: argparse.Namespace) -> Poses:
    """The poses that the arguments of :func:`add_pose_arguments` name.

    Raises
    ------
    PoseError
        ``--rpy`` given with ``--poses``, a bad CSV file or non-finite numbers.
    """
    from ..poses import as_poses, read_poses_csv

    if args.poses is not None:
        if args.rpy is not None:
            raise PoseError("--rpy goes with --position; with --poses give the orientation in the CSV's "
                            "roll, pitch, yaw columns")
        return read_poses_csv(args.poses)
    return as_poses(args.position, args.rpy)
