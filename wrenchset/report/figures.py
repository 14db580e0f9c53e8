"""Matplotlib helpers shared by the reports: maps of per-pose values over a
horizontal section of the workspace.

Figures are built on :class:`matplotlib.figure.Figure` with the Agg canvas,
without pyplot, so that writing a report changes no global plotting state and
needs no display.  :func:`section_map` makes one figure;
:class:`SectionMaps` draws many maps of the sections of one lattice on one
figure of fixed layout, drawing once what the maps share.
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path
from typing import Any, cast

import numpy as np

from .._files import atomic_path
from .._optional import require
from ..regions import BoxRegion, CylinderRegion, Workspace
from ..workspace import SectionGrid

# matplotlib comes with the [report] extra: without it, say what to install rather than fail deep inside
require("matplotlib", "report", "wrenchset.report.figures")
import matplotlib  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.colors import Normalize  # noqa: E402
from matplotlib.contour import QuadContourSet  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from PIL import Image, PngImagePlugin  # noqa: E402  (matplotlib's own PNG writer)

__all__ = ["region_outline", "section_map", "save_figure", "SectionMaps", "DEFAULT_DPI"]

#: resolution of saved figures [dots per inch]: legible, and small on disk.
DEFAULT_DPI = 100

#: [in] size of a map's figure
_MAP_SIZE = (5.6, 4.6)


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
    """Write ``fig`` to ``path`` (the format follows the suffix, e.g. ``.png``), atomically
    (:func:`wrenchset._files.atomic_path`: never through a symbolic link).
    """
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format=path.suffix.lstrip(".").lower() or None)
    return path


def _png(rgba: np.ndarray, dpi: int) -> bytes:
    """An Agg canvas's pixels (H, W, 4) as PNG bytes, with the metadata that
    ``Figure.savefig`` writes; RGB when every pixel is opaque (a quarter less
    to compress), and zlib's level 3 rather than 6 (a file as small, made in
    two thirds of the time).
    """
    mode = "RGBA"
    if np.all(rgba[..., 3] == 255):
        rgba, mode = np.ascontiguousarray(rgba[..., :3]), "RGB"
    image = Image.frombuffer(mode, (rgba.shape[1], rgba.shape[0]), np.require(rgba, requirements="C"), "raw",
                             mode, 0, 1)
    info = PngImagePlugin.PngInfo()
    info.add_text("Software", f"Matplotlib version{matplotlib.__version__}, https://matplotlib.org/")
    buffer = io.BytesIO()
    image.save(buffer, format="png", pnginfo=info, dpi=(dpi, dpi), compress_level=3)
    return buffer.getvalue()


class SectionMaps:
    """Colour maps of values over horizontal sections of one lattice, as PNG.

    One figure serves every map.  What no map changes (the axes, their
    ticks and labels) is drawn once, into a frame image; a map is that frame
    with what it changes drawn over it (values, contours, outline, marks,
    title, legend, colour bar).  The layout is fixed rather than computed for
    each map (matplotlib's constrained layout draws a figure twice): the map
    keeps its aspect ratio, the colour bar has its height, the legend lies
    below the axes.

    Parameters
    ----------
    x, y : ndarray
        [m] the lattice's axes (``SectionGrid.x`` and ``.y``) of every map.
    region
        Workspace region whose outline is drawn.
    dpi
        Resolution of the PNG images.
    """

    # [in] room at the left (y labels), bottom (x labels, legend), top
    # (title) and right (colour bar and its labels) of the map
    _LEFT, _BOTTOM, _TOP, _RIGHT = 0.75, 0.95, 0.4, 1.35
    _BAR_PAD, _BAR_WIDTH = 0.15, 0.18
    #: [in] the tallest map's axes
    _MAX_HEIGHT = 4.5

    def __init__(self, x: np.ndarray, y: np.ndarray, *, region: Workspace | None = None,
                 dpi: int = DEFAULT_DPI):
        self.dpi = dpi
        fig = Figure(figsize=_MAP_SIZE, dpi=dpi)
        self._canvas = FigureCanvasAgg(fig)  # fig.canvas, with the Agg buffer's methods
        ax = fig.add_axes((0, 0, 1, 1))
        self._x, self._y = x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        self._mesh = ax.pcolormesh(x, y, np.ma.masked_all((len(y), len(x))), shading="nearest",
                                   norm=Normalize(0.0, 1.0))
        self._outline = None
        if region is not None:
            edge = region_outline(region)
            self._outline, = ax.plot(edge[:, 0], edge[:, 1], color="0.2", linewidth=1.0, label="workspace")
        self._marks, = ax.plot([], [], "x", color="crimson", markersize=4)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        # the view is the mesh's and the outline's; contours added later must not move it
        ax.autoscale_view()
        (x0, x1), (y0, y1) = ax.set_xlim(ax.get_xlim()), ax.set_ylim(ax.get_ylim())
        # the figure is as tall as the section needs at the figure's width, not more
        width = _MAP_SIZE[0]
        span = width - self._LEFT - self._RIGHT
        tall = min(self._MAX_HEIGHT, span * abs(y1 - y0) / max(abs(x1 - x0), 1e-12))
        height = tall + self._BOTTOM + self._TOP
        fig.set_size_inches(width, height)
        ax.set_position((self._LEFT / width, self._BOTTOM / height, span / width, tall / height))
        ax.apply_aspect()
        box = ax.get_position()
        cax = fig.add_axes((box.x1 + self._BAR_PAD / width, box.y0, self._BAR_WIDTH / width, box.height))
        self._colorbar = fig.colorbar(self._mesh, cax=cax)
        cax.xaxis.set_visible(False)  # the bar's short axis has neither ticks nor label: nothing to draw
        # [figure fraction] where the legend hangs: below the x labels
        self._legend_at = (box.x0 + box.width / 2, box.y0 - 0.5 / height)
        self._fig, self._ax, self._cax = fig, ax, cax
        self._contours: QuadContourSet | None = None
        # ticks outside the axes, so that a map drawn over the frame hides none
        ax.tick_params(direction="out")
        changing = self._changing()
        for artist in changing:
            artist.set_visible(False)
        self._canvas.draw()
        # the frame under each legend a map can have (the legend is the same for many maps)
        self._frames: dict[tuple, Any] = {(): self._canvas.copy_from_bbox(fig.bbox)}
        for artist in changing:
            artist.set_visible(True)

    def _frame(self, handles: list):
        """The frame with the legend of ``handles`` drawn on it, made at its first use."""
        key = tuple((id(h), h.get_label()) for h in handles)
        frame = self._frames.get(key)
        if frame is None:
            canvas = self._canvas
            canvas.restore_region(self._frames[()])
            legend = self._ax.legend(handles=handles, loc="upper center", bbox_to_anchor=self._legend_at,
                                     bbox_transform=self._fig.transFigure, ncol=2, fontsize=7, frameon=False)
            self._fig.draw_artist(legend)
            legend.remove()
            frame = self._frames[key] = canvas.copy_from_bbox(self._fig.bbox)
        return frame

    def _changing(self) -> list:
        """What a map draws over the frame, in drawing order."""
        ax = self._ax
        contours = [] if self._contours is None else [self._contours]
        labels = [] if self._contours is None else list(self._contours.labelTexts)
        lines = [a for a in (self._outline, self._marks) if a is not None]
        return [self._mesh, *contours, *lines, *labels, *ax.spines.values(), ax.title, self._cax]

    def png(self, image: np.ndarray, *, title: str, label: str, contours: Sequence[float] = (),
            marked: np.ndarray | None = None, marked_label: str = "", cmap: str = "viridis",
            vmin: float | None = None, vmax: float | None = None) -> bytes:
        """One map as PNG bytes.

        Parameters
        ----------
        image : ndarray (len(y), len(x))
            Values on the lattice's section (``SectionGrid.to_image``); NaN
            and infinities are left blank.
        title, label
            Figure title, and colour-bar label (give the unit).
        contours
            Levels drawn as labelled black contour lines.
        marked : ndarray (K, 2), optional
            [m] positions drawn with a cross, listed in the legend as
            ``marked_label``.
        cmap, vmin, vmax
            Colour map and its range (default: the range of the finite values).
        """
        ax = self._ax
        data = np.ma.masked_invalid(np.asarray(image, dtype=float))
        lo, hi = vmin, vmax
        if lo is None or hi is None:
            finite = data.compressed()
            lo = (float(finite.min()) if finite.size else 0.0) if lo is None else lo
            hi = (float(finite.max()) if finite.size else 1.0) if hi is None else hi
        # the colour bar listens to the mesh and redraws itself at each change: once is enough
        norm = cast(Normalize, self._mesh.norm)
        with self._mesh.callbacks.blocked(signal="changed"), norm.callbacks.blocked(signal="changed"):
            self._mesh.set_array(data)
            self._mesh.set_cmap(cmap)
            norm.vmin, norm.vmax = lo, hi
        self._colorbar.update_normal(self._mesh)
        self._colorbar.set_label(label)
        if self._contours is not None:
            self._contours.remove()
            self._contours = None
        levels = sorted(float(c) for c in contours)
        # a contour needs a 2 x 2 grid at least: a section one pose wide (a planar robot's) has only its colours
        if levels and min(data.shape) >= 2 and data.count() and data.min() < levels[-1] and data.max() > levels[0]:
            self._contours = ax.contour(self._x, self._y, data, levels=levels, colors="k",
                                        linewidths=1.2)
            ax.clabel(self._contours, fmt="%g", fontsize=8)
        has_marks = marked is not None and len(marked) > 0
        xy = np.asarray(marked, dtype=float).reshape(-1, 2) if has_marks else np.empty((0, 2))
        self._marks.set_data(xy[:, 0], xy[:, 1])
        self._marks.set_label(marked_label or "marked")
        handles = ([self._outline] if self._outline is not None else []) + ([self._marks] if has_marks else [])
        ax.set_title(title, fontsize=10)
        canvas = self._canvas
        canvas.restore_region(self._frame(handles))
        for artist in self._changing():
            self._fig.draw_artist(artist)
        return _png(np.asarray(canvas.buffer_rgba()), self.dpi)
