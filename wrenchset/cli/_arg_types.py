"""The argparse types of the command line's numbers: each refuses a bad value in one line that says
what is expected, before any work.

:func:`number_type` makes every parser of real numbers (one number, or a list separated by commas);
:func:`whole_number` those of counts.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable

__all__ = ["whole_number", "number_type", "finite_number", "heights_list", "payload_kg"]


def whole_number(minimum: int) -> Callable[[str], int]:
    """argparse type: a whole number of at least ``minimum``."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text[:40]!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"expected a whole number of at least {minimum}, got {value}")
        return value
    return parse


def number_type(expected: str, *, count: int | None = 1, minimum: float = -math.inf,
                in_range: str | None = None) -> Callable[[str], float | list[float]]:
    """argparse type: finite numbers of at least ``minimum`` separated by commas.

    Parameters
    ----------
    expected
        What the message of a refused text says is expected (``"a finite number"``).
    count
        How many numbers: 1 gives a float, another count a list of exactly that many, None a list
        of one or more.
    minimum
        The smallest value accepted.
    in_range
        What the message says is expected of a text that holds numbers, but a non-finite one or one
        below ``minimum`` (default ``expected``).

    Returns
    -------
    A function of the argument's text; it raises :class:`argparse.ArgumentTypeError` with
    ``expected <expected>, got '<the text, cut to 40 characters>'``.
    """
    def parse(text: str) -> float | list[float]:
        try:
            values = [float(v) for v in text.split(",")]
        except ValueError:
            values = None
        if values is None or (count is not None and len(values) != count):
            raise argparse.ArgumentTypeError(f"expected {expected}, got {text[:40]!r}")
        if not all(math.isfinite(v) and v >= minimum for v in values):
            raise argparse.ArgumentTypeError(f"expected {in_range or expected}, got {text[:40]!r}")
        return values[0] if count == 1 else values
    return parse


#: ``--height``: a finite number [m].
finite_number = number_type("a finite number")
#: ``--heights``: ``Z[,Z...]``, finite numbers [m].
heights_list = number_type("heights in m separated by commas, such as 0,2.5,5", count=None)
#: ``--payload``: a finite mass of at least 0 kg.
payload_kg = number_type("a mass in kg", minimum=0.0, in_range="a finite mass of at least 0 kg")
