"""``wrenchset warmup [CONFIG ...]``: compile every kernel the commands use, once."""

from __future__ import annotations

import argparse
import logging
import sys


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add the ``warmup`` sub-command to ``sub``, with :func:`run` as its ``func``."""
    p = sub.add_parser(
        "warmup", help="compile the compiled kernels ahead of use (once per install or update)",
        description="Compile, and cache on disk, every kernel the wrenchset commands use, so that no command "
                    "compiles at its first run. Robot files given also get the batch tension-distribution "
                    "kernel for their number of cables.")
    p.add_argument("configs", nargs="*", metavar="CONFIG", help="robot files (YAML) of your own")
    p.add_argument("--if-needed", action="store_true",
                   help="do nothing when this version's kernels were already warmed up")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Compile the kernels (unless ``--if-needed`` finds them compiled); exit status 0.

    Errors are raised, for :func:`wrenchset.cli.main` to print as one line.
    """
    from .._files import write_text
    from .._jit import cache_dir
    from ..exchange.robot_reader import load_robot
    from ..warmup import marker_path, warm_up

    robots = [load_robot(path) for path in args.configs]
    marker = marker_path()
    if args.if_needed and not robots and marker.is_file():
        return 0

    print(f"wrenchset: compiling the kernels of every command once, into {cache_dir()} ...", file=sys.stderr,
          flush=True)
    notice = logging.getLogger("wrenchset.jit")
    level, notice.level = notice.level, logging.WARNING  # this line says it already
    try:
        report = warm_up(robots)
    finally:
        notice.setLevel(level)
    try:
        write_text(marker, f"{report.steps} steps, {report.compile_seconds:.1f} s of compilation\n")
    except OSError as exc:  # the kernels are cached all the same; only --if-needed will not know it
        print(f"wrenchset: cannot write {marker}: {exc.strerror or exc}", file=sys.stderr)
    print(f"wrenchset: warm-up done in {report.seconds:.1f} s ({report.compile_seconds:.1f} s of it compiling, "
          f"{report.steps} steps); later runs load the kernels from the cache", file=sys.stderr)
    return 0
