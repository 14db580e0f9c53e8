"""``wrenchset compare CONFIG [--height Z] [--payload KG] [--resolution N] [--out DIR]``:
massless and parabolic cables against the elastic catenary over a workspace
section (Section VI of the paper), written as maps, a CSV and ``summary.json``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from .._files import check_folder, path_slug
from .._optional import check_extra
from ..exceptions import SweepError
from ._arg_types import finite_number, payload_kg, whole_number
from .statics import require_square

__all__ = ["add_parser", "run", "default_out"]

#: summary lines printed after a run: key of summary.json -> label.
_PRINTED = (
    ("max_error_parabolic", "max tension error, parabolic"),
    ("max_error_parabolic_valid", "  where the validity ratio >= 1"),
    ("max_error_massless", "max tension error, massless"),
    ("max_length_error_parabolic", "max length error, parabolic"),
    ("max_length_error_massless", "max length error, massless"),
    ("valid_fraction", "validity ratio >= 1 on"),
)


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add the ``compare`` sub-command to ``sub``, with :func:`run` as its ``func``."""
    p = sub.add_parser(
        "compare", help="compare the cable models over a workspace section (the paper's Section VI)",
        description="Solve the statics with massless, parabolic and elastic-catenary cables at the poses of "
                    "the workspace section at height Z, and write maps of the minimal validity ratio and of "
                    "the relative errors on maximal tension and cable length against the elastic catenary, "
                    "a per-pose CSV (poses.csv) and summary.json (errors as fractions).")
    p.add_argument("config", help="robot file (YAML) with a workspace region and the cables' axial_stiffness")
    p.add_argument("--height", type=finite_number, metavar="Z",
                   help="height of the section [m] (default: the bottom of the workspace)")
    p.add_argument("--payload", type=payload_kg, metavar="KG",
                   help="payload at the centre of mass [kg] (default: the robot's minimal payload)")
    p.add_argument("--resolution", type=whole_number(2), default=41, metavar="N",
                   help="grid points along each axis of the section's bounding square (default 41)")
    p.add_argument("--out", metavar="DIR",
                   help="output folder (default: reports/<config name>/z<Z>_payload<KG>)")
    p.add_argument("--yes", action="store_true",
                   help="start even when the size estimate (memory, disk, time) is over the limits")
    p.set_defaults(func=run)


def default_out(config: str, height: float, payload: float) -> Path:
    """``reports/<config stem>/z<Z>_payload<KG>``, relative to the working folder (the stem made a
    path slug, :func:`wrenchset._files.path_slug`).
    """
    return Path("reports") / path_slug(Path(config).stem, "robot") / f"z{height:g}_payload{payload:g}"


def run(args: argparse.Namespace) -> int:
    """Compare the cable models over the section ``args`` name and write the results; exit status 0.

    Errors are raised, for :func:`wrenchset.cli.main` to print as one line.
    """
    check_extra("report", "wrenchset compare", ["matplotlib"])
    from ..exchange.robot_reader import load_robot
    from ..report.compare import compare_models, write_comparison
    from ..sweep.estimate import check_limits, default_limits, estimate_comparison
    from ..workspace import section_grid

    robot = load_robot(args.config)
    require_square(robot, args.config)
    payload = robot.payload_min if args.payload is None else args.payload
    height = section_grid(robot, args.height, 2).z  # refuses a missing workspace or a height outside it, now
    out = Path(args.out) if args.out else default_out(args.config, height, payload)
    estimate = estimate_comparison(robot, args.resolution)
    over = check_limits(estimate, default_limits(out))
    if over and not args.yes:
        raise SweepError(f"{args.config}: this comparison would take {'; '.join(over)} ({estimate.poses:,} "
                         f"poses). Lower --resolution, or pass --yes to start it anyway")
    check_folder(out)  # made when the comparison is written
    comparison = compare_models(robot, args.height, args.payload, args.resolution)
    write_comparison(comparison, out)
    summary = comparison.summary()
    print(f"{robot.name}: {summary['poses']} poses at z = {comparison.grid.z:g} m, payload {comparison.payload:g} kg, "
          f"{summary['excluded_poses']} excluded (slack, singular or not converged)")
    for key, label in _PRINTED:
        value = summary[key]
        print(f"  {label:<34} {'-' if value is None else f'{100 * value:.4g} %'}")
    print(f"wrote {out}")
    return 0
