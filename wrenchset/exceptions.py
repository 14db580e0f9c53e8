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
