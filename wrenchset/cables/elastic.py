"""The elastic catenary (Irvine 1981; Kozak et al. 2006; ``docs/conventions.md``).

The catenary of :mod:`wrenchset.cables.catenary` with compliance 1 / EA: the
cable stretches under its tension, and the length reported is the unstrained
length l0, the length a winch pays out.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..exceptions import ModelError
from .catenary import CatenaryCable

if TYPE_CHECKING:  # pragma: no cover
    from ..robot import Robot

__all__ = ["ElasticCatenaryCable"]


class ElasticCatenaryCable(CatenaryCable):
    """Heavy, sagging cables that stretch: axial stiffness EA from the robot file."""

    name = "elastic-catenary"

    def compliance(self, robot: Robot) -> np.ndarray:
        """[1/N] 1 / EA of each cable.

        Raises
        ------
        ModelError
            Some cable has no ``axial_stiffness`` in the robot file.
        """
        ea = robot.axial_stiffness
        if np.any(~np.isfinite(ea)):
            missing = [robot.cable_names[i] for i in np.flatnonzero(~np.isfinite(ea))]
            raise ModelError(f"{robot.source}: the elastic catenary needs cable.axial_stiffness (E*A, N); "
                             f"it is not given for {', '.join(missing)}: add it under 'cable' (or to those cables), "
                             "or use the inextensible 'catenary' model")
        return 1.0 / ea
