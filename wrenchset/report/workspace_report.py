"""The workspace feasibility report of a sweep: files a designer can send on.

:func:`write_workspace_report` turns a finished sweep
(:class:`wrenchset.sweep.SweepResult`) into, in one folder:

=========================  ====================================================
``report.html``            self-contained page (figures, scripts and data
                           embedded; opens offline) with the headline figures,
                           the maps and interactive 3-D views
``summary.md``,            headline figures (:mod:`wrenchset.report.summary`)
``summary.json``
``poses.parquet``,         the per-pose table, one row per pose
``poses.csv``              (:mod:`wrenchset.report.tables`)
``maps/*.png``             section maps at chosen heights: validity ratio
                           (Eq 13, like Figs 4-6), feasibility with the
                           massless disagreements marked, margin, tension
``meshes/workspace.glb``,  boundary of the wrench-feasible workspace
``meshes/workspace.stl``   (marching cubes on the feasibility lattice)
``meshes/aws-*.glb|stl``   the AWS slices shown, at the worst and best poses
=========================  ====================================================

Every file is written whole or not at all, inside the folder, never through
a symbolic link (:mod:`wrenchset._files`).
"""

from __future__ import annotations

import json
import logging
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from .._files import atomic_path, output_folder, subfolder, write_bytes, write_text
from .._jit import cache_dir, compile_seconds
from .._json import finite_or_none
from .._optional import require
from ..poses import as_poses
from ..sweep import SweepResult
from ..workspace import RegionLattice, SectionGrid
from .figures import DEFAULT_DPI, SectionMaps
from .html import Section, packed_plotlyjs, page_html, sections_html
from .summary import position_aggregates, summarize, summary_markdown
from .tables import arrow_table, write_csv, write_parquet

__all__ = ["write_workspace_report", "lattice_section", "feasible_boundary_mesh", "ReportFiles"]

log = logging.getLogger(__name__)

#: at most this many lattice points are drawn in the 3-D view of the workspace.
_MAX_POINTS_3D = 20_000


@dataclass(frozen=True)
class ReportFiles:
    """Paths of the files a report wrote (``notes``: what was left out and why;
    ``run``: the summary's run times [s], see :func:`~wrenchset.report.summary.run_times`).
    """

    html: Path
    summary_json: Path
    summary_md: Path
    tables: list[Path]
    maps: list[Path]
    meshes: list[Path]
    notes: list[str]
    run: dict | None = None

    def all(self) -> list[Path]:
        """Every file written: the HTML page, the summaries, the tables, the maps and the meshes."""
        return [self.html, self.summary_json, self.summary_md, *self.tables, *self.maps, *self.meshes]


def lattice_section(lattice: RegionLattice, layer: int) -> tuple[SectionGrid, np.ndarray]:
    """The horizontal section of the lattice at z-layer ``layer``, and the
    lattice point ids (into ``lattice.points``) of its poses.
    """
    ids = lattice.to_volume(np.arange(len(lattice.points), dtype=float))[:, :, layer].T  # (ny, nx)
    inside = np.isfinite(ids)
    order = ids[inside].astype(np.int64)
    grid = SectionGrid(lattice.axes[0], lattice.axes[1], float(lattice.axes[2][layer]), inside,
                       as_poses(lattice.points[order]))
    return grid, order


