"""Exceptions raised by wrenchset.

Every error says what is wrong and, where it can, how to fix it.  Errors raised
while reading a robot file name the file and the key path of the offending
value (``configs/x.yaml: cables[3].anchor: expected 3 numbers, got 2``).
"""

from __future__ import annotations

__all__ = [
    "WrenchsetError",
    "ConfigError",
    "PoseError",
    "ModelError",
    "EmptySetError",
    "FlatSetError",
    "ExportError",
    "SweepError",
    "WrenchSetError",
    "DistributionError",
    "MissingDependencyError",
    "MissingSolverError",
]


class WrenchsetError(Exception):
    """Base class of every error raised by wrenchset."""


class ConfigError(WrenchsetError, ValueError):
    """A robot description (file or mapping) is invalid.

    Parameters
    ----------
    source
        Where the description came from (a file path, or ``"<mapping>"``).
    problems
        One ``(key_path, message)`` pair per problem, in file order.
    """

    def __init__(self, source: str, problems: list[tuple[str, str]]):
        self.source = str(source)
        self.problems = list(problems)
        lines = [f"{self.source}: {path}: {msg}" if path else f"{self.source}: {msg}"
                 for path, msg in self.problems]
        super().__init__("\n".join(lines))


class PoseError(WrenchsetError, ValueError):
    """Poses given in a shape, or with values, that cannot be used."""


class ModelError(WrenchsetError, ValueError):
    """An unknown cable model, or a model asked for something it cannot do."""


class EmptySetError(WrenchsetError, ValueError):
    """A set asked for is empty (for example the slice of the available wrench
    set at a moment the cables cannot balance)."""


class FlatSetError(WrenchsetError, ValueError):
    """A set has no interior in the space it is drawn in, so it has no closed
    mesh (a rank-deficient wrench matrix, parallel generators)."""


class ExportError(WrenchsetError, ValueError):
    """A mesh or scene cannot be written as asked (unknown file format)."""


class SweepError(WrenchsetError):
    """A workspace sweep cannot start or go on (e.g. its output folder holds
    another sweep's results); the message says what to do."""


class WrenchSetError(WrenchsetError, ValueError):
    """A wrench, a required wrench set or a polytope given in a shape, or
    with values, that cannot be used (the message gives the expected shape)."""


class DistributionError(WrenchsetError, ValueError):
    """A tension distribution asked for with an unknown or unavailable solver,
    an unknown objective, or data of the wrong shape (the message says what
    is accepted)."""


class MissingDependencyError(WrenchsetError, ImportError):
    """A package of one of wrenchset's optional extras is not installed; the
    message names the ``pip install`` that adds it.

    An :class:`ImportError` too, so that code which already falls back on a
    failed import keeps doing so.
    """


class MissingSolverError(MissingDependencyError, DistributionError):
    """A tension-distribution solver whose package is not installed (a
    :class:`DistributionError` too, as every unavailable solver is)."""
