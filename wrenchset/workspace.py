"""Grids of poses over a robot's workspace region.

The region comes from the robot file (``workspace: cylinder`` or ``box``).  A
grid keeps the points of a regular lattice that lie inside the region; the
lattice spans the region's bounding box (for a section, its bounding square).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .exceptions import PoseError
from .poses import Poses, as_poses
from .regions import CylinderRegion, Workspace
from .robot import Robot
from .tolerances import tol

__all__ = ["SectionGrid", "section_grid", "region_grid", "require_workspace", "RegionLattice", "lattice_axes",
           "region_lattice", "parse_orientations", "lattice_poses"]


def require_workspace(robot: Robot) -> Workspace:
    """The robot's workspace region, or a clear error when the file has none."""
    if robot.workspace is None:
        raise PoseError(f"{robot.source}: workspace: missing key; add a 'workspace' region "
                        "(cylinder or box) to the robot file, or give the poses explicitly")
    return robot.workspace


@dataclass(frozen=True, eq=False)
class SectionGrid:
    """A horizontal section of the workspace at height z, on an N x N lattice.

    Attributes
    ----------
    x, y : ndarray (N,)
        [m] lattice coordinates.
    z : float
        [m] height of the section.
    inside : ndarray (N, N) of bool
        ``inside[j, i]`` is True where (x[i], y[j]) lies in the region.
    poses : Poses
        The inside points, row by row (y outer, x inner), zero orientation.
    """

    x: np.ndarray
    y: np.ndarray
    z: float
    inside: np.ndarray
    poses: Poses

    def to_image(self, values: np.ndarray, fill: float = np.nan) -> np.ndarray:
        """Scatter per-pose ``values`` (P, ...) back onto the (N, N, ...) lattice."""
        values = np.asarray(values)
        out = np.full(self.inside.shape + values.shape[1:], fill, dtype=float)
        out[self.inside] = values
        return out


def _check_resolution(resolution: int) -> int:
    if isinstance(resolution, bool) or int(resolution) != resolution or resolution < 2:
        raise PoseError(f"resolution: expected a whole number of at least 2, got {resolution!r}")
    return int(resolution)


def section_grid(robot: Robot, z: float | None = None, resolution: int = 41, rpy=None) -> SectionGrid:
    """The lattice points of the workspace section at height ``z``.

    Parameters
    ----------
    robot
        A robot whose file has a ``workspace`` region.
    z : float, optional
        [m] height of the section; default the bottom of the region.
    resolution : int
        Points along each axis of the section's bounding square (default 41).
    rpy : array_like (3,), optional
        [rad] orientation given to every pose (default zero).

    Raises
    ------
    PoseError
        No workspace in the robot file, a bad resolution, or a height outside
        the region.
    """
    region = require_workspace(robot)
    n = _check_resolution(resolution)
    z0, z1 = region.z_range
    z = z0 if z is None else float(z)
    if not (z0 - tol.coincide <= z <= z1 + tol.coincide):
        raise PoseError(f"height {z:g} m is outside the workspace, which spans z = {z0:g}..{z1:g} m")
    lo, hi = region.bounds
    if isinstance(region, CylinderRegion):
        x = np.linspace(lo[0], hi[0], n)
        y = np.linspace(lo[1], hi[1], n)
    else:
        x = np.linspace(lo[0], hi[0], n) if hi[0] > lo[0] else np.array([lo[0]])
        y = np.linspace(lo[1], hi[1], n) if hi[1] > lo[1] else np.array([lo[1]])
    X, Y = np.meshgrid(x, y)
    pts = np.stack([X, Y, np.full_like(X, z)], axis=-1)
    inside = region.contains(pts)
    return SectionGrid(x, y, z, inside, as_poses(pts[inside], rpy))


def region_grid(robot: Robot, resolution: int | tuple[int, int, int] = 11) -> np.ndarray:
    """Lattice points (K, 3) [m] inside the whole workspace region.

    ``resolution`` is the number of points along each axis of the bounding
    box (one number, or one per axis); a flat extent gets a single point.
    """
    return region_lattice(robot, resolution).points


