"""``wrenchset report CONFIG``: the workspace feasibility report of a robot.

Sweeps the robot file's workspace region at every orientation of a set and
writes ``report.html``, ``summary.md``/``.json``, the per-pose table, maps and
meshes into ``--out`` (default ``reports/<robot name as a path slug>/``).
Chunks are stored as they finish: the same command finishes an interrupted
run, and ``--resume`` continues the sweep stored in ``--out`` with its own
settings.

Every argument is checked, the output folder made and tried, and the report's
size estimated (:mod:`wrenchset.sweep.estimate`) before the sweep starts: a
report over the limits needs ``--yes``.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

from .._files import check_folder, output_folder, path_slug, subfolder
from .._optional import check_extra
from ..exceptions import SweepError
from ._arg_types import heights_list, whole_number
from .progress import ProgressReporter

__all__ = ["add_parser", "run", "default_out"]

_SETTING_OPTIONS = ("resolution", "orientations", "chunk_size", "elastic_samples")


def default_out(robot_name: str) -> Path:
    """``reports/<robot name as a path slug>``: the name can never lead outside ``reports/``."""
    return Path("reports") / path_slug(robot_name)


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add the ``report`` sub-command to ``sub``, with :func:`run` as its ``func``."""
    p = sub.add_parser(
        "report", help="workspace feasibility report (HTML, summary, tables, maps, meshes)",
        description="Sweep the workspace of a robot file and write its feasibility report. Chunks are stored "
                    "as they finish; running the same command again resumes an interrupted run.")
    p.add_argument("config", help="robot file (YAML) with a workspace region")
    p.add_argument("--out", metavar="DIR", help="report folder (default reports/<robot name>/, the name made a "
                                                "safe folder name)")
    p.add_argument("--resolution", type=whole_number(2), metavar="R",
                   help="lattice points along each axis of the workspace's bounding box (default 21)")
    p.add_argument("--orientations", metavar="SPEC",
                   help="orientations in degrees: 'r,p,y[;r,p,y...]' or 'roll=A:B:N,pitch=A:B:N,yaw=A:B:N' "
                        "(default 0,0,0)")
    p.add_argument("--workers", type=whole_number(1), metavar="N",
                   help="local worker processes (default: one per core)")
    p.add_argument("--dask", metavar="ADDRESS",
                   help="run the chunks on the Dask scheduler at ADDRESS, or on a new LocalCluster ('local')")
    p.add_argument("--resume", action="store_true",
                   help="continue the sweep stored in --out with its stored settings (options given here "
                        "must agree with them)")
    p.add_argument("--chunk-size", type=whole_number(1), metavar="N", help="poses per stored chunk (default 20000)")
    p.add_argument("--elastic-samples", type=whole_number(0), metavar="N",
                   help="poses given the elastic-catenary check (default 200)")
    p.add_argument("--heights", type=heights_list, metavar="Z[,Z...]",
                   help="heights [m] of the section maps (default: bottom, middle, top)")
    p.add_argument("--no-interactive", action="store_true", help="leave the 3-D views out of report.html")
    p.add_argument("--yes", action="store_true",
                   help="start even when the size estimate (memory, disk, time) is over the limits")
    p.set_defaults(func=run)


def _settings(args: argparse.Namespace, out: Path):
    from ..sweep.settings import SweepSettings

    given = {k: getattr(args, k) for k in _SETTING_OPTIONS if getattr(args, k) is not None}
    if args.resume:
        from ..sweep.run import stored_settings

        base = stored_settings(out)
        if base is None:
            raise SweepError(f"{out}: no sweep to resume there; run without --resume to start one")
        return replace(base, **given)
    return SweepSettings(**given)


def run(args: argparse.Namespace) -> int:
    """Sweep the workspace and write the report ``args`` describe; exit status 0, or 130 when interrupted.

    Errors are raised, for :func:`wrenchset.cli.main` to print as one line.
    """
    # now rather than after the sweep, which can take hours: writing the report needs them
    check_extra("report", "wrenchset report")
    if args.dask is not None:
        check_extra("dask", "wrenchset report --dask")
    from ..exchange.robot_reader import load_robot
    from ..sweep.estimate import check_limits, default_limits, estimate_report

    robot = load_robot(args.config)
    out = Path(args.out) if args.out else default_out(robot.name)
    settings = _settings(args, out)
    estimate = estimate_report(robot, settings, args.workers)
    over = check_limits(estimate, default_limits(out))
    if over and not args.yes:
        raise SweepError(f"{args.config}: this report would take {'; '.join(over)} ({estimate.poses:,} poses). "
                         f"Lower --resolution or the orientations, or pass --yes to start it anyway")
    check_folder(out)

    from ..report.workspace_report import write_workspace_report
    from ..sweep import plan_sweep, run_sweep

    plan = plan_sweep(args.config, settings)
    output_folder(out)
    for name in ("sweep", "maps", "meshes"):  # refused now when one is a link, not after the sweep
        subfolder(out, name)
    print(f"{robot.name}: {plan.total:,} poses ({len(plan.lattice.points):,} positions x "
          f"{len(plan.orientations)} orientations) in {plan.chunks} chunks -> {out}; estimate "
          f"{estimate.costs()}", file=sys.stderr)
    progress = ProgressReporter("poses")
    try:
        result = run_sweep(plan, out, workers=args.workers, dask=args.dask, progress=progress)
    except KeyboardInterrupt:
        progress.close()
        print(f"wrenchset: interrupted; the finished chunks are stored in {out / 'sweep'}: run the same "
              "command again to resume", file=sys.stderr)
        return 130
    progress.close()
    if result.reused:
        print(f"reused {len(result.reused)} stored chunks, computed {len(result.computed)}", file=sys.stderr)
    files = write_workspace_report(result, out, heights=args.heights, interactive=not args.no_interactive)
    for note in files.notes:
        print(f"note: {note}", file=sys.stderr)
    print(files.summary_md.read_text(encoding="utf-8"))
    print(f"report: {files.html}")
    return 0
