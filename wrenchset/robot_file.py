"""Deprecated: the reading of robot files is :mod:`wrenchset.exchange.robot_file`.

``import wrenchset.robot_file`` gives that module itself (so that its limits,
``MAX_FILE_BYTES`` and the others, are the same objects) and warns.
"""

from __future__ import annotations

import sys
import warnings

from .exchange import robot_file as _robot_file

warnings.warn("wrenchset.robot_file is deprecated: import wrenchset.exchange.robot_file instead",
              DeprecationWarning, stacklevel=2)
sys.modules[__name__] = _robot_file
