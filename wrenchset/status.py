"""The base of the per-pose status codes that results carry."""

from __future__ import annotations

from enum import IntEnum

__all__ = ["PoseStatus"]


class PoseStatus(IntEnum):
    """A per-pose outcome stored as a small integer in result arrays."""

    @property
    def label(self) -> str:
        """The status as written in results and on the command line (``not-converged``)."""
        return self.name.lower().replace("_", "-")
