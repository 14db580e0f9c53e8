"""wrenchset: static analysis of large cable-driven parallel robots with heavy cables.

The statics of the platform with Irvine's parabolic cables is linear,
``W_x tau_x + f_cab = f_e`` (Gouttefarde et al. 2011, Eq 22); wrenchset
computes it, batched over poses, beside the massless, inextensible-catenary
and elastic-catenary models.

Data flows one way: robot file -> :class:`Robot` -> :class:`Poses` -> cable
model -> result.
"""

from __future__ import annotations

from .bounds import Bounds, tension_bounds
from .cables import CableState, StaticsResult, StaticsStatus, get_model
from .distribution import DistributionResult, DistributionStatus, TensionSolver, distribute
from .exceptions import ConfigError, ModelError, PoseError, WrenchsetError
from .geometry import ChordGeometry, chord_geometry
from .poses import Poses, as_poses, read_poses_csv, rotation_matrices
from .robot import Robot, load_robot, robot_from_mapping
from .statics import cable_weight_wrench, external_wrench, solve_statics, wrench_matrix
from .tolerances import Tolerances, tol

__version__ = "0.1.0"

__all__ = [
    "Bounds",
    "DistributionResult",
    "DistributionStatus",
    "TensionSolver",
    "distribute",
    "tension_bounds",
    "CableState",
    "ChordGeometry",
    "ConfigError",
    "ModelError",
    "PoseError",
    "Poses",
    "Robot",
    "StaticsResult",
    "StaticsStatus",
    "Tolerances",
    "WrenchsetError",
    "as_poses",
    "cable_weight_wrench",
    "chord_geometry",
    "external_wrench",
    "get_model",
    "load_robot",
    "read_poses_csv",
    "robot_from_mapping",
    "rotation_matrices",
    "solve_statics",
    "tol",
    "wrench_matrix",
]
