"""``wrenchset check CONFIG``: validate a robot file and summarise it."""

from __future__ import annotations

import argparse


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add the ``check`` sub-command to ``sub``, with :func:`run` as its ``func``."""
    p = sub.add_parser("check", help="validate a robot file and summarise the robot",
                       description="Validate a robot file; print a summary, or the problems found "
                                   "(one line each, exit status 2).")
    p.add_argument("config", help="robot file (YAML)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the summary of the robot file ``args.config``; exit status 0.

    Errors are raised, for :func:`wrenchset.cli.main` to print as one line.
    """
    from ..exchange.robot_reader import load_robot

    # The reader's limits make a RecursionError or a MemoryError unreachable; if one came, main
    # would still print it as one line.
    robot = load_robot(args.config)
    print(robot.summary())
    print(f"{args.config}: ok")
    return 0