# --------------------------------------------------------------------------- lattices with orientations
@dataclass(frozen=True, eq=False)
class RegionLattice:
    """The lattice points inside the workspace region, with their lattice indices.

    Attributes
    ----------
    axes : tuple of three ndarray
        [m] lattice coordinates along x, y and z (a flat extent has one).
    inside : ndarray (nx, ny, nz) of bool
        Which lattice points lie in the region.
    points : ndarray (K, 3)
        [m] the inside points, x outer, z inner (C order of ``inside``).
    index : ndarray (K, 3) of int
        Lattice indices (i, j, k) of each inside point.
    """

    axes: tuple[np.ndarray, np.ndarray, np.ndarray]
    inside: np.ndarray
    points: np.ndarray
    index: np.ndarray

    @property
    def spacing(self) -> np.ndarray:
        """[m] lattice step along x, y, z (zero along a flat extent)."""
        return np.array([a[1] - a[0] if a.size > 1 else 0.0 for a in self.axes])

    @property
    def cell_volume(self) -> float:
        """[m^3] volume each lattice point stands for (area for a plane region, [m^2])."""
        h = self.spacing
        return float(np.prod(h[h > 0])) if np.any(h > 0) else 0.0

    def to_volume(self, values: np.ndarray, fill: float = np.nan) -> np.ndarray:
        """Scatter per-point ``values`` (K,) back onto the (nx, ny, nz) lattice."""
        out = np.full(self.inside.shape, fill, dtype=float)
        out[self.inside] = values
        return out


def lattice_axes(region: Workspace, resolution: tuple[int, int, int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """[m] The coordinates along x, y and z of the lattice over ``region``'s bounding box:
    ``resolution[k]`` points along an axis the box spans, one along a flat one.
    """
    lo, hi = region.bounds
    x, y, z = (np.linspace(lo[k], hi[k], resolution[k]) if hi[k] > lo[k] else np.array([lo[k]]) for k in range(3))
    return x, y, z


def region_lattice(robot: Robot, resolution: int | tuple[int, int, int] = 11) -> RegionLattice:
    """The points of :func:`region_grid` with the lattice they come from.

    Raises
    ------
    PoseError
        No workspace in the robot file, or a bad resolution.
    """
    region = require_workspace(robot)
    given: Any = resolution  # one number or three, each checked below
    values = (given,) * 3 if np.ndim(given) == 0 else tuple(given)
    if len(values) != 3:
        raise PoseError(f"resolution: expected one number or three, got {resolution!r}")
    rx, ry, rz = (_check_resolution(r) for r in values)
    axes = lattice_axes(region, (rx, ry, rz))
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    inside = region.contains(grid)
    return RegionLattice(axes, inside, grid[inside], np.argwhere(inside))


def parse_orientations(spec: str | None) -> np.ndarray:
    """Orientations (O, 3) [rad] from a text specification in degrees.

    Parameters
    ----------
    spec : str or None
        Either a list of ``roll,pitch,yaw`` triples separated by ``;``
        (``"0,0,0; 10,0,0"``), or a grid ``roll=A:B:N,pitch=...,yaw=...``
        where each angle is a single value or ``start:stop:count`` (angles
        not named are zero).  None or an empty text gives the zero
        orientation.

    Raises
    ------
    PoseError
        The text cannot be read; the message shows the expected forms.
    """
    if spec is None or not spec.strip():
        return np.zeros((1, 3))
    text = spec.replace(" ", "")
    help_ = ("expected 'roll,pitch,yaw[;roll,pitch,yaw...]' or 'roll=A:B:N,pitch=A:B:N,yaw=A:B:N' "
             "in degrees")
    try:
        if "=" in text:
            ranges = {"roll": [0.0], "pitch": [0.0], "yaw": [0.0]}
            for part in text.split(","):
                name, value = part.split("=")
                if name not in ranges:
                    raise ValueError(name)
                bits = value.split(":")
                if len(bits) == 1:
                    ranges[name] = [float(bits[0])]
                elif len(bits) == 3 and int(bits[2]) >= 1:
                    ranges[name] = list(np.linspace(float(bits[0]), float(bits[1]), int(bits[2])))
                else:
                    raise ValueError(value)
            deg = np.stack(np.meshgrid(ranges["roll"], ranges["pitch"], ranges["yaw"], indexing="ij"),
                           axis=-1).reshape(-1, 3)
        else:
            deg = np.array([[float(v) for v in triple.split(",")] for triple in text.split(";") if triple])
            if deg.ndim != 2 or deg.shape[1] != 3:
                raise ValueError(text)
    except ValueError:
        raise PoseError(f"orientations: cannot read {spec!r}: {help_}") from None
    if not np.all(np.isfinite(deg)):
        raise PoseError(f"orientations: non-finite angle in {spec!r}")
    return np.radians(deg)


def lattice_poses(lattice: RegionLattice, orientations: np.ndarray, start: int = 0,
                  stop: int | None = None) -> Poses:
    """Poses ``start:stop`` of the sweep of every lattice point at every orientation.

    Pose q is lattice point ``q // O`` at orientation ``q % O`` (O orientations),
    so that a slice of the sweep is made without building the whole of it.
    """
    O = len(orientations)
    total = len(lattice.points) * O
    stop = total if stop is None else min(stop, total)
    q = np.arange(start, stop)
    return Poses(lattice.points[q // O], np.asarray(orientations, dtype=float)[q % O])
