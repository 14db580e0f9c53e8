"""The columns of a workspace sweep: their names, their order and what each may hold.

:func:`column_kinds` is the one list of them: :mod:`wrenchset.sweep.evaluate`
fills them, checks stored chunks against them, and
:mod:`wrenchset.sweep.estimate` counts their bytes (this module imports no
computation, so that the estimate loads none).
"""

from __future__ import annotations

import numpy as np

__all__ = ["COLUMN_DTYPES", "column_kinds", "per_cable_columns"]


def per_cable_columns(prefix: str, m: int) -> list[str]:
    """Column names of a per-cable quantity: ``prefix_1 ... prefix_m``."""
    return [f"{prefix}_{i + 1}" for i in range(m)]


#: The dtype of each kind of column (a ``status`` is text).
COLUMN_DTYPES = {"index": np.dtype(np.int64), "coordinate": np.dtype(np.float64), "flag": np.dtype(bool),
                 "value": np.dtype(np.float64)}


def column_kinds(m: int) -> dict[str, str]:
    """The columns of :func:`~wrenchset.sweep.evaluate.evaluate_poses` for a robot of ``m`` cables, in
    its order, each with its kind:

    ``index`` (int64), ``coordinate`` (float64, finite), ``flag`` (bool), ``value`` (float64, NaN and
    infinities allowed), ``status`` (text, a :class:`~wrenchset.distribution.DistributionStatus` label
    or ``"error"``).
    """
    kinds = {"pose": "index", **dict.fromkeys(("x", "y", "z", "roll", "pitch", "yaw"), "coordinate"),
             "feasible": "flag", "margin": "value", "feasible_massless": "flag", "margin_massless": "value",
             "models_disagree": "flag"}
    for tag in ("light", "heavy"):
        kinds[f"status_{tag}"] = "status"
        kinds[f"tension_peak_{tag}"] = "value"
        kinds.update(dict.fromkeys(per_cable_columns(f"tension_{tag}", m), "value"))
        kinds.update(dict.fromkeys(per_cable_columns(f"length_{tag}", m), "value"))
    kinds.update({"validity_min": "value", "elastic_sampled": "flag", "elastic_tension_error": "value",
                  "elastic_length_error": "value"})
    return kinds
