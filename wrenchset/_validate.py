"""The rules on the values of a robot, and the one error that lists what breaks them.

Each rule on a number is one function, used both by the robot file's schema
(:mod:`wrenchset.exchange.robot_schema`, as a pydantic validator) and by the
constructors of :class:`~wrenchset.robot.Robot` and its regions (element by
element, through :func:`checked_array`), so that a value is refused with the
same message wherever it comes from.  The problems found are ``(key_path,
message)`` pairs; :func:`raise_problems` raises them as one
:class:`~wrenchset.exceptions.ConfigError`.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from typing import Any

import numpy as np

from .exceptions import ConfigError, short_repr, shorten

__all__ = ["MAX_PROBLEMS", "key_path", "finite", "positive", "non_negative", "positive_or_unset",
           "positive_or_infinite", "numbers_list", "order_problem", "axes_problem", "raise_problems", "settle",
           "checked_scalar", "float_array", "shape_text", "checked_array", "checked_text"]

#: Most problems one ConfigError lists.
MAX_PROBLEMS = 20


# --------------------------------------------------------------------------- rules
def finite(v: Any) -> float:
    """``v`` as a float; ValueError unless it is a finite real number (not a bool, not complex)."""
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real):
        raise ValueError(f"expected a number, got {short_repr(v)}")
    try:
        x = float(v)
    except OverflowError:
        n = abs(int(math.trunc(v)))  # an int, or a Fraction or Decimal too large for float64
        digits = len(str(n)) if n.bit_length() < 10_000 else int(n.bit_length() * math.log10(2)) + 1
        kind = "an integer" if isinstance(v, numbers.Integral) else "a number"
        raise ValueError(f"expected a finite number, got {kind} of {digits} digits") from None
    if not math.isfinite(x):
        raise ValueError(f"expected a finite number, got {x}")
    return x


def positive(v: Any) -> float:
    x = finite(v)
    if not x > 0:
        raise ValueError(f"must be > 0, got {short_repr(v)}")
    return x


def non_negative(v: Any) -> float:
    x = finite(v)
    if not x >= 0:
        raise ValueError(f"must be >= 0, got {short_repr(v)}")
    return x


def positive_or_unset(v: Any) -> float:
    """A positive number, or NaN for "not given" (the axial stiffness of a robot)."""
    if isinstance(v, float) and math.isnan(v):
        return v
    return positive(v)


def positive_or_infinite(v: Any) -> float:
    """A positive number, or +inf for "no limit" (the sag ratio of the bounds)."""
    if isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_)) and v == math.inf:
        return math.inf
    return positive(v)


def numbers_list(count: int):
    """A validator of a list of exactly ``count`` finite numbers."""

    def check(v: Any) -> Any:
        if not isinstance(v, (list, tuple)):
            raise ValueError(f"expected {count} numbers, got {short_repr(v)}")
        if len(v) != count:
            raise ValueError(f"expected {count} numbers, got {len(v)}")
        return [finite(x) for x in v]

    return check


def order_problem(lo: float, hi: float, unit: str) -> str | None:
    """The message of a ``min`` above its ``max`` (a payload [kg], a tension [N]), or None."""
    return f"min ({lo:g} {unit}) is above max ({hi:g} {unit})" if lo > hi else None


def axes_problem(lo: Any, hi: Any) -> str | None:
    """The message of a 3-D range whose ``min`` is above its ``max`` along some axis, or None."""
    bad = [ax for ax, a, b in zip("xyz", lo, hi, strict=True) if a > b]
    return f"min is above max along {', '.join(bad)}" if bad else None


# --------------------------------------------------------------------------- the error
def key_path(loc: tuple[Any, ...]) -> str:
    """``("cables", 3, "anchor")`` -> ``"cables[3].anchor"``, each key cut by :func:`shorten`."""
    out = ""
    for part in loc:
        if isinstance(part, int) and not isinstance(part, bool):
            out += f"[{part}]"
        else:
            text = str(part)
            if not text.isprintable():  # a key holding a line break must not break the message's line
                text = repr(text)[1:-1]
            out += ("." if out else "") + shorten(text, 40)
    return shorten(out, 120)


def raise_problems(source: str, problems: list[tuple[str, str]]) -> None:
    """Raise one ConfigError listing ``problems`` (at most :data:`MAX_PROBLEMS` of them), if any.

    A problem found twice is listed once (a bad default is reported once, not per cable).
    """
    if not problems:
        return
    problems = list(dict.fromkeys(problems))
    if len(problems) > MAX_PROBLEMS:
        more = len(problems) - MAX_PROBLEMS
        problems = problems[:MAX_PROBLEMS] + [("", f"{more} more problem(s) not shown: fix these first")]
    raise ConfigError(source, problems)


# --------------------------------------------------------------------------- attributes of a dataclass
_VECTOR_OK: dict[Callable[[Any], float], Callable[[np.ndarray], np.ndarray]] = {
    finite: np.isfinite,
    positive: lambda a: np.isfinite(a) & (a > 0),
    non_negative: lambda a: np.isfinite(a) & (a >= 0),
    positive_or_unset: lambda a: np.isnan(a) | (np.isfinite(a) & (a > 0)),
}


def settle(obj: Any, values: dict[str, Any], source: str, problems: list[tuple[str, str]]) -> None:
    """Raise the ``problems`` found by a constructor, else store its converted ``values``."""
    raise_problems(source, problems)
    for name, value in values.items():
        object.__setattr__(obj, name, value)


def checked_scalar(value: Any, key: str, rule, problems: list[tuple[str, str]]) -> float:
    """``rule(value)``, or NaN (and a problem under ``key``) when the rule refuses it."""
    try:
        return rule(value)
    except ValueError as exc:
        problems.append((key, str(exc)))
        return math.nan


def float_array(value: Any, key: str, problems: list[tuple[str, str]]) -> np.ndarray | None:
    """``value`` as a float array, or None (and a problem) unless it holds real numbers."""
    try:
        a = np.asarray(value)
        if a.dtype.kind in "iuf":
            return a.astype(float)
        if a.dtype.kind == "c":
            problems.append((key, f"expected real numbers, got complex ones: {short_repr(value)}"))
            return None
        if a.dtype.kind == "O" and all(isinstance(x, numbers.Real) and not isinstance(x, (bool, np.bool_))
                                       for x in a.flat):
            return a.astype(float)  # Python ints too large for int64, fractions...
    except (TypeError, ValueError, OverflowError):
        pass
    problems.append((key, f"expected numbers, got {short_repr(value)}"))
    return None


def shape_text(shape: tuple[int, ...]) -> str:
    """``(3,)``, ``(4, 6)``: a shape as numpy writes it."""
    return "(" + ", ".join(map(str, shape)) + ("," if len(shape) == 1 else "") + ")"


def checked_array(value: Any, shape: tuple[int, ...], key: str, rule, problems: list[tuple[str, str]]) -> np.ndarray:
    """``value`` as a float array broadcast to ``shape``, each element checked by ``rule`` (one of
    the number rules above: the problem of an element is the message the rule gives it).
    """
    a = float_array(value, key, problems)
    if a is None:
        return np.full(shape, np.nan)
    try:
        a = np.broadcast_to(a, shape).copy()
    except ValueError:
        problems.append((key, f"expected shape {shape_text(shape)}, got {shape_text(a.shape)}"))
        return np.full(shape, np.nan)
    bad = ~_VECTOR_OK[rule](a)
    if np.any(bad):
        for idx in np.argwhere(bad)[:MAX_PROBLEMS]:
            where = key + (f"[{idx[0]}]" if a.ndim else "")
            try:
                rule(float(a[tuple(idx)]))
            except ValueError as exc:
                problems.append((where, str(exc)))
    return a


def checked_text(value: Any, key: str, problems: list[tuple[str, str]], optional: bool = False) -> Any:
    """``value`` as it is; a problem under ``key`` unless it is a string (or None, if ``optional``)."""
    if not isinstance(value, str) and not (optional and value is None):
        problems.append((key, f"expected a string, got {short_repr(value)}"))
    return value

