"""Checks of the options of a tension distribution, shared by every entry point.

:func:`~wrenchset.distribution.distribution_problem`, the native solver
(:func:`~wrenchset.distribution.native.solve_native`,
:class:`~wrenchset.distribution.native_pose.PoseSolver`) and the planning
solver validate their robot, weights and reference here, with the same
messages.  The validity factor is :func:`wrenchset.bounds.validity_factor`.
"""

from __future__ import annotations

import numpy as np

from ..exceptions import DistributionError
from ..poses import real_array
from ..robot import Robot

__all__ = ["check_redundant", "min_norm_reference", "min_norm_weights"]


def check_redundant(robot: Robot) -> None:
    """Raise :class:`~wrenchset.exceptions.DistributionError` unless the robot has at least as many
    cables as DOF.
    """
    if robot.m < robot.n:
        raise DistributionError(f"{robot.name} has {robot.m} cables for {robot.n} DOF: a tension distribution "
                                "needs at least as many cables as degrees of freedom")


def min_norm_weights(robot: Robot, weights) -> np.ndarray:
    """The min-norm weights w_i > 0, (m,) C-contiguous; ``None`` gives ones, a number the same weight
    for every cable.
    """
    m = robot.m
    w = real_array(1.0 if weights is None else weights, "weights", DistributionError)
    w = np.full(m, float(w)) if w.ndim == 0 else w
    if w.shape != (m,):
        raise DistributionError(f"weights: expected a number or {m} values (one per cable), got shape "
                                f"{np.shape(weights)}")
    if not np.all(np.isfinite(w) & (w > 0)):
        raise DistributionError("weights: every weight must be finite and > 0")
    return np.array(w, order="C")


def min_norm_reference(robot: Robot, reference, P: int) -> np.ndarray:
    """The min-norm reference on tau_x [N], (1, m) for one row shared by the P poses or (P, m),
    C-contiguous; NaN (and ``None``, for every cable) stands for the middle of the bounds.
    """
    m = robot.m
    if reference is None:
        return np.full((1, m), np.nan)
    ref = real_array(reference, "reference", DistributionError)
    ref = ref[None, :] if ref.ndim == 1 else ref
    if ref.ndim != 2 or ref.shape[1] != m or ref.shape[0] not in (1, P):
        raise DistributionError(f"reference: expected shape ({m},) or ({P}, {m}) [N of tau_x], got "
                                f"{np.shape(reference)}")
    if np.isinf(ref).any():
        raise DistributionError("reference: infinite value (NaN stands for the middle of the bounds)")
    return np.array(ref, order="C")  # a writable copy: compiled kernels are specialised on read-only arrays
