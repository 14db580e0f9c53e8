"""The comparison of cable models over a workspace section (Section VI of the paper).

At every pose of a horizontal section of the workspace the statics is solved
with the massless, parabolic and elastic-catenary models; the elastic
catenary is the reference.  Per pose, the largest over the cables of

- the absolute relative error on the maximal cable tension (Eq 30 without
  its sign), ``|T_max,model - T_max,elastic| / T_max,elastic``,
  parabolic (Fig. 5) and massless (Fig. 6);
- the absolute relative error on the cable length,
  ``|l_model - l0_elastic| / l0_elastic``: the parabolic arc length and the
  massless chord against the elastic catenary's unstrained length;

and the smallest validity ratio of the parabolic cables (Eq 13, Fig. 4).
Poses where any model has a slack cable, a singular wrench matrix or does not
converge are *excluded*: marked, and left out of the maxima.
"""

from __future__ import annotations

import csv
import json
import logging
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._files import atomic_path, output_folder, write_text
from ..cables import StaticsResult, StaticsStatus, get_model
from ..exceptions import PoseError
from ..robot import Robot
from ..statics import external_wrench
from ..workspace import SectionGrid, require_workspace, section_grid
from .figures import DEFAULT_DPI, save_figure, section_map

__all__ = ["ModelComparison", "compare_models", "write_comparison", "COMPARED_MODELS", "REFERENCE_MODEL"]

log = logging.getLogger(__name__)

#: the reference model, against which the others are measured.
REFERENCE_MODEL = "elastic-catenary"
#: every model solved at each pose, reference last.
COMPARED_MODELS = ("massless", "parabolic", REFERENCE_MODEL)

#: the per-pose error columns, in CSV order: column name -> (model, cable field).
_ERRORS = {
    "error_parabolic": ("parabolic", "tension_max"),
    "error_massless": ("massless", "tension_max"),
    "length_error_parabolic": ("parabolic", "length"),
    "length_error_massless": ("massless", "length"),
}


@dataclass(frozen=True, eq=False)
class ModelComparison:
    """Massless and parabolic statics against the elastic catenary over a section.

    Attributes
    ----------
    robot : Robot
    grid : SectionGrid
        The section; its poses are the P poses compared.
    payload : float
        [kg] payload carried at every pose.
    results : dict of str to StaticsResult
        The statics of each model in :data:`COMPARED_MODELS`.
    min_validity_ratio : ndarray (P,)
        Smallest parabolic validity ratio tau_x / (rho g L) over the cables (Eq 13).
    errors : dict of str to ndarray (P,)
        ``error_parabolic``, ``error_massless`` (maximal tension) and
        ``length_error_parabolic``, ``length_error_massless``: the largest
        absolute relative error over the cables, as fractions.
    excluded : ndarray (P,) of bool
        Poses where some model's status is not ``ok``.
    seconds : float
        [s] wall time of the three statics.
    """

    robot: Robot
    grid: SectionGrid
    payload: float
    results: dict[str, StaticsResult]
    min_validity_ratio: np.ndarray
    errors: dict[str, np.ndarray]
    excluded: np.ndarray
    seconds: float

    @property
    def valid(self) -> np.ndarray:
        """(P,) True where every parabolic cable has a validity ratio of at least 1."""
        return self.min_validity_ratio >= 1.0

    def summary(self) -> dict[str, Any]:
        """The figures of the comparison, JSON-ready (fractions, not %).

        ``max_error_parabolic_valid`` is the maximum over the kept poses whose
        minimal validity ratio is at least 1; ``valid_fraction`` is the share
        of all poses of the section whose minimal validity ratio is at least 1.
        A maximum over no pose is None.
        """
        kept = ~self.excluded
        out: dict[str, Any] = {
            "max_error_parabolic": _max(self.errors["error_parabolic"][kept]),
            "max_error_parabolic_valid": _max(self.errors["error_parabolic"][kept & self.valid]),
            "max_error_massless": _max(self.errors["error_massless"][kept]),
            "max_length_error_parabolic": _max(self.errors["length_error_parabolic"][kept]),
            "max_length_error_massless": _max(self.errors["length_error_massless"][kept]),
            "valid_fraction": float(np.mean(self.valid)) if len(self.valid) else None,
            "min_validity_ratio": _min(self.min_validity_ratio),
            "poses": int(len(self.excluded)),
            "excluded_poses": int(np.count_nonzero(self.excluded)),
            "excluded_by_model": {name: {label: n for label, n in _status_counts(res).items() if label != "ok"}
                                  for name, res in self.results.items()},
            "settings": self.settings(),
        }
        return out

    def settings(self) -> dict[str, Any]:
        """What was computed: robot, section, payload and cable data."""
        r = self.robot
        return {
            "robot": r.name,
            "config": r.source,
            "height": self.grid.z,
            "payload": self.payload,
            "resolution": int(len(self.grid.x)),
            "rpy": self.grid.poses.rpy[0].tolist() if len(self.grid.poses) else [0.0, 0.0, 0.0],
            "models": list(COMPARED_MODELS),
            "reference": REFERENCE_MODEL,
            "platform_mass": r.mass,
            "gravity": r.gravity,
            "linear_density": _distinct(r.linear_density),
            "axial_stiffness": _distinct(r.axial_stiffness),
        }

    def columns(self) -> dict[str, np.ndarray | list[str]]:
        """The per-pose table: column name -> one value per pose."""
        pos, rpy = self.grid.poses.position, self.grid.poses.rpy
        cols: dict[str, np.ndarray | list[str]] = {
            "x": pos[:, 0], "y": pos[:, 1], "z": pos[:, 2],
            "roll": rpy[:, 0], "pitch": rpy[:, 1], "yaw": rpy[:, 2],
        }
        for name, res in self.results.items():
            cols[f"status_{_ident(name)}"] = res.status_labels()
        cols["excluded"] = self.excluded.astype(int)
        cols["min_validity_ratio"] = self.min_validity_ratio
        cols.update(self.errors)
        for name, res in self.results.items():
            cols[f"tension_max_{_ident(name)}"] = _nanmax_rows(res.cables.tension_max)
        return cols

    def write_csv(self, path: str | Path) -> Path:
        """Write :meth:`columns` as CSV (a header line; empty cells for undefined values), atomically."""
        path = Path(path)
        cols = self.columns()
        names = list(cols)
        with atomic_path(path) as tmp, tmp.open("w", newline="", encoding="utf-8") as handle:
            writer = csv.writer(handle)
            writer.writerow(names)
            for row in zip(*(cols[k] for k in names), strict=True):
                writer.writerow([_cell(v) for v in row])
        return path


