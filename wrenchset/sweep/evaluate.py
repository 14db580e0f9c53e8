"""Everything a workspace report needs to know about a batch of poses.

:func:`evaluate_poses` is the unit of work of a sweep: it takes a slice of the
sweep's poses and returns one column per measured quantity, one row per pose.
Per pose it computes

- the wrench feasibility of the whole required wrench set (payload range and
  the robot file's disturbances) and the capacity margin, with heavy cables
  and with massless cables;
- the min-norm tension distribution at the lightest and the heaviest payload:
  status, maximal tension along each cable (Eq 27) and cable length
  (Section V.D);
- the minimal validity ratio tau_x / (rho g L) of the parabolic model (Eq 13);
- on the sampled poses, the a-posteriori elastic-catenary errors of the
  heavy-payload distribution (the parabolic tau_x held, the catenary through
  A_i and B_i found, docs/conventions.md).

A pose that fails gets its status; nothing is raised for it.

:func:`~wrenchset.sweep.columns.column_kinds` lists the columns with what each
may hold, and :func:`check_columns` says whether a stored chunk holds them.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from ..aws import capacity_margin
from ..cables.catenary import catenary_given_tau_x, catenary_state
from ..distribution import DistributionStatus, distribute
from ..geometry import ChordGeometry, chord_geometry
from ..poses import Poses
from ..robot import Robot
from ..status import labels_of
from .columns import COLUMN_DTYPES, column_kinds, per_cable_columns

__all__ = ["check_columns", "evaluate_poses", "sample_mask"]

log = logging.getLogger(__name__)

#: status recorded for a pose whose evaluation raised.
ERROR_STATUS = "error"


@dataclass(frozen=True)
class _Distribution:
    """Min-norm distribution at one payload, (P, m) arrays; status labels (P,)."""

    status: np.ndarray
    ok: np.ndarray
    tau_x: np.ndarray
    tau_z: np.ndarray
    tension_max: np.ndarray
    length: np.ndarray
    validity: np.ndarray


def sample_mask(index: np.ndarray, total: int, samples: int) -> np.ndarray:
    """Which of the global pose indices get the elastic-catenary check.

    Every ``stride``-th pose of the sweep, ``stride = ceil(total / samples)``,
    so the sample is the same whatever the chunking.
    """
    if samples <= 0 or total <= 0:
        return np.zeros(index.shape, dtype=bool)
    stride = max(1, -(-total // samples))
    return index % stride == 0


def check_columns(columns: dict[str, np.ndarray], m: int, first: int, stop: int) -> str | None:
    """What is wrong with ``columns`` as the columns of the poses ``first`` to ``stop - 1`` of a sweep of a
    robot of ``m`` cables (:func:`~.columns.column_kinds`), in a few words; None when nothing is.

    Every column must be an array (stop - first,) of its kind's dtype, the coordinates finite, the
    statuses known ones, and the ``pose`` column ``first, ..., stop - 1``.
    """
    kinds = column_kinds(m)
    missing = [k for k in kinds if k not in columns]
    if missing:
        return f"no column {', '.join(missing[:3])}{' ...' if len(missing) > 3 else ''}"
    extra = sorted(str(k)[:40] for k in columns if k not in kinds)
    if extra:
        return f"unexpected column {', '.join(extra[:3])}{' ...' if len(extra) > 3 else ''}"
    count = stop - first
    for name, kind in kinds.items():
        values = columns[name]
        if not isinstance(values, np.ndarray) or values.shape != (count,):
            shape = getattr(values, "shape", type(values).__name__)
            return f"column {name} has shape {str(shape)[:30]}, expected ({count},)"
        if kind == "status":
            if values.dtype.kind != "U":
                return f"column {name} has dtype {values.dtype}, expected text"
            unknown = np.setdiff1d(values, _STATUSES)
            if unknown.size:
                return f"column {name} holds an unknown status {str(unknown[0])[:30]!r}"
            continue
        if values.dtype != COLUMN_DTYPES[kind]:
            return f"column {name} has dtype {values.dtype}, expected {COLUMN_DTYPES[kind]}"
        if kind == "coordinate" and not np.all(np.isfinite(values)):
            return f"column {name} holds NaN or infinity"
    if not np.array_equal(columns["pose"], np.arange(first, stop)):
        return f"column pose is not the poses {first} to {stop - 1}"
    return None


def evaluate_poses(robot: Robot, poses: Poses, index: np.ndarray, total: int, elastic_samples: int
                   ) -> dict[str, np.ndarray]:
    """Evaluate the poses of one chunk of a sweep.

    Parameters
    ----------
    robot
    poses
        The chunk's P poses.
    index : ndarray (P,) of int
        Their indices in the whole sweep (for the elastic sample).
    total
        Number of poses in the whole sweep.
    elastic_samples
        Target size of the elastic-catenary sample over the whole sweep.

    Returns
    -------
    dict of str to ndarray (P,)
        The columns of the per-pose table (see ``docs/report.md``).
    """
    P, m = len(poses), robot.m
    cols: dict[str, np.ndarray] = {"pose": np.asarray(index, dtype=np.int64)}
    for k, name in enumerate(("x", "y", "z")):
        cols[name] = poses.position[:, k].copy()
    for k, name in enumerate(("roll", "pitch", "yaw")):
        cols[name] = poses.rpy[:, k].copy()

    margin, feasible = _guarded(lambda sub: _capacity(robot, sub), poses, (np.nan, False))
    massless = robot.with_changes(linear_density=0.0)
    margin0, feasible0 = _guarded(lambda sub: _capacity(massless, sub), poses, (np.nan, False))
    cols["feasible"], cols["margin"] = feasible, margin
    cols["feasible_massless"], cols["margin_massless"] = feasible0, margin0
    cols["models_disagree"] = feasible != feasible0

    validity = np.full(P, np.inf)
    for tag, payload in (("light", robot.payload_min), ("heavy", robot.payload_max)):
        dist = _distribution(robot, poses, payload)
        cols[f"status_{tag}"] = dist.status
        validity = np.fmin(validity, np.where(dist.ok, dist.validity.min(axis=1), np.nan))
        peak = np.where(dist.ok[:, None], dist.tension_max, np.nan)
        cols[f"tension_peak_{tag}"] = _nanmax_rows(peak)
        for name, values in zip(per_cable_columns(f"tension_{tag}", m), dist.tension_max.T, strict=True):
            cols[name] = values
        for name, values in zip(per_cable_columns(f"length_{tag}", m), dist.length.T, strict=True):
            cols[name] = values
        if tag == "heavy":
            heavy = dist
    cols["validity_min"] = np.where(np.isinf(validity), np.nan, validity)

    sampled = sample_mask(cols["pose"], total, elastic_samples) & heavy.ok
    t_err, l_err = np.full(P, np.nan), np.full(P, np.nan)
    if np.any(sampled):
        rows = np.flatnonzero(sampled)
        t_err[rows], l_err[rows] = _elastic_errors(robot, chord_geometry(robot, poses[rows]), heavy, rows)
    cols["elastic_sampled"] = sampled
    cols["elastic_tension_error"] = t_err
    cols["elastic_length_error"] = l_err
    return cols


def _nanmax_rows(a: np.ndarray) -> np.ndarray:
    out = np.full(a.shape[0], np.nan)
    good = np.any(np.isfinite(a), axis=1)
    out[good] = np.nanmax(a[good], axis=1)
    return out


def _guarded(compute, poses: Poses, failed):
    """``compute(poses)``; when the batch raises, pose by pose, failed poses get ``failed``."""
    try:
        return compute(poses)
    except Exception as exc:  # noqa: BLE001 - one bad pose must not abort a sweep
        log.warning("batch evaluation failed (%s); evaluating pose by pose", exc)
    outs = []
    for p in range(len(poses)):
        try:
            outs.append(tuple(np.asarray(v)[0] for v in compute(poses[p])))
        except Exception:  # noqa: BLE001
            outs.append(failed)
    return tuple(np.array(v) for v in zip(*outs, strict=True))


# --------------------------------------------------------------------------- measures
def _capacity(robot: Robot, poses: Poses) -> tuple[np.ndarray, np.ndarray]:
    """Capacity margin [N] and feasibility of the required wrench set, (P,) each."""
    result = capacity_margin(robot, poses)
    return np.asarray(result.margin, dtype=float), np.asarray(result.feasible, dtype=bool)


def _distribution(robot: Robot, poses: Poses, payload: float) -> _Distribution:
    """The min-norm distribution at ``payload``; a pose that fails keeps its status."""
    try:
        res = distribute(robot, poses, payload=payload, objective="min-norm")
    except Exception as exc:  # noqa: BLE001 - recorded, never aborts the sweep
        log.warning("tension distribution failed on a chunk: %s", exc)
        nan = np.full((len(poses), robot.m), np.nan)
        return _Distribution(np.full(len(poses), ERROR_STATUS), np.zeros(len(poses), bool), nan, nan, nan, nan, nan)
    labels = _status_labels(res.status)
    ok = np.asarray(res.optimal, dtype=bool)
    return _Distribution(labels, ok, np.asarray(res.tau_x, dtype=float), np.asarray(res.tau_z, dtype=float),
                         np.asarray(res.tension_max, dtype=float),
                         np.asarray(res.length, dtype=float), np.asarray(res.validity_ratio, dtype=float))


#: every status a pose can get
_STATUSES = np.union1d([s.label for s in DistributionStatus], [ERROR_STATUS])


def _status_labels(status) -> np.ndarray:
    """:class:`DistributionStatus` codes as their text labels."""
    return labels_of(DistributionStatus, status)


def _elastic_errors(robot: Robot, geometry: ChordGeometry, heavy: _Distribution, rows: np.ndarray):
    """Relative errors of the parabolic maximal tension and length against the
    elastic catenary carrying the same tau_x; the largest over the cables.
    """
    tau_x = heavy.tau_x[rows]
    w = robot.weight_per_length
    ea = robot.axial_stiffness
    compliance = np.where(np.isfinite(ea), 1.0 / np.where(np.isfinite(ea), ea, 1.0), 0.0)
    tau_z, l0, res = catenary_given_tau_x(geometry, tau_x, w, compliance, heavy.tau_z[rows], heavy.length[rows])
    state = catenary_state(tau_x, tau_z, l0, w, w, geometry.length)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_err = np.abs(heavy.tension_max[rows] - state.tension_max) / state.tension_max
        l_err = np.abs(heavy.length[rows] - l0) / l0
    converged = np.all(res <= 1e-8, axis=1)
    return np.where(converged, t_err.max(axis=1), np.nan), np.where(converged, l_err.max(axis=1), np.nan)
