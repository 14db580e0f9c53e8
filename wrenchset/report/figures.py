"""Matplotlib helpers shared by the reports: maps of per-pose values over a
horizontal section of the workspace.

Figures are built on :class:`matplotlib.figure.Figure` with the Agg canvas,
without pyplot, so that writing a report changes no global plotting state and
needs no display.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from .._optional import require
from ..robot import BoxRegion, CylinderRegion, Workspace
from ..workspace import SectionGrid

# matplotlib comes with the [report] extra: without it, say what to install rather than fail deep inside
require("matplotlib", "report", "wrenchset.report.figures")
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

__all__ = ["region_outline", "section_map", "save_figure", "DEFAULT_DPI"]

#: resolution of saved figures [dots per inch]: legible, and small on disk.
DEFAULT_DPI = 100


def region_outline(region: Workspace, points: int = 181) -> np.ndarray:
    """The outline of a workspace region seen from above, (K, 2) [m], closed."""
    if isinstance(region, CylinderRegion):
        a = np.linspace(0.0, 2.0 * np.pi, points)
        return region.center[:2] + region.radius * np.stack([np.cos(a), np.sin(a)], axis=1)
    if isinstance(region, BoxRegion):
        (x0, y0), (x1, y1) = region.min[:2], region.max[:2]
        return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]])
    raise TypeError(f"no outline for a region of type {type(region).__name__}")


def section_map(grid: SectionGrid, values: np.ndarray, *, title: str, label: str,
                region: Workspace | None = None, contours: Sequence[float] = (),
                marked: np.ndarray | None = None, marked_label: str = "",
                cmap: str = "viridis", vmin: float | None = None, vmax: float | None = None) -> Figure:
    """A colour map of one value per pose of a section grid.

    Parameters
    ----------
    grid
        The section (see :func:`wrenchset.workspace.section_grid`).
    values : ndarray (P,)
        One value per pose of ``grid.poses``; NaN is left blank.
    title, label
        Figure title, and colour-bar label (give the unit, e.g. ``"error [%]"``).
    region
        Workspace region whose outline is drawn.
    contours
        Levels drawn as labelled black contour lines (e.g. ``(1.0,)``).
    marked : ndarray (P,) of bool, optional
        Poses drawn with a cross (e.g. those left out of the maxima), listed in
        the legend as ``marked_label``.
    """
    fig = Figure(figsize=(5.6, 4.6), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    image = np.ma.masked_invalid(grid.to_image(np.asarray(values, dtype=float)))
    mesh = ax.pcolormesh(grid.x, grid.y, image, shading="nearest", cmap=cmap, vmin=vmin, vmax=vmax)
    fig.colorbar(mesh, ax=ax, label=label)
    levels = sorted(float(c) for c in contours)
    if levels and image.count() and image.min() < levels[-1] and image.max() > levels[0]:
        lines = ax.contour(grid.x, grid.y, image, levels=levels, colors="k", linewidths=1.2)
        ax.clabel(lines, fmt="%g", fontsize=8)
    if region is not None:
        edge = region_outline(region)
        ax.plot(edge[:, 0], edge[:, 1], color="0.2", linewidth=1.0, label="workspace")
    if marked is not None and np.any(marked):
        xy = grid.poses.position[np.asarray(marked, dtype=bool)]
        ax.plot(xy[:, 0], xy[:, 1], "x", color="crimson", markersize=4, label=marked_label or "marked")
    if region is not None or (marked is not None and np.any(marked)):
        # below the axes, so that it hides no part of the map
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=7, frameon=False)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title, fontsize=10)
    return fig


def save_figure(fig: Figure, path: str | Path, dpi: int = DEFAULT_DPI) -> Path:
    """Write ``fig`` to ``path`` (the format follows the suffix, e.g. ``.png``)."""
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    return path