def compare_models(robot: Robot, height: float | None = None, payload: float | None = None,
                   resolution: int = 41, rpy=None) -> ModelComparison:
    """Compare the cable models over the workspace section at ``height``.

    Parameters
    ----------
    robot
        A robot with as many cables as DOF, a workspace region and the
        cables' axial stiffness (for the elastic catenary).
    height : float, optional
        [m] height of the section; default the bottom of the workspace.
    payload : float, optional
        [kg] payload at the centre of mass; default the robot's minimal payload.
    resolution : int
        Lattice points along each axis of the section's bounding square; the
        points inside the region are kept.
    rpy : array_like (3,), optional
        [rad] platform orientation at every pose (default zero).

    Raises
    ------
    PoseError
        No workspace, a height outside it, a bad resolution or payload.
    ModelError
        The robot is redundant (m > n) or lacks the axial stiffness.
    """
    require_workspace(robot)
    mp = robot.payload_min if payload is None else _check_payload(robot, payload)
    grid = section_grid(robot, height, resolution, rpy)
    poses = grid.poses
    fe = external_wrench(robot, poses, mp)
    log.info("comparing %d poses of %s at z = %g m, payload %g kg", len(poses), robot.name, grid.z, mp)
    start = time.perf_counter()
    results = {}
    for name in COMPARED_MODELS:
        t0 = time.perf_counter()
        # Poses that fail get their status; the floating-point warnings they raise on the way say no more.
        with np.errstate(all="ignore"):
            results[name] = get_model(name).square_statics(robot, poses, fe)
        log.info("  %s: %.3f s, %s", name, time.perf_counter() - t0, _status_counts(results[name]))
    seconds = time.perf_counter() - start
    ref = results[REFERENCE_MODEL].cables
    errors = {col: _max_relative_error(getattr(results[model].cables, field), getattr(ref, field))
              for col, (model, field) in _ERRORS.items()}
    excluded = np.zeros(len(poses), dtype=bool)
    for res in results.values():
        excluded |= ~res.ok
    return ModelComparison(robot, grid, float(mp), results,
                           _nanmin_rows(results["parabolic"].cables.validity_ratio), errors, excluded, seconds)


