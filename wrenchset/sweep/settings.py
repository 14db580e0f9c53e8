"""What a sweep computes, and the fingerprint that ties stored chunks to it.

A sweep is fixed by the robot file's text, by :class:`SweepSettings` and by
the code that evaluates its poses; the fingerprint hashes all three (the code
as :func:`code_version`: wrenchset's version and a hash of the sources that
compute a chunk's columns), so that chunks computed for one robot, one set of
settings or one version of the evaluation are never mixed with another's.
"""

from __future__ import annotations

import functools
import hashlib
import json
from dataclasses import asdict, dataclass, fields
from pathlib import Path

from .. import __version__
from ..exceptions import PoseError, SweepError
from ..workspace import parse_orientations

__all__ = ["SweepSettings", "code_version", "evaluation_sources", "fingerprint", "robot_digest"]

#: bump when the layout of the store (manifest, chunk files) changes.
FORMAT = 2

_PACKAGE = Path(__file__).resolve().parents[1]
#: sub-packages that never change a chunk's columns: the command line and the report's writing
_NOT_EVALUATION = ("cli", "report")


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
        """The settings as a plain dict, the inverse of :meth:`from_dict`."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: object) -> SweepSettings:
        """The settings of a mapping such as :meth:`to_dict` gives (a sweep manifest's ``settings``).

        Raises
        ------
        SweepError
            ``data`` is not a mapping of the settings' names (say which keys are wrong).
        PoseError
            A value is invalid.
        """
        names = [f.name for f in fields(cls)]
        if not isinstance(data, dict):
            raise SweepError(f"sweep settings: expected a mapping of {', '.join(names)}, "
                             f"got {type(data).__name__}")
        unknown = sorted(str(k)[:40] for k in data if k not in names)
        if unknown:
            raise SweepError(f"sweep settings: unknown key(s) {', '.join(unknown[:5])}; "
                             f"expected {', '.join(names)}")
        return cls(**data)


def evaluation_sources() -> list[Path]:
    """The package's modules whose code can change what a chunk holds, sorted: every module but those
    of the command line (``cli/``) and of the report's writing (``report/``).
    """
    return sorted(p for p in _PACKAGE.rglob("*.py") if p.relative_to(_PACKAGE).parts[0] not in _NOT_EVALUATION)


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """The version of the code that evaluates a sweep's poses: wrenchset's version, ``+``, and 16 hex
    digits of the SHA-256 of :func:`evaluation_sources` (their paths and bytes).
    """
    from .._jit import source_digest  # here: a module importing from _jit at its top is a kernel module

    return f"{__version__}+{source_digest(evaluation_sources())[:16]}"


def robot_digest(robot_text: str) -> str:
    """SHA-256 (hex) of a robot file's text."""
    return hashlib.sha256(robot_text.encode("utf-8")).hexdigest()


def fingerprint(robot_text: str, settings: SweepSettings) -> str:
    """SHA-256 (hex) of the robot file's text, the settings, the store's format and :func:`code_version`."""
    payload = json.dumps({"robot": robot_digest(robot_text), "settings": settings.to_dict(), "format": FORMAT,
                          "code": code_version()}, sort_keys=True)
    return hashlib.sha256(payload.encode("utf-8")).hexdigest()
