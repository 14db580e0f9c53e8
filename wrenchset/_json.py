"""JSON has no NaN or infinity: the one conversion of computed values for the JSON documents.

Light on purpose (numpy only): the command line imports it before any kernel.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["finite_or_none"]


def finite_or_none(value: Any) -> Any:
    """``value`` ready for ``json.dumps(..., allow_nan=False)``: NaN and infinities become None.

    Parameters
    ----------
    value
        A number, a numpy scalar or array, or dicts, lists and tuples of them
        (converted recursively; tuples become lists, arrays nested lists).
        Units are those of the value, unchanged.

    Returns
    -------
    The same structure made of Python numbers, with None for every non-finite
    float; other values (str, bool, int, None) are returned as they are.

    Examples
    --------
    >>> finite_or_none({"a": np.array([1.0, np.nan]), "b": (np.float64(np.inf), 2)})
    {'a': [1.0, None], 'b': [None, 2]}
    """
    if isinstance(value, dict):
        return {k: finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_none(v) for v in value]
    if isinstance(value, np.ndarray):
        if value.dtype.kind == "f":  # one pass in numpy, not one call per value
            out = value.astype(object)
            out[~np.isfinite(value)] = None
            return out.tolist()
        return finite_or_none(value.tolist()) if value.dtype.kind == "O" else value.tolist()
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
