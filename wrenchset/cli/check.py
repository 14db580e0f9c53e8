"""``wrenchset check CONFIG``: validate a robot file and summarise it."""

from __future__ import annotations

import argparse

from ..exceptions import ConfigError


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("check", help="validate a robot file and summarise the robot",
                       description="Validate a robot file; print a summary, or the problems found "
                                   "(one line each, exit status 2).")
    p.add_argument("config", help="robot file (YAML)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..exchange.robot_reader import load_robot

    try:
        robot = load_robot(args.config)
    except (RecursionError, MemoryError) as exc:
        # The reader's limits should make these unreachable; a file must still get one line, not a traceback.
        raise ConfigError(args.config, [("", f"the file is too large or nested too deeply to check "
                                             f"({type(exc).__name__})")]) from None
    print(robot.summary())
    print(f"{args.config}: ok")
    return 0
