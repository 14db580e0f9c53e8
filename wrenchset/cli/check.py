"""``wrenchset check CONFIG``: validate a robot file and summarise it."""

from __future__ import annotations

import argparse


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("check", help="validate a robot file and summarise the robot",
                       description="Validate a robot file; print a summary, or the problems found "
                                   "(one line each, exit status 2).")
    p.add_argument("config", help="robot file (YAML)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..exchange.robot_reader import load_robot

    # The reader's limits make a RecursionError or a MemoryError unreachable; if one came, main
    # would still print it as one line.
    robot = load_robot(args.config)
    print(robot.summary())
    print(f"{args.config}: ok")
    return 0
