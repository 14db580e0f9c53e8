"""The headline figures of a workspace sweep, as JSON-ready data and Markdown.

:func:`summarize` condenses the per-pose table of a sweep
(:class:`wrenchset.sweep.SweepResult`) into what a designer asks first: how
much of the workspace carries the whole payload range, with what margin, how
hard the cables work, and whether the heavy-cable (parabolic) model holds.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..sweep import SweepResult
from ..workspace import RegionLattice, require_workspace
from .tables import label_codes

__all__ = ["summarize", "summary_markdown", "position_aggregates", "region_measure", "run_times"]


def position_aggregates(result: SweepResult) -> dict[str, np.ndarray]:
    """Per lattice point (K,), over its orientations: worst case of each measure.

    ``feasible`` holds where every orientation is feasible (the point belongs
    to the wrench-feasible workspace of the whole orientation set),
    ``margin`` and ``validity_min`` are the smallest, ``tension_peak_heavy``
    the largest, ``models_disagree`` whether any orientation disagrees.
    """
    cols = result.columns
    K, O = len(result.plan.lattice.points), len(result.plan.orientations)

    def grid(name):
        return np.asarray(cols[name]).reshape(K, O)

    with np.errstate(invalid="ignore"):
        return {
            "feasible": grid("feasible").all(axis=1),
            "feasible_massless": grid("feasible_massless").all(axis=1),
            "models_disagree": grid("models_disagree").any(axis=1),
            "margin": _nanreduce(np.nanmin, grid("margin")),
            "margin_massless": _nanreduce(np.nanmin, grid("margin_massless")),
            "validity_min": _nanreduce(np.nanmin, grid("validity_min")),
            "tension_peak_heavy": _nanreduce(np.nanmax, grid("tension_peak_heavy")),
            "tension_peak_light": _nanreduce(np.nanmax, grid("tension_peak_light")),
        }


def _nanreduce(fn, a: np.ndarray) -> np.ndarray:
    out = np.full(a.shape[0], np.nan)
    good = np.any(np.isfinite(a), axis=1)
    if np.any(good):
        out[good] = fn(a[good], axis=1)
    return out


def _where(cols: dict[str, np.ndarray], p: int) -> dict[str, Any]:
    return {"pose": int(cols["pose"][p]),
            "position": [round(float(cols[k][p]), 6) for k in ("x", "y", "z")],
            "rpy_deg": [round(float(np.degrees(cols[k][p])), 6) for k in ("roll", "pitch", "yaw")]}


def _extreme(cols: dict[str, np.ndarray], name: str, largest: bool) -> dict[str, Any] | None:
    values = np.asarray(cols[name], dtype=float)
    finite = np.isfinite(values)
    if not np.any(finite):
        return None
    values = np.where(finite, values, -np.inf if largest else np.inf)
    p = int(np.argmax(values) if largest else np.argmin(values))
    return {"value": float(values[p]), **_where(cols, p)}


def _counts(labels: np.ndarray) -> dict[str, int]:
    names, codes = label_codes(labels)
    return {n: int(c) for n, c in zip(names, np.bincount(codes, minlength=len(names)), strict=True)}


def _fraction(mask: np.ndarray) -> float:
    return float(np.mean(mask)) if mask.size else float("nan")


def _stats(values: np.ndarray) -> dict[str, Any]:
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if not v.size:
        return {"samples": 0, "max": None, "median": None}
    return {"samples": int(v.size), "max": float(v.max()), "median": float(np.median(v))}


def _region_text(result: SweepResult) -> str:
    w = require_workspace(result.plan.robot)
    from ..regions import CylinderRegion

    if isinstance(w, CylinderRegion):
        return (f"cylinder r = {w.radius:g} m, z = {w.z_range[0]:g}..{w.z_range[1]:g} m, "
                f"axis at ({w.center[0]:g}, {w.center[1]:g})")
    return f"box {np.round(w.min, 6).tolist()} .. {np.round(w.max, 6).tolist()} m"


def _measure_name(lattice: RegionLattice) -> tuple[str, str]:
    flat = int(np.sum(lattice.spacing == 0))
    return ("volume", "m^3") if flat == 0 else (("area", "m^2") if flat == 1 else ("length", "m"))


def region_measure(region) -> float:
    """[m^3] volume of the region ([m^2] area of a flat one, [m] length of a line)."""
    from ..regions import CylinderRegion

    if isinstance(region, CylinderRegion):
        return float(np.pi * region.radius**2 * (region.height if region.height > 0 else 1.0))
    extent = region.max - region.min
    return float(np.prod(extent[extent > 0])) if np.any(extent > 0) else 0.0


def summarize(result: SweepResult) -> dict[str, Any]:
    """The summary of a sweep (``summary.json``); SI units, angles in degrees.

    Keys: ``robot``, ``sweep`` (poses, lattice points, orientations,
    resolution, chunks), ``feasibility`` (feasible fraction of the poses, of
    the positions for every orientation, and the feasible volume [m^3]),
    ``margin`` (worst and best capacity margin [N] and where),
    ``tension`` (largest maximal tension [N], which cable, where),
    ``parabolic_validity`` (fraction of poses where the minimal validity
    ratio of Eq 13 is >= 1, smallest ratio and where), ``massless``
    (massless verdict beside the heavy-cable one), ``elastic_catenary``
    (a-posteriori relative errors on the sample), ``status`` and ``run``
    (:func:`run_times`).
    """
    plan, cols = result.plan, result.columns
    robot, lattice = plan.robot, plan.lattice
    per_point = position_aggregates(result)
    feasible = np.asarray(cols["feasible"], dtype=bool)
    measure, unit = _measure_name(lattice)
    heavy_peak = np.asarray(cols["tension_peak_heavy"], dtype=float)
    largest = _extreme(cols, "tension_peak_heavy", largest=True)
    if largest is not None:
        tensions = np.stack([cols[f"tension_heavy_{i + 1}"] for i in range(robot.m)], axis=1)
        p = largest["pose"]
        cable = int(np.nanargmax(tensions[p]))
        largest["cable"] = robot.cable_names[cable]
        largest["payload_kg"] = robot.payload_max
    validity = np.asarray(cols["validity_min"], dtype=float)
    disagree = np.asarray(cols["models_disagree"], dtype=bool)
    feasible0 = np.asarray(cols["feasible_massless"], dtype=bool)
    n = len(feasible)
    return {
        "robot": {"name": robot.name, "file": robot.source, "cables": robot.m, "dof": robot.n,
                  "motion": robot.motion, "payload_kg": [robot.payload_min, robot.payload_max],
                  "region": _region_text(result)},
        "sweep": {"poses": n, "positions": int(len(lattice.points)), "orientations": int(len(plan.orientations)),
                  "orientation_set_deg": np.round(np.degrees(plan.orientations), 6).tolist(),
                  "resolution": plan.settings.resolution, "spacing_m": lattice.spacing.round(9).tolist(),
                  "chunks": plan.chunks, "fingerprint": plan.fingerprint},
        "feasibility": {
            "feasible_poses": int(feasible.sum()),
            "feasible_fraction": _fraction(feasible),
            "feasible_positions": int(per_point["feasible"].sum()),
            "feasible_position_fraction": _fraction(per_point["feasible"]),
            f"feasible_{measure}": region_measure(robot.workspace) * _fraction(per_point["feasible"]),
            f"region_{measure}": region_measure(robot.workspace),
            "measure_unit": unit,
        },
        "margin": {"worst": _extreme(cols, "margin", largest=False), "best": _extreme(cols, "margin", largest=True),
                   "empty_aws_poses": int(np.sum(np.isneginf(cols["margin"]))),
                   "unit": "N (moments over the characteristic length)"},
        "tension": {"largest": largest, "median_of_pose_maxima": _stats(heavy_peak)["median"], "unit": "N",
                    "limit_N": [float(robot.tension_min.min()), float(robot.tension_max.max())]},
        "parabolic_validity": {
            "valid_fraction": _fraction(validity >= 1.0),
            "smallest": _extreme(cols, "validity_min", largest=False),
            "criterion": "tau_x / (rho g L) >= 1 for every cable at both payloads (Eq 13)",
        },
        "massless": {"feasible_fraction": _fraction(feasible0), "disagreements": int(disagree.sum()),
                     "disagree_fraction": _fraction(disagree),
                     "feasible_only_with_massless": int(np.sum(feasible0 & ~feasible)),
                     "feasible_only_with_heavy": int(np.sum(feasible & ~feasible0))},
        "elastic_catenary": {
            "tension_relative_error": _stats(cols["elastic_tension_error"]),
            "length_relative_error": _stats(cols["elastic_length_error"]),
            "payload_kg": robot.payload_max,
            "method": "parabolic min-norm tau_x held; elastic catenary through A_i and B_i (a posteriori)",
        },
        "status": {"lightest_payload": _counts(cols["status_light"]),
                   "heaviest_payload": _counts(cols["status_heavy"])},
        "run": run_times(result),
    }


def run_times(result: SweepResult) -> dict[str, Any]:
    """The ``run`` entry of the summary: where the sweep's time went [s].

    ``compute_seconds`` (the chunks' time, summed over chunks, however many
    runs and worker processes they took) is ``compile_seconds`` (compiling
    wrenchset's kernels within them) plus ``evaluation_seconds``;
    ``poses_per_second`` is the poses over ``evaluation_seconds``, so that
    compilation never counts as evaluation.  ``writing_seconds`` is None here:
    :func:`~wrenchset.report.workspace_report.write_workspace_report` sets it,
    and adds the compilation during the writing to ``compile_seconds``.
    ``wall_seconds`` is the duration of this run of the sweep.  Times are
    rounded to the millisecond, ``evaluation_seconds`` as the difference of the
    rounded times.
    """
    compute = round(result.compute_seconds, 3)
    compiled = round(min(result.compile_seconds, result.compute_seconds), 3)
    evaluation = round(compute - compiled, 3)
    poses = result.plan.total
    return {"wall_seconds": round(result.wall_seconds, 3), "compute_seconds": compute,
            "compile_seconds": compiled, "evaluation_seconds": evaluation, "writing_seconds": None,
            "poses_per_second": round(poses / evaluation, 1) if evaluation > 0 else None,
            "chunks_computed": len(result.computed), "chunks_reused": len(result.reused)}


def _plural(n: int, noun: str) -> str:
    return f"{n:,} {noun}" + ("" if n == 1 else "s")


def _pose_text(where: dict[str, Any] | None) -> str:
    if where is None:
        return "n/a"
    x, y, z = where["position"]
    text = f"at ({x:g}, {y:g}, {z:g}) m"
    if any(where["rpy_deg"]):
        text += " rpy ({:g}, {:g}, {:g}) deg".format(*where["rpy_deg"])
    return text


def _pct(x: float | None) -> str:
    return "n/a" if x is None or not np.isfinite(x) else f"{100 * x:.3g} %"


def _run_text(run: dict[str, Any]) -> str:
    rate = run.get("poses_per_second")
    writing = run.get("writing_seconds")
    return (f"compilation {run['compile_seconds']:.3g} s, evaluation {run['evaluation_seconds']:.3g} s ("
            + (f"{rate:,.0f} poses/s" if rate else "n/a") + "), writing "
            + (f"{writing:.3g} s" if writing is not None else "not timed")
            + f"; sweep {run['wall_seconds']:.3g} s wall ({_plural(run['chunks_computed'], 'chunk')} computed, "
            f"{run['chunks_reused']} reused)")


def summary_markdown(summary: dict[str, Any]) -> str:
    """``summary.md``: the summary for people."""
    r, s, f = summary["robot"], summary["sweep"], summary["feasibility"]
    m, t, v = summary["margin"], summary["tension"], summary["parabolic_validity"]
    ml, e, run = summary["massless"], summary["elastic_catenary"], summary["run"]
    unit = f["measure_unit"]
    measure = next(k.removeprefix("feasible_") for k in f if k.startswith("feasible_") and k.endswith(
        ("volume", "area", "length")))
    worst, best = m["worst"], m["best"]
    largest = t["largest"]
    lines = [
        f"# Workspace report: {r['name']}",
        "",
        f"{r['cables']} cables, {r['dof']} DOF ({r['motion']}), payload {r['payload_kg'][0]:g}-"
        f"{r['payload_kg'][1]:g} kg; workspace {r['region']}; robot file `{r['file']}`.",
        "",
        "| | |",
        "|---|---|",
        f"| poses evaluated | {s['poses']:,} ({s['positions']:,} positions x {s['orientations']} orientations, "
        f"resolution {s['resolution']}) |",
        f"| wrench-feasible poses | {f['feasible_poses']:,} ({_pct(f['feasible_fraction'])}) |",
        f"| wrench-feasible {measure} (every orientation) | {f['feasible_' + measure]:.4g} {unit} of "
        f"{f['region_' + measure]:.4g} {unit} ({_pct(f['feasible_position_fraction'])} of the positions) |",
        "| worst capacity margin | " + (f"{worst['value']:.4g} N {_pose_text(worst)}" if worst else "n/a")
        + (f"; the AWS is empty at {m['empty_aws_poses']:,} poses" if m["empty_aws_poses"] else "") + " |",
        "| best capacity margin | " + (f"{best['value']:.4g} N {_pose_text(best)}" if best else "n/a") + " |",
        "| largest tension (heaviest payload) | " + (
            f"{largest['value']:.5g} N in {largest['cable']} {_pose_text(largest)}" if largest else "n/a") + " |",
        f"| parabolic model valid (Eq 13) | {_pct(v['valid_fraction'])} of the poses; smallest ratio "
        + (f"{v['smallest']['value']:.3g} {_pose_text(v['smallest'])}" if v["smallest"] else "n/a") + " |",
        f"| massless model verdict differs | {ml['disagreements']:,} poses ({_pct(ml['disagree_fraction'])}): "
        f"{ml['feasible_only_with_massless']:,} feasible only if the cable mass is ignored, "
        f"{ml['feasible_only_with_heavy']:,} only with it |",
        f"| elastic catenary, tension error | max {_pct(e['tension_relative_error']['max'])}, median "
        f"{_pct(e['tension_relative_error']['median'])} on {e['tension_relative_error']['samples']} poses |",
        f"| elastic catenary, length error | max {_pct(e['length_relative_error']['max'])}, median "
        f"{_pct(e['length_relative_error']['median'])} |",
        "| run time | " + _run_text(run) + " |",
        "",
        "Status of the min-norm distribution: lightest payload "
        + ", ".join(f"{k} {n:,}" for k, n in summary["status"]["lightest_payload"].items())
        + "; heaviest payload "
        + ", ".join(f"{k} {n:,}" for k, n in summary["status"]["heaviest_payload"].items()) + ".",
        "",
    ]
    return "\n".join(lines)
