"""Files for other tools: wrench-set meshes as STL, OBJ, PLY and GLB.

See :mod:`wrenchset.exchange.export`.
"""

from __future__ import annotations

from .export import FORMATS, export_mesh, export_scene, marker_mesh, set_mesh, units_line

__all__ = ["FORMATS", "export_mesh", "export_scene", "marker_mesh", "set_mesh", "units_line"]
