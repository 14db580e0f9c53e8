"""What a sweep computes, and the fingerprint that ties stored chunks to it.

A sweep is fixed by the robot file's text and by :class:`SweepSettings`; the
fingerprint hashes both, so that chunks computed for one robot or one set of
settings are never mixed with another's.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass

from ..exceptions import PoseError
from ..workspace import parse_orientations

__all__ = ["SweepSettings", "fingerprint"]

#: bump when the per-pose evaluation changes what it stores.
FORMAT = 1


@dataclass(frozen=True)
class SweepSettings:
    """Settings of a workspace sweep.

    Attributes
    ----------
    resolution : int
        Lattice points along each axis of the workspace's bounding box.
    orientations : str
        Orientation set in degrees (see :func:`wrenchset.workspace.parse_orientations`).
    chunk_size : int
        Poses per chunk: the unit of work, of storage and of resumption.
    elastic_samples : int
        About this many poses, spread evenly over the sweep, also get the
        a-posteriori elastic-catenary check (zero: none).
    """

    resolution: int = 21
    orientations: str = "0,0,0"
    chunk_size: int = 20_000
    elastic_samples: int = 200

    def __post_init__(self) -> None:
        if isinstance(self.resolution, bool) or int(self.resolution) != self.resolution or self.resolution < 2:
            raise PoseError(f"resolution: expected a whole number of at least 2, got {self.resolution!r}")
        if int(self.chunk_size) != self.chunk_size or self.chunk_size < 1:
            raise PoseError(f"chunk_size: expected a positive whole number, got {self.chunk_size!r}")
        if int(self.elastic_samples) != self.elastic_samples or self.elastic_samples < 0:
            raise PoseError(f"elastic_samples: expected a whole number >= 0, got {self.elastic_samples!r}")
        parse_orientations(self.orientations)  # refuse a bad text before any work

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> "SweepSettings":
        return cls(**data)


def fingerprint(robot_text: str, settings: SweepSettings) -> str:
    """SHA-256 of the robot file's text, the settings and the storage format."""
    payload = json.dumps({"robot": robot_text, "settings": settings.to_dict(), "format": FORMAT},
                         sort_keys=True)
    return hashlib.sha256(payload.encode("utf-8")).hexdigest()
