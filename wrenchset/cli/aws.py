"""``wrenchset aws CONFIG --position X Y Z``: the available wrench set of one pose.

Prints the facets, the number of vertices, whether the required wrench set
is available and its capacity margin, and the 3-D mesh people look at: the
set itself for a 3-DOF robot, the force slice at a moment (default zero) or
the force projection for a 6-DOF robot.  ``--export`` writes that mesh
(STL, OBJ, PLY; GLB with the required set and its point of worst margin).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from .._files import output_file
from .._json import finite_or_none
from ..exceptions import EmptySetError, FlatSetError, ModelError
from ._arg_types import number_type, payload_kg
from ._output import stdout_errors

if TYPE_CHECKING:
    import trimesh

    from ..aws.available import AvailableWrenchSet

__all__ = ["add_parser", "run", "slice_moment", "aws_json", "aws_text"]


_MOMENT = "moment=MX,MY,MZ with three finite numbers [N m] (for example moment=0,0,0)"
_moment_values = number_type(_MOMENT, count=3)


def slice_moment(text: str) -> tuple[float, float, float]:
    """argparse type of ``--slice``: ``moment=MX,MY,MZ`` [N m]."""
    key, sep, values = text.partition("=")
    if key.strip() == "moment" and sep:
        with contextlib.suppress(argparse.ArgumentTypeError):
            mx, my, mz = cast("list[float]", _moment_values(values))  # count=3: a list of three
            return mx, my, mz
    raise argparse.ArgumentTypeError(f"expected {_MOMENT}, got {text[:40]!r}")


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add the ``aws`` sub-command to ``sub``, with :func:`run` as its ``func``."""
    p = sub.add_parser(
        "aws", help="available wrench set of one pose: facets, capacity margin, 3-D mesh",
        description="The available wrench set (AWS) of one pose with parabolic heavy cables: its facets "
                    "(normal . w <= offset, w = [F; M] in N and N m), its vertices, whether the required "
                    "wrench set (gravity of platform and payload, plus the robot file's disturbances) is "
                    "inside and its capacity margin [N]. A 3-DOF robot's AWS is meshed as it is; a 6-DOF "
                    "robot's through its force slice at a moment (default zero) or its force projection; "
                    "mesh coordinates are forces in N (and moments in N m).")
    p.add_argument("config", help="robot file (YAML)")
    p.add_argument("--position", type=float, nargs=3, metavar=("X", "Y", "Z"), required=True,
                   help="platform position [m]")
    p.add_argument("--rpy", type=float, nargs=3, metavar=("R", "P", "Y"), help="roll, pitch, yaw [rad] (default 0 0 0)")
    p.add_argument("--payload", type=payload_kg, metavar="KG",
                   help="one payload at the centre of mass [kg] (default: every payload of the robot's range)")
    view = p.add_mutually_exclusive_group()
    view.add_argument("--slice", type=slice_moment, metavar="moment=MX,MY,MZ", dest="moment",
                      help="6-DOF robots: mesh the forces available with this moment [N m] (the default view, "
                           "at moment=0,0,0)")
    view.add_argument("--project", choices=["force"],
                      help="6-DOF robots: mesh every available force, whatever the moment")
    p.add_argument("--export", metavar="FILE", help="write the mesh: FILE.stl, .obj, .ply or .glb (GLB adds the "
                                                    "required set and the point of worst margin)")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the available wrench set of the pose ``args`` name (text or JSON); write its mesh with ``--export``.

    Exit status 0; errors are raised, for :func:`wrenchset.cli.main` to print as one line.
    """
    from ..aws import available_wrench_set, required_wrench_set
    from ..exchange.export import file_format
    from ..exchange.robot_reader import load_robot

    robot = load_robot(args.config)
    if robot.n != 6 and (args.moment is not None or args.project is not None):
        flag = "--slice" if args.moment is not None else "--project"
        raise ModelError(f"{args.config}: {robot.name} has {robot.n} DOF ({robot.motion}): its available wrench "
                         f"set is 3-D and is meshed as it is; drop {flag}")
    if args.export is not None:
        # refuse a bad extension, a missing or unwritable folder before computing
        file_format(args.export)
        output_file(args.export)
    aws = available_wrench_set(robot, args.position, args.rpy)
    required = required_wrench_set(robot, payload=args.payload)
    mesh, note = _view(aws, args)
    if args.export is not None:
        _export(args.export, aws, required, mesh, note)
    with stdout_errors():
        if args.json:
            json.dump(aws_json(aws, required, mesh, note, args.export), sys.stdout, indent=2, allow_nan=False)
            sys.stdout.write("\n")
        else:
            print(aws_text(aws, required, mesh, note, args.export))
    return 0


def _view(aws: AvailableWrenchSet, args: argparse.Namespace) -> tuple[trimesh.Trimesh | None, str]:
    """The mesh (None when there is none) and, when there is none, why."""
    from ..aws import wrench_set_view

    if aws.empty:
        return None, f"the available wrench set is empty ({aws.reason})"
    try:
        return wrench_set_view(aws, args.moment, args.project is not None), ""
    except FlatSetError as exc:
        return None, str(exc)


def _export(path: str, aws: AvailableWrenchSet, required, mesh: trimesh.Trimesh | None, note: str) -> None:
    from ..aws import as_required, worst_required_wrench
    from ..exchange.export import export_mesh, export_scene, file_format

    if mesh is None:
        err = EmptySetError if aws.empty else FlatSetError
        raise err(f"{path}: nothing to export: {note}")
    if file_format(path) != "glb":
        export_mesh(mesh, path)
        return
    margin, worst = worst_required_wrench(aws, required)
    R = as_required(aws.robot, required).at(aws.robot, aws.rpy)
    # mesh coordinates are the first three wrench components kept (forces, or Fx, Fz, My)
    export_scene(path, mesh, required=R.corners()[:, :3], worst=worst[:3],
                 metadata={"robot": aws.robot.name, "position_m": aws.position.tolist(),
                           "rpy_rad": aws.rpy.tolist(), "required": R.label, "capacity_margin_N": margin,
                           "characteristic_length_m": aws.characteristic_length})


def aws_json(aws: AvailableWrenchSet, required, mesh: trimesh.Trimesh | None, note: str = "",
             export: str | None = None) -> dict[str, Any]:
    """The JSON document of ``wrenchset aws``.

    ``facets``: ``{"normal": [...], "offset": ...}`` meaning normal . w <= offset
    with w the robot's wrench components (``axes``) in N and N m;
    ``capacity_margin`` [N] is null when the AWS is empty; ``volume`` is the
    mesh's (N^3, or N^2 N m for a planar robot), 0 without a mesh.
    """
    from ..aws import as_required, worst_required_wrench
    from ..robot import WRENCH_NAMES

    robot = aws.robot
    axes = [WRENCH_NAMES[r] for r in robot.wrench_rows]
    doc: dict[str, Any] = {
        "robot": robot.name,
        "position": aws.position.tolist(),
        "rpy": aws.rpy.tolist(),
        "axes": axes,
        "empty": aws.empty,
        "flat": aws.flat,
        "required": as_required(robot, required).label,
        "characteristic_length": aws.characteristic_length,
    }
    if aws.empty:
        doc.update(facets=[], vertex_count=0, feasible=False, capacity_margin=None, worst_wrench=None,
                   reason=aws.reason)
    else:
        margin, worst = worst_required_wrench(aws, required)
        facets = [{"normal": n.tolist(), "offset": float(d)} for n, d in zip(aws.normals, aws.offsets, strict=True)]
        doc.update(facets=facets,
                   vertex_count=int(len(aws.vertices)), feasible=bool(aws.feasible(required)),
                   capacity_margin=finite_or_none(float(margin)), worst_wrench=worst.tolist())
        if aws.flat:
            E, e = aws.equalities
            doc["equalities"] = [{"normal": n.tolist(), "value": float(v)} for n, v in zip(E, e, strict=True)]
    doc["volume"] = float(mesh.volume) if mesh is not None else 0.0
    doc["watertight"] = bool(mesh.is_watertight) if mesh is not None else False
    doc["mesh"] = None if mesh is None else {
        "view": mesh.metadata["view"], "axes": mesh.metadata["axes"], "axis_units": mesh.metadata["axis_units"],
        "moment": mesh.metadata.get("moment"), "vertex_count": int(len(mesh.vertices)),
        "face_count": int(len(mesh.faces)), "winding_consistent": bool(mesh.is_winding_consistent),
        "bounds": np.asarray(mesh.bounds).tolist()}
    if note:
        doc["mesh_note"] = note
    doc["export"] = export
    return doc


def aws_text(aws: AvailableWrenchSet, required, mesh: trimesh.Trimesh | None, note: str = "",
             export: str | None = None) -> str:
    """The readable summary of ``wrenchset aws``."""
    doc = aws_json(aws, required, mesh, note, export)
    robot = aws.robot
    fmt = lambda v: ", ".join(f"{x:g}" for x in v)  # noqa: E731
    lines = [f"robot {robot.name} ({robot.m} cables, {robot.n} DOF) at position ({fmt(aws.position)}) m, "
             f"rpy ({fmt(aws.rpy)}) rad"]
    if aws.empty:
        lines.append(f"available wrench set: empty ({aws.reason})")
    else:
        kind = f"flat, {aws.dimension}-D in" if aws.flat else "in"
        lines.append(f"available wrench set: zonotope {kind} R^{robot.n} [{', '.join(doc['axes'])}], "
                     f"{len(doc['facets'])} facets, {doc['vertex_count']} vertices")
    lines.append(f"required wrench set: {doc['required']}")
    if doc["capacity_margin"] is None:
        lines.append("  feasible: no (nothing is available)")
    else:
        lines.append(f"  feasible: {'yes' if doc['feasible'] else 'no'}, capacity margin "
                     f"{doc['capacity_margin']:.6g} N (moments over {aws.characteristic_length:g} m)")
        lines.append(f"  worst required wrench: [{fmt(np.round(doc['worst_wrench'], 6))}]")
    if mesh is None:
        lines.append(f"mesh: none: {note}")
    else:
        meta = doc["mesh"]
        what = meta["view"] + (f" at moment ({fmt(meta['moment'])}) N m" if meta["moment"] is not None else "")
        units = " x ".join(f"{a} [{u}]" for a, u in zip(meta["axes"], meta["axis_units"], strict=True))
        lines.append(f"mesh: {what}, axes {units}: {meta['vertex_count']} vertices, {meta['face_count']} triangles, "
                     f"volume {doc['volume']:.6g}, {'watertight' if doc['watertight'] else 'NOT watertight'}")
    if export is not None:
        lines.append(f"exported: {export}")
    return "\n".join(lines)
