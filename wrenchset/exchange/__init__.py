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

# Each public name is imported as itself (`X as X`), the form that marks it exported to type
# checkers and linters: they cannot evaluate the __all__ built below.
if TYPE_CHECKING:
    from .export import FORMATS as FORMATS
    from .export import export_mesh as export_mesh
    from .export import export_scene as export_scene
    from .export import marker_mesh as marker_mesh
    from .export import set_mesh as set_mesh
    from .export import units_line as units_line
    from .robot_reader import load_robot as load_robot
    from .robot_reader import robot_from_mapping as robot_from_mapping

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
