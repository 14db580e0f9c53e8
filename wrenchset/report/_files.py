"""Report files written whole or not at all, inside the report folder.

The one implementation is :mod:`wrenchset._files` (atomic replace in the
target's own folder, never through a symbolic link; ``fsync`` on request);
this module names what the report's writers use of it.
"""

from __future__ import annotations

from .._files import (atomic_path, check_folder, output_file, output_folder, path_slug, subfolder, write_bytes,
                      write_text)

__all__ = ["atomic_path", "subfolder", "write_bytes", "write_text", "check_folder", "output_folder", "output_file",
           "path_slug"]