def _layers(lattice: RegionLattice, heights) -> list[int]:
    z = lattice.axes[2]
    if heights is None:
        return sorted({0, len(z) // 2, len(z) - 1})
    return sorted({int(np.argmin(np.abs(z - h))) for h in heights})


def feasible_boundary_mesh(lattice: RegionLattice, feasible: np.ndarray) -> trimesh.Trimesh | None:
    """Closed mesh [m] of the boundary of the feasible lattice points, by
    marching cubes on the feasibility lattice; None when it has no volume.
    """
    marching_cubes = require("skimage.measure", "report", "the feasible workspace's boundary mesh").marching_cubes

    if np.any(lattice.spacing == 0) or not np.any(feasible):
        return None
    volume = np.zeros(np.array(lattice.inside.shape) + 2)
    volume[1:-1, 1:-1, 1:-1] = lattice.to_volume(feasible.astype(float), fill=0.0)
    h = lattice.spacing
    verts, faces, _, _ = marching_cubes(volume, level=0.5, spacing=tuple(h))
    origin = np.array([a[0] for a in lattice.axes]) - h
    mesh = trimesh.Trimesh(verts + origin, faces[:, ::-1], process=True)
    mesh.fix_normals()
    mesh.metadata.update({"name": "wrench-feasible workspace", "units": "m"})
    return mesh


def _export(mesh: trimesh.Trimesh, folder: Path, stem: str) -> list[Path]:
    out = []
    for suffix in ("glb", "stl"):
        path = folder / f"{stem}.{suffix}"
        with atomic_path(path) as tmp:
            mesh.export(str(tmp), file_type=suffix)
        out.append(path)
    return out


def _maps(result: SweepResult, per_point: dict[str, np.ndarray], folder: Path, heights, dpi: int) -> list[Path]:
    robot, lattice = result.plan.robot, result.plan.lattice
    orient = "" if len(result.plan.orientations) == 1 else " (worst orientation)"
    canvas = None
    paths = []
    for layer in _layers(lattice, heights):
        grid, ids = lattice_section(lattice, layer)
        if not len(ids):
            continue
        if canvas is None:  # every section of the lattice has the same axes
            canvas = SectionMaps(grid.x, grid.y, region=robot.workspace, dpi=dpi)

        def image(name: str, grid=grid, ids=ids) -> np.ndarray:
            return grid.to_image(np.asarray(per_point[name][ids], dtype=float))

        z = grid.z
        tag = f"z{z:+.2f}".replace(".", "p")
        disagree = np.asarray(per_point["models_disagree"][ids], dtype=bool)
        maps: dict[str, dict[str, Any]] = {
            "validity": dict(image=image("validity_min"), contours=(1.0,), cmap="viridis",
                             title=f"minimal validity ratio tau_x/(rho g L), z = {z:g} m{orient}",
                             label="ratio (Eq 13) [-]"),
            "feasibility": dict(image=image("feasible"), marked=grid.poses.position[disagree, :2],
                                marked_label="massless verdict differs", cmap="RdYlGn", vmin=0, vmax=1,
                                title=f"wrench feasibility, payload range, z = {z:g} m{orient}",
                                label="feasible (1) / not (0)"),
            "tension": dict(image=image("tension_peak_heavy"), cmap="magma",
                            title=f"largest tension at {robot.payload_max:g} kg, z = {z:g} m{orient}",
                            label="max tension [N]"),
        }
        if np.any(np.isfinite(per_point["margin"][ids])):
            maps["margin"] = dict(image=image("margin"), contours=(0.0,), cmap="coolwarm_r",
                                  title=f"capacity margin, z = {z:g} m{orient}", label="margin [N]")
        for name, spec in maps.items():
            paths.append(write_bytes(folder / f"{name}-{tag}.png", canvas.png(**spec)))
    return paths


def _aws_meshes(result: SweepResult, summary: dict, notes: list[str]) -> list[tuple[str, trimesh.Trimesh]]:
    """The AWS at the worst and the best pose (by capacity margin): as it is for
    a 3-DOF robot, its slice at zero moment (the available force set) for a
    spatial one.
    """
    from ..aws import available_wrench_set, wrench_set_view

    out = []
    for label in ("worst", "best"):
        where = summary["margin"][label]
        if where is None:
            continue
        try:
            aws = available_wrench_set(result.plan.robot, where["position"], np.radians(where["rpy_deg"]))
            mesh = wrench_set_view(aws)
        except Exception as exc:  # noqa: BLE001 - a report without one view beats no report
            notes.append(f"AWS at the {label} pose: {exc}")
            continue
        mesh.metadata["pose"] = where
        out.append((label, mesh))
    return out


def write_workspace_report(result: SweepResult, out: str | Path, *, heights=None, dpi: int = DEFAULT_DPI,
                           interactive: bool = True) -> ReportFiles:
    """Write the report of a finished sweep into the folder ``out``.

    Parameters
    ----------
    result
        From :func:`wrenchset.sweep.run_sweep`.
    out
        Report folder (created when missing).
    heights : sequence of float, optional
        [m] heights of the section maps (the nearest lattice layers); default
        the bottom, middle and top layers.
    dpi
        Resolution of the PNG maps.
    interactive
        Embed the interactive 3-D views (plotly) in ``report.html``.

    Returns
    -------
    ReportFiles

    Notes
    -----
    The summary's run times (``summary["run"]``) get ``writing_seconds``:
    the wall time [s] of this call up to the three summary files themselves
    (``summary.md``, ``summary.json``, ``report.html``: their text holds the
    figure, and writing it is a matter of milliseconds), less the compilation
    of kernels during it (the AWS views compile theirs on a first run), which
    is added to ``compile_seconds``.

    Raises
    ------
    SweepError
        ``out/maps`` or ``out/meshes`` is a symbolic link or not a folder.
    OSError
        ``out`` cannot be made or written, or a file cannot be written (no
        space left...); its ``filename`` names the path.
    """
    t0, c0 = time.perf_counter(), compile_seconds()
    out = output_folder(out)
    map_dir, mesh_dir = subfolder(out, "maps"), subfolder(out, "meshes")
    notes: list[str] = []
    tables = [out / "poses.parquet", out / "poses.csv"]
    require("pyarrow", "report", "the report's Parquet table")
    # Arrow's writers and zlib run without the GIL: the tables and the packed
    # plotly.js are made on other threads while this one draws.
    with ThreadPoolExecutor(max_workers=2, thread_name_prefix="wrenchset-report") as pool:
        table = arrow_table(result.columns)
        written = [pool.submit(write_parquet, table, tables[0]), pool.submit(write_csv, table, tables[1])]
        # packed once, then read from wrenchset's cache folder (beside the compiled kernels)
        plotlyjs = pool.submit(packed_plotlyjs, cache_dir().parent) if interactive else None
        summary = summarize(result)
        per_point = position_aggregates(result)

        maps = _maps(result, per_point, map_dir, heights, dpi)
        meshes: list[Path] = []
        boundary = feasible_boundary_mesh(result.plan.lattice, per_point["feasible"])
        if boundary is None:
            notes.append("workspace mesh: no feasible volume (a flat region, or no feasible point)")
        else:
            meshes += _export(boundary, mesh_dir, "workspace")
        slices = _aws_meshes(result, summary, notes)
        for label, mesh in slices:
            meshes += _export(mesh, mesh_dir, f"aws-{label}")
        summary["notes"] = notes

        sections = [Section("Sections of the workspace", images=maps)]
        if interactive:
            sections.append(Section("Wrench-feasible workspace (3-D)", figures=[
                workspace_figure(result, per_point, boundary, max_points=_MAX_POINTS_3D)]))
            if slices:
                sections.append(Section("Available wrench set at the worst and best poses (3-D)",
                                        figures=[aws_figure(label, summary["margin"][label], mesh)
                                                 for label, mesh in slices]))
        body = sections_html(sections)
        for job in written:
            job.result()
        js = plotlyjs.result() if plotlyjs is not None and any(s.figures for s in sections) else None

    compiled = max(0.0, compile_seconds() - c0)
    run = summary["run"]
    run["compile_seconds"] = round(run["compile_seconds"] + compiled, 3)
    run["writing_seconds"] = round(max(0.0, time.perf_counter() - t0 - compiled), 3)
    md = summary_markdown(summary)
    paths = {"summary_md": out / "summary.md", "summary_json": out / "summary.json", "html": out / "report.html"}
    write_text(paths["summary_md"], md)
    write_text(paths["summary_json"], json.dumps(finite_or_none(summary), indent=1, allow_nan=False))
    listing = [p.relative_to(out).as_posix() for p in tables + maps + meshes]
    write_text(paths["html"], page_html(title=f"wrenchset workspace report: {result.plan.robot.name}",
                                        summary_md=md, body=body, files=listing, notes=notes, plotlyjs=js))
    return ReportFiles(paths["html"], paths["summary_json"], paths["summary_md"], tables, maps, meshes, notes,
                       dict(run))


# --------------------------------------------------------------------------- interactive views
def workspace_figure(result: SweepResult, per_point: dict[str, np.ndarray], boundary: trimesh.Trimesh | None,
                     max_points: int = _MAX_POINTS_3D):
    """Plotly 3-D view: the feasible workspace's boundary and the lattice points
    coloured by capacity margin (or by largest tension when it is unknown).
    """
    go = require("plotly.graph_objects", "report", "the report's interactive views")

    lattice = result.plan.lattice
    pts = lattice.points
    stride = max(1, -(-len(pts) // max_points))
    keep = np.arange(0, len(pts), stride)
    margin = per_point["margin"]
    by_margin = np.any(np.isfinite(margin))
    color = margin if by_margin else per_point["tension_peak_heavy"]
    feasible = per_point["feasible"]
    fig = go.Figure()
    if boundary is not None:
        v, f = boundary.vertices, boundary.faces
        fig.add_trace(go.Mesh3d(x=v[:, 0], y=v[:, 1], z=v[:, 2], i=f[:, 0], j=f[:, 1], k=f[:, 2], opacity=0.25,
                                color="seagreen", name="feasible workspace boundary", showlegend=True,
                                hoverinfo="skip"))
    for mask, name, symbol in ((feasible, "feasible", "circle"), (~feasible, "not feasible", "x")):
        sel = keep[mask[keep]]
        if not len(sel):
            continue
        fig.add_trace(go.Scatter3d(
            x=pts[sel, 0], y=pts[sel, 1], z=pts[sel, 2], mode="markers", name=name,
            marker=dict(size=2.5, symbol=symbol, color=np.nan_to_num(color[sel]), colorscale="RdBu" if by_margin
                        else "Magma", showscale=name == "feasible",
                        colorbar=dict(title="margin [N]" if by_margin else "max tension [N]")),
            hovertemplate="(%{x:.3f}, %{y:.3f}, %{z:.3f}) m<br>%{marker.color:.4g}<extra>" + name + "</extra>"))
    fig.update_layout(scene=dict(xaxis_title="x [m]", yaxis_title="y [m]", zaxis_title="z [m]", aspectmode="data"),
                      margin=dict(l=0, r=0, t=30, b=0), height=560, legend=dict(x=0, y=1),
                      title="wrench-feasible workspace (every orientation of the set)")
    return fig


def aws_figure(label: str, where: dict, mesh: trimesh.Trimesh):
    """Plotly 3-D view of one AWS slice mesh (axes named by its metadata)."""
    go = require("plotly.graph_objects", "report", "the report's interactive views")

    axes = mesh.metadata.get("axes", ("Fx", "Fy", "Fz"))
    units = mesh.metadata.get("axis_units", ("N", "N", "N"))
    v, f = mesh.vertices, mesh.faces
    fig = go.Figure(go.Mesh3d(x=v[:, 0], y=v[:, 1], z=v[:, 2], i=f[:, 0], j=f[:, 1], k=f[:, 2], opacity=0.6,
                              color="steelblue", flatshading=True, name=f"AWS at the {label} pose"))
    x, y, z = where["position"]
    fig.update_layout(scene=dict(xaxis_title=f"{axes[0]} [{units[0]}]", yaxis_title=f"{axes[1]} [{units[1]}]",
                                 zaxis_title=f"{axes[2]} [{units[2]}]", aspectmode="data"),
                      margin=dict(l=0, r=0, t=30, b=0), height=480,
                      title=f"{label} pose ({x:g}, {y:g}, {z:g}) m, margin {where['value']:.4g} N")
    return fig
