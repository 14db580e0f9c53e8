"""Exceptions raised by wrenchset.

Every error says what is wrong and, where it can, how to fix it.  Errors raised
while reading a robot file name the file and the key path of the offending
value (``configs/x.yaml: cables[3].anchor: expected 3 numbers, got 2``).
"""

from __future__ import annotations

import reprlib
import warnings

__all__ = [
    "one_line",
    "shorten",
    "short_repr",
    "WrenchsetError",
    "ConfigError",
    "PoseError",
    "ModelError",
    "EmptySetError",
    "FlatSetError",
    "ExportError",
    "SweepError",
    "WrenchError",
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
    set at a moment the cables cannot balance).
    """


class FlatSetError(WrenchsetError, ValueError):
    """A set has no interior in the space it is drawn in, so it has no closed
    mesh (a rank-deficient wrench matrix, parallel generators).
    """


class ExportError(WrenchsetError, ValueError):
    """A mesh or scene cannot be written as asked (unknown file format)."""


class SweepError(WrenchsetError):
    """A workspace sweep cannot start or go on (e.g. its output folder holds
    another sweep's results); the message says what to do.
    """


class WrenchError(WrenchsetError, ValueError):
    """A wrench, a required wrench set or a polytope given in a shape, or
    with values, that cannot be used (the message gives the expected shape).
    """


class DistributionError(WrenchsetError, ValueError):
    """A tension distribution asked for with an unknown or unavailable solver,
    an unknown objective, or data of the wrong shape (the message says what
    is accepted).
    """


class MissingDependencyError(WrenchsetError, ImportError):
    """A package of one of wrenchset's optional extras is not installed; the
    message names the ``pip install`` that adds it.

    An :class:`ImportError` too, so that code which already falls back on a
    failed import keeps doing so.
    """


class MissingSolverError(MissingDependencyError, DistributionError):
    """A tension-distribution solver whose package is not installed (a
    :class:`DistributionError` too, as every unavailable solver is).
    """


# --------------------------------------------------------------------------- renamed errors
#: Former name -> the error's name now.  The former name still gives the same class, with a
#: DeprecationWarning (here and in the ``wrenchset`` namespace).
RENAMED: dict[str, str] = {"WrenchSetError": "WrenchError"}


def renamed(module: str, name: str) -> type[WrenchsetError]:
    """The error once called ``name`` (a key of :data:`RENAMED`), after a DeprecationWarning
    naming ``module.name`` and its new name; for a module ``__getattr__``.
    """
    new = RENAMED[name]
    warnings.warn(f"{module}.{name} is deprecated: use {module}.{new}, the same class", DeprecationWarning,
                  stacklevel=3)  # the code that looked the name up (through the module's __getattr__)
    return globals()[new]


def __getattr__(name: str) -> type[WrenchsetError]:
    if name in RENAMED:
        return renamed(__name__, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


# --------------------------------------------------------------------------- message text
#: Characters of a value (a repr, a key, a tag) that an error message shows at most.
SHORT = 60


def shorten(text: object, limit: int = SHORT) -> str:
    """``text`` (made a string) cut to at most ``limit`` characters (the cut marked by ``...``).

    Every value an error message shows goes through here or :func:`short_repr`,
    so that no message grows with its input (a huge key, tag or string).
    """
    text = str(text)
    if len(text) <= limit:
        return text
    return text[: max(limit - 3, 0)] + "..."


def one_line(text: object, limit: int = SHORT) -> str:
    """``text`` (made a string) with its whitespace runs (line breaks included) made single spaces, then
    :func:`shorten`: a message that stays on one line.
    """
    return shorten(" ".join(str(text).split()), limit)


class _ShortRepr(reprlib.Repr):
    def __init__(self, limit: int):
        super().__init__()
        self.maxlevel, self.maxtuple, self.maxlist, self.maxdict, self.maxset = 3, 6, 6, 4, 4
        self.maxstring = self.maxlong = self.maxother = limit

    def repr_int(self, x: int, level: int) -> str:
        # str() of an integer of more than 4300 digits raises: say how long it is instead.
        if x.bit_length() > 3 * self.maxlong:
            return f"<an integer of about {int(x.bit_length() * 0.30103) + 1} digits>"
        return super().repr_int(x, level)


def short_repr(value: object, limit: int = SHORT) -> str:
    """``repr(value)`` in at most ``limit`` characters, computed in bounded time.

    Long strings, lists and mappings are elided by :mod:`reprlib` before the
    full repr is built, so that a huge (or alias-expanded) value never costs
    more than its first few items.
    """
    try:
        text = _ShortRepr(limit).repr(value)
    except Exception:  # a broken __repr__ of the user's object
        text = f"<{type(value).__name__} object>"
    return shorten(text, limit)
