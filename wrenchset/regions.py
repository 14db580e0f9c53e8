"""The regions a platform moves in: a vertical cylinder or an axis-aligned box.

A robot file's ``workspace`` section (``docs/robot-files.md``) gives one; it
is the default region of sweeps and reports (:mod:`wrenchset.workspace`
grids it).  The constructors validate their values with the rules and
messages of the robot file, naming the attribute.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import axes_problem, checked_array, checked_scalar, finite, non_negative, positive, settle
from .tolerances import tol

__all__ = ["CylinderRegion", "BoxRegion", "Workspace"]


@dataclass(frozen=True)
class CylinderRegion:
    """Vertical cylinder: its axis through ``center`` [m], from ``center[2]`` up
    to ``center[2] + height`` [m], of radius ``radius`` [m].
    """

    center: np.ndarray
    radius: float
    height: float

    def __post_init__(self) -> None:
        problems: list[tuple[str, str]] = []
        values = {"center": checked_array(self.center, (3,), "center", finite, problems),
                  "radius": checked_scalar(self.radius, "radius", positive, problems),
                  "height": checked_scalar(self.height, "height", non_negative, problems)}
        settle(self, values, "CylinderRegion", problems)

    @property
    def centroid(self) -> np.ndarray:
        """[m] (3,) centre of the cylinder, half-way up its axis."""
        return self.center + np.array([0.0, 0.0, self.height / 2])

    @property
    def z_range(self) -> tuple[float, float]:
        """[m] lowest and highest z of the cylinder."""
        return float(self.center[2]), float(self.center[2] + self.height)

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """[m] corners (3,), (3,) of the bounding box."""
        r = self.radius
        lo = self.center + np.array([-r, -r, 0.0])
        hi = self.center + np.array([r, r, self.height])
        return lo, hi

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Which of ``points`` (..., 3) [m] lie in the cylinder (boundary included)."""
        p = np.asarray(points, dtype=float)
        d2 = (p[..., 0] - self.center[0]) ** 2 + (p[..., 1] - self.center[1]) ** 2
        z0, z1 = self.z_range
        eps = tol.coincide
        return (d2 <= (self.radius + eps) ** 2) & (p[..., 2] >= z0 - eps) & (p[..., 2] <= z1 + eps)


@dataclass(frozen=True)
class BoxRegion:
    """Axis-aligned box from ``min`` to ``max`` [m] (a flat box is a plane region)."""

    min: np.ndarray
    max: np.ndarray

    def __post_init__(self) -> None:
        problems: list[tuple[str, str]] = []
        lo = checked_array(self.min, (3,), "min", finite, problems)
        hi = checked_array(self.max, (3,), "max", finite, problems)
        if not problems and (problem := axes_problem(lo, hi)):
            problems.append(("", problem))
        settle(self, {"min": lo, "max": hi}, "BoxRegion", problems)

    @property
    def centroid(self) -> np.ndarray:
        """[m] (3,) centre of the box."""
        return self.min / 2 + self.max / 2  # (min + max) / 2 without overflow near 1e308

    @property
    def z_range(self) -> tuple[float, float]:
        """[m] lowest and highest z of the box."""
        return float(self.min[2]), float(self.max[2])

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """[m] corners (3,), (3,) of the box (copies)."""
        return self.min.copy(), self.max.copy()

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Which of ``points`` (..., 3) [m] lie in the box (boundary included)."""
        p = np.asarray(points, dtype=float)
        eps = tol.coincide
        return np.all((p >= self.min - eps) & (p <= self.max + eps), axis=-1)


#: A workspace region: a :class:`CylinderRegion` or a :class:`BoxRegion`.
Workspace = CylinderRegion | BoxRegion
