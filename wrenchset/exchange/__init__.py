"""Files wrenchset reads and writes for people and other tools.

* robot files in: :func:`load_robot` (:mod:`wrenchset.exchange.robot_reader`),
  the YAML read within limits (:mod:`wrenchset.exchange.robot_file`) and
  checked against the schema (:mod:`wrenchset.exchange.robot_schema`);
* wrench-set meshes out, as STL, OBJ, PLY and GLB
  (:mod:`wrenchset.exchange.export`).

Each name is imported on first use, so that reading a robot file loads no
mesh library.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import attach

if TYPE_CHECKING:
    from .export import FORMATS, export_mesh, export_scene, marker_mesh, set_mesh, units_line
    from .robot_reader import load_robot, robot_from_mapping

#: Public name -> the module that defines it.
_LAZY = {
    "FORMATS": ".export",
    "export_mesh": ".export",
    "export_scene": ".export",
    "marker_mesh": ".export",
    "set_mesh": ".export",
    "units_line": ".export",
    "load_robot": ".robot_reader",
    "robot_from_mapping": ".robot_reader",
}

__all__ = sorted(_LAZY)

__getattr__, __dir__ = attach(__name__, _LAZY)