#: figure file -> (per-pose value, title, colour-bar label, scale, contour levels, lowest colour).
#: A slack cable has a negative validity ratio; such poses are crossed out and
#: share the lowest colour, which keeps the scale of the others readable.
_FIGURES = {
    "validity_ratio.png": ("min_validity_ratio", "minimal validity ratio (Eq 13), parabolic",
                           "min_i tau_x / (rho g L)  [-]", 1.0, (1.0,), 0.0),
    "tension_error_parabolic.png": ("error_parabolic", "max. tension error, parabolic vs elastic catenary",
                                    "max_i |dT_max| / T_max  [%]", 100.0, (), None),
    "tension_error_massless.png": ("error_massless", "max. tension error, massless vs elastic catenary",
                                   "max_i |dT_max| / T_max  [%]", 100.0, (), None),
    "length_error_parabolic.png": ("length_error_parabolic",
                                   "max. length error, parabolic vs elastic (unstrained)",
                                   "max_i |dl| / l0  [%]", 100.0, (), None),
    "length_error_massless.png": ("length_error_massless",
                                  "max. length error, massless chord vs elastic (unstrained)",
                                  "max_i |dl| / l0  [%]", 100.0, (), None),
}


def write_comparison(comparison: ModelComparison, out: str | Path, dpi: int = DEFAULT_DPI) -> list[Path]:
    """Write the figures, ``poses.csv`` and ``summary.json`` of a comparison into ``out``.

    The tension and length errors are drawn in %, with the excluded poses
    blank; on every map the excluded poses are crossed.  Returns the paths
    written.  Every file is written whole or not at all, inside ``out``
    (:mod:`wrenchset._files`): a symbolic link at a file's name is replaced,
    not written through.

    Raises
    ------
    OSError
        ``out`` cannot be made or written (its ``filename`` says which path).
    """
    out = output_folder(out)
    c = comparison
    where = f"{c.robot.name}, z = {c.grid.z:g} m, payload {c.payload:g} kg"
    values = {"min_validity_ratio": c.min_validity_ratio, **c.errors}
    written = []
    for filename, (key, title, label, scale, contours, floor) in _FIGURES.items():
        v = values[key] * scale
        if floor is not None:
            v = np.maximum(v, floor)
        else:
            v = np.where(c.excluded, np.nan, v)
        fig = section_map(c.grid, v, title=f"{title}\n{where}", label=label, region=c.robot.workspace,
                          contours=contours, marked=c.excluded, marked_label="excluded (slack / not converged)")
        written.append(save_figure(fig, out / filename, dpi))
    written.append(c.write_csv(out / "poses.csv"))
    written.append(write_text(out / "summary.json", json.dumps(c.summary(), indent=2, allow_nan=False) + "\n"))
    log.info("wrote %d files into %s", len(written), out)
    return written


# --------------------------------------------------------------------------- helpers
def _check_payload(robot: Robot, payload: float) -> float:
    mp = float(payload)
    if not math.isfinite(mp) or mp < 0.0:
        raise PoseError(f"payload: expected a finite mass of at least 0 kg, got {payload!r}")
    if not robot.payload_min <= mp <= robot.payload_max:
        log.warning("payload %g kg is outside the range of %s (%g-%g kg)", mp, robot.source,
                    robot.payload_min, robot.payload_max)
    return mp


def _max_relative_error(value: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """max_i |value - reference| / |reference| per pose, (P, m) -> (P,); NaN if any cable is NaN."""
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.abs(value - reference) / np.abs(reference)
    return rel.max(axis=1) if rel.shape[1] else np.full(rel.shape[0], np.nan)


def _nanmax_rows(a: np.ndarray) -> np.ndarray:
    """Largest finite value of each row (NaN where a row has none)."""
    finite = np.isfinite(a)
    best = np.max(a, axis=1, initial=-np.inf, where=finite)
    return np.where(finite.any(axis=1), best, np.nan)


def _nanmin_rows(a: np.ndarray) -> np.ndarray:
    return -_nanmax_rows(-a)


def _max(a: np.ndarray) -> float | None:
    a = a[np.isfinite(a)]
    return float(a.max()) if a.size else None


def _min(a: np.ndarray) -> float | None:
    a = a[np.isfinite(a)]
    return float(a.min()) if a.size else None


def _distinct(a: np.ndarray) -> float | list[float] | None:
    vals = [float(v) for v in np.unique(a) if np.isfinite(v)]
    if not vals:
        return None
    return vals[0] if len(vals) == 1 else vals


def _status_counts(result: StaticsResult) -> dict[str, int]:
    counts = np.bincount(result.status.astype(int), minlength=max(StaticsStatus) + 1)
    return {s.label: int(counts[s]) for s in StaticsStatus if counts[s]}


def _ident(model: str) -> str:
    return model.replace("-", "_")


def _cell(v: Any) -> Any:
    if isinstance(v, str):
        return v
    if isinstance(v, (np.integer, int)):
        return int(v)
    v = float(v)
    return f"{v:.12g}" if math.isfinite(v) else ""
