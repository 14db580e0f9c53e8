"""A-posteriori check of a parabolic tension distribution with the catenary models.

For each cable of a distribution, the (elastic) catenary through A_i and B_i
that carries the same tau_x (:func:`wrenchset.cables.catenary.catenary_given_tau_x`)
gives the vertical force tau_z and the tension the cable would really have.
Two figures say how far the parabolic model is from it:

* the residual wrench on the platform, W_1 tau_x + W_3 tau_z,cat - f_e
  (Eq 7 with the columns of Eq 5): zero if the parabolic distribution were
  exact;
* the relative error of the parabolic maximal tension against the
  catenary's, per cable.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .._json import finite_or_none
from ..cables import get_model
from ..cables.catenary import CatenaryCable, catenary_given_tau_x, equilibrium_columns
from ..exceptions import DistributionError
from ..tolerances import tol
from .solution import DistributionResult

__all__ = ["ModelCheck", "CHECK_MODELS", "check_distribution"]

#: models a distribution can be checked against.
CHECK_MODELS = ("elastic-catenary", "catenary")


@dataclass(frozen=True, eq=False)
class ModelCheck:
    """A distribution seen through a catenary model; NaN at non-optimal poses.

    Attributes
    ----------
    model : str
    tau_z : ndarray (P, m)
        [N] the catenary's vertical force at B_i for the distribution's tau_x.
    tension_max : ndarray (P, m)
        [N] the catenary's maximal tension.
    unstrained_length : ndarray (P, m)
        [m] the catenary's unstrained length (its arc length if inextensible).
    residual_wrench : ndarray (P, n)
        [N, N m] W_1 tau_x + W_3 tau_z - f_e.
    residual : ndarray (P,)
        Its infinity norm over the largest term of the balance.
    tension_error : ndarray (P, m)
        (T_max,parabolic - T_max,catenary) / T_max,catenary.
    converged : ndarray (P,) bool
        Every cable's catenary solve reached ``tol.newton_rtol``.
    """

    model: str
    tau_z: np.ndarray
    tension_max: np.ndarray
    unstrained_length: np.ndarray
    residual_wrench: np.ndarray
    residual: np.ndarray
    tension_error: np.ndarray
    converged: np.ndarray

    @property
    def max_tension_error(self) -> np.ndarray:
        """(P,) the largest |tension_error| over the cables."""
        with np.errstate(invalid="ignore"):
            return np.abs(self.tension_error).max(axis=1)

    def record(self, p: int) -> dict[str, Any]:
        """JSON-ready figures of pose ``p``."""
        figures = {key: getattr(self, key)[p] for key in ("tau_z", "tension_max", "unstrained_length",
                                                          "residual_wrench", "residual", "tension_error",
                                                          "max_tension_error")}
        return {"model": self.model, **finite_or_none(figures), "converged": bool(self.converged[p])}


def check_distribution(problem, result: DistributionResult, model: str = "elastic-catenary") -> ModelCheck:
    """Check ``result`` (a parabolic distribution of ``problem``) with a catenary model.

    Parameters
    ----------
    problem : DistributionProblem
    result : DistributionResult
    model : {"elastic-catenary", "catenary"}
        The elastic catenary needs every cable's ``axial_stiffness``.

    Raises
    ------
    DistributionError
        Unknown model.
    ModelError
        The elastic catenary without EA in the robot file.
    """
    if model not in CHECK_MODELS:
        raise DistributionError(f"check: unknown model {model!r}; choose one of {', '.join(CHECK_MODELS)}")
    robot = problem.robot
    geometry = problem.geometry
    cable = get_model(model)
    assert isinstance(cable, CatenaryCable)  # as every model of CHECK_MODELS
    compliance = cable.compliance(robot)
    w = robot.weight_per_length
    ok = result.has_forces
    tau_x = np.where(ok[:, None], result.tau_x, np.nan)
    start_l0 = result.unstrained_length if model == "elastic-catenary" else result.length
    tau_z, l0, misfit = catenary_given_tau_x(geometry, tau_x, w, compliance, result.tau_z, start_l0)
    W1, W3 = equilibrium_columns(robot, geometry)
    pushed = np.einsum("pnm,pm->pn", W1, tau_x) + np.einsum("pnm,pm->pn", W3, tau_z)
    residual_wrench = pushed - problem.wrench
    scale = np.maximum(np.abs(problem.wrench).max(axis=1), np.abs(pushed).max(axis=1))
    with np.errstate(invalid="ignore", divide="ignore"):
        t_max = np.maximum(np.hypot(tau_x, tau_z - w * l0), np.hypot(tau_x, tau_z))
        error = (result.tension_max - t_max) / t_max
        residual = np.abs(residual_wrench).max(axis=1) / scale
    converged = ok & (misfit <= tol.newton_rtol).all(axis=1)
    return ModelCheck(model, tau_z, t_max, l0, residual_wrench, residual, error, converged)
