"""Writing wrench-set meshes to STL, OBJ, PLY and GLB files, with their units.

trimesh writes the geometry; wrenchset adds what a mesh of wrenches needs to
be read correctly: what the three coordinates are and their units (forces in
[N], moments in [N m]), stated inside the file:

* STL: the 80-byte header of the binary file;
* OBJ: ``#`` comment lines at the top;
* PLY: ``comment`` lines in the header;
* GLB: the scene's ``extras`` (``scene.metadata`` once read by trimesh),
  and each mesh's own ``extras``.

A GLB file can also hold a whole scene (:func:`export_scene`): the available
wrench set, the required wrench set as a second mesh and the point of worst
capacity margin as a small sphere.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import trimesh
from trimesh.exchange.obj import export_obj

from .._files import write_bytes
from ..aws.mesh import AXES, AXIS_UNITS, convex_hull_mesh
from ..exceptions import ExportError, FlatSetError

__all__ = ["FORMATS", "export_mesh", "export_scene", "marker_mesh", "set_mesh", "units_line"]

#: file formats :func:`export_mesh` writes, by file extension.
FORMATS: tuple[str, ...] = ("stl", "obj", "ply", "glb")

#: names of the geometries in a scene written by :func:`export_scene`.
SCENE_NAMES = {"aws": "available_wrench_set", "required": "required_wrench_set", "worst": "worst_margin_point"}

#: RGBA colours of the scene's geometries.
_COLOURS = {"aws": (70, 130, 220, 150), "required": (240, 150, 30, 255), "worst": (220, 30, 30, 255)}

#: marker radius and required-set thickness, as a fraction of the available set's largest extent.
_MARKER_FRACTION = 0.015


def file_format(path: str | Path, allowed: Sequence[str] = FORMATS) -> str:
    """The format of ``path`` from its extension, or an :class:`ExportError`."""
    ext = Path(path).suffix.lower().lstrip(".")
    if ext not in allowed:
        shown = ", ".join(f".{f}" for f in allowed)
        raise ExportError(f"{path}: unknown export format {Path(path).suffix or '(no extension)'!r}; "
                          f"give a file name ending in one of {shown}")
    return ext


def axes_of(mesh: trimesh.Trimesh) -> tuple[list[str], list[str]]:
    """Axis names and units of a wrench-set mesh (forces in [N] when unstated)."""
    meta = mesh.metadata
    return list(meta.get("axes", AXES[:3])), list(meta.get("axis_units", AXIS_UNITS[:3]))


def units_line(mesh: trimesh.Trimesh) -> str:
    """One line stating what the mesh is and its coordinates' units.

    For example ``wrenchset force-slice: x=Fx [N], y=Fy [N], z=Fz [N]``.
    """
    axes, units = axes_of(mesh)
    coords = ", ".join(f"{c}={a} [{u}]" for c, a, u in zip("xyz", axes, units, strict=True))
    return f"wrenchset {mesh.metadata.get('view', 'wrench set')}: {coords}"


def _stl(mesh: trimesh.Trimesh) -> bytes:
    data = bytearray(trimesh.exchange.stl.export_stl(mesh))
    # a binary STL header must not start with "solid", which marks an ASCII file
    data[:80] = units_line(mesh).encode("ascii", "replace")[:80].ljust(80, b" ")
    return bytes(data)


def _obj(mesh: trimesh.Trimesh) -> bytes:
    return export_obj(mesh, include_normals=False, include_texture=False, header=units_line(mesh)).encode()


def _ply(mesh: trimesh.Trimesh) -> bytes:
    data = trimesh.exchange.ply.export_ply(mesh, encoding="binary")
    head, sep, body = data.partition(b"end_header\n")
    lines = head.decode("ascii").splitlines(keepends=True)
    lines.insert(2, f"comment {units_line(mesh)}\n")
    return "".join(lines).encode("ascii") + sep + body


def _scene_metadata(mesh: trimesh.Trimesh, extra: dict[str, Any] | None) -> dict[str, Any]:
    axes, units = axes_of(mesh)
    return {"generator": "wrenchset", "axes": axes, "axis_units": units, "description": units_line(mesh),
            **(extra or {})}


def _glb(mesh: trimesh.Trimesh) -> bytes:
    scene = trimesh.Scene(metadata=_scene_metadata(mesh, None))
    scene.add_geometry(mesh, geom_name=SCENE_NAMES["aws"])
    return trimesh.exchange.gltf.export_glb(scene)


_WRITERS = {"stl": _stl, "obj": _obj, "ply": _ply, "glb": _glb}


def export_mesh(mesh: trimesh.Trimesh, path: str | Path) -> Path:
    """Write one wrench-set mesh; the format follows the extension.

    Parameters
    ----------
    mesh
        A mesh from :mod:`wrenchset.aws.mesh` (coordinates in [N] / [N m],
        named in ``mesh.metadata``).
    path
        Ending in ``.stl``, ``.obj``, ``.ply`` or ``.glb``.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    ExportError
        The extension is not one of :data:`FORMATS`.
    OSError
        The file cannot be written (its ``filename`` is ``path``).

    The file is written whole or not at all, by atomic replace in its own
    folder: a symbolic link at ``path`` is replaced, not written through.
    """
    fmt = file_format(path)
    return write_bytes(path, _WRITERS[fmt](mesh))


def marker_mesh(point: np.ndarray, radius: float, metadata: dict[str, Any] | None = None) -> trimesh.Trimesh:
    """A small closed sphere centred on ``point`` (3,), to mark it in a scene."""
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=radius)
    sphere.apply_translation(np.asarray(point, dtype=float))
    sphere.metadata.update(metadata or {})
    return sphere


def set_mesh(points: np.ndarray, thickness: float, metadata: dict[str, Any] | None = None) -> trimesh.Trimesh:
    """The convex hull of ``points`` (k, 3) as a closed mesh, thickened when flat.

    A required wrench set is often a point or a segment (the payload range
    along Fz); to be seen, and to stay a closed mesh, a set with no volume is
    drawn as its Minkowski sum with a ball of radius ``thickness``.
    """
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    try:
        return convex_hull_mesh(pts, metadata)
    except FlatSetError:
        ball = trimesh.creation.icosphere(subdivisions=1, radius=thickness).vertices
        return convex_hull_mesh((pts[:, None, :] + ball[None, :, :]).reshape(-1, 3), metadata)


def export_scene(path: str | Path, aws: trimesh.Trimesh, required: np.ndarray | None = None,
                 worst: np.ndarray | None = None, metadata: dict[str, Any] | None = None) -> Path:
    """Write a GLB scene: the available set, the required set and its worst point.

    Parameters
    ----------
    path
        Ending in ``.glb``.
    aws
        The mesh of the available wrench set (or of its slice / projection).
    required : ndarray (k, 3), optional
        The required wrench set's vertices in the mesh's coordinates; drawn
        as their hull (:func:`set_mesh`), thickened when flat.
    worst : ndarray (3,), optional
        The required wrench of worst capacity margin, drawn as a sphere.
    metadata : dict, optional
        Added to the scene's ``extras`` (capacity margin, pose, robot name).

    Geometries are named ``available_wrench_set``, ``required_wrench_set`` and
    ``worst_margin_point``; marker sizes are 1.5 % of the available set's
    largest extent.  The file is written atomically, as by :func:`export_mesh`.
    """
    file_format(path, ("glb",))
    size = _MARKER_FRACTION * float(np.max(aws.extents))
    scene = trimesh.Scene(metadata=_scene_metadata(aws, metadata))
    parts = {"aws": aws}
    if required is not None:
        parts["required"] = set_mesh(required, size, {"view": "required wrench set"})
    if worst is not None:
        parts["worst"] = marker_mesh(worst, size, {"view": "worst capacity margin"})
    axes, units = axes_of(aws)
    for key, mesh in parts.items():
        mesh = mesh.copy()
        mesh.metadata.update({"axes": axes, "axis_units": units})
        mesh.visual = trimesh.visual.ColorVisuals(mesh, face_colors=_COLOURS[key])
        scene.add_geometry(mesh, geom_name=SCENE_NAMES[key])
    return write_bytes(path, trimesh.exchange.gltf.export_glb(scene))
