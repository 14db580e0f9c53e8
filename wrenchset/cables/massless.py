"""The massless straight cable: the classical model, the parabolic one with rho = 0.

The tension is constant along the chord; tau_x is its horizontal component and
the length is the chord.  The validity ratio (Eq 13) is still computed with
the robot's real cable density, to show where neglecting the mass is not
reasonable.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .parabolic import ParabolicCable

if TYPE_CHECKING:  # pragma: no cover
    from ..robot import Robot

__all__ = ["MasslessCable"]


class MasslessCable(ParabolicCable):
    """Straight, weightless, inextensible cables."""

    name = "massless"

    def weight_per_length(self, robot: Robot) -> np.ndarray:
        """[N/m] zero for every cable: the weight is neglected."""
        return np.zeros(robot.m)
