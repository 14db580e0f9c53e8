"""Reading a robot file into a validated :class:`~wrenchset.robot.Robot`.

:func:`load_robot` reads the file within the limits of
:mod:`wrenchset.exchange.robot_file`, :func:`robot_from_mapping` checks the
data against the schema (:mod:`wrenchset.exchange.robot_schema`), fills in
the defaults (``cable`` for every cable, zeros for an absent ``required``),
and checks what the values forbid together, naming the file's keys.  Every
mistake is refused with one :class:`~wrenchset.exceptions.ConfigError` whose
lines name the file, the key path and what is wrong.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from .._validate import raise_problems
from ..exceptions import ConfigError
from ..regions import BoxRegion, CylinderRegion, Workspace
from ..robot import Robot, RobotKeys, consistency_problems
from .robot_file import load_robot_data
from .robot_schema import CableSpec, RequiredSpec, RobotSpec, TensionSpec, WorkspaceSpec, validate_spec

__all__ = ["load_robot", "robot_from_mapping"]


def load_robot(path: str | os.PathLike[str]) -> Robot:
    """Read and validate a robot file.

    Parameters
    ----------
    path
        A YAML robot file (``docs/robot-files.md`` documents every key), as a
        ``str`` or an ``os.PathLike``.

    Raises
    ------
    ConfigError
        ``path`` is not a path; the file cannot be read (missing, not a
        regular file, over 16 MB, not UTF-8), is not plain YAML (bad syntax,
        a tag, a duplicate key, aliases expanding too far, nested too deep),
        or describes an invalid robot; the message names the file and the key
        path.  See :mod:`wrenchset.exchange.robot_file` for the limits.
    """
    data, source = load_robot_data(path)
    return robot_from_mapping(data, source=source)


def robot_from_mapping(data: Any, source: str = "<mapping>") -> Robot:
    """Validate a robot description already parsed into Python objects.

    Raises
    ------
    ConfigError
        With one ``(key_path, message)`` per problem.
    """
    source = str(source)
    if not isinstance(data, Mapping):
        raise ConfigError(source, [("", f"expected a mapping of keys at the top level, got "
                                        f"{type(data).__name__}")])
    return _build(validate_spec(data, source), dict(data), source)


def _build(spec: RobotSpec, raw: dict, source: str) -> Robot:
    problems: list[tuple[str, str]] = []
    anchors, attachments, overrides, names, where = _cable_lists(spec, problems)
    raise_problems(source, problems)

    m = len(anchors)
    dflt = spec.cable
    rho = np.array([o.linear_density or dflt.linear_density for o in overrides])
    ea = np.array([o.axial_stiffness or dflt.axial_stiffness or np.nan for o in overrides])
    t_min, t_max = _tension_limits(dflt.tension, overrides, where, problems)
    disturbance_min, disturbance_max, required = _required(spec.required)
    values: dict[str, Any] = dict(
        name=spec.name,
        motion=spec.motion,
        gravity=float(spec.gravity),
        mass=float(spec.platform.mass),
        center_of_mass=np.array(spec.platform.center_of_mass, dtype=float),
        payload_min=float(spec.platform.payload.min),
        payload_max=float(spec.platform.payload.max),
        anchors=np.array(anchors, dtype=float).reshape(m, 3),
        attachments=np.array(attachments, dtype=float).reshape(m, 3),
        linear_density=rho.reshape(m),
        axial_stiffness=ea.reshape(m),
        tension_min=t_min,
        tension_max=t_max,
        cable_names=tuple(names),
        workspace=_region(spec.workspace),
        disturbance_min=disturbance_min,
        disturbance_max=disturbance_max,
        required_wrenches=required,
        max_sag_ratio=float(dflt.max_sag_ratio),
    )
    problems += consistency_problems(values, _FileKeys(where, overrides))
    raise_problems(source, problems)
    return Robot(**values, description=spec.description, source=source, raw=raw)


def _tension_limits(default: TensionSpec, overrides: list[CableSpec], where: str,
                    problems: list[tuple[str, str]]) -> tuple[np.ndarray, np.ndarray]:
    """[N] tension_min, tension_max (m,): each cable's override, else the default (NaN where neither
    gives one, with a problem).
    """
    t_min, t_max = np.full(len(overrides), np.nan), np.full(len(overrides), np.nan)
    for i, o in enumerate(overrides):
        own = o.tension
        lo = own.min if own is not None and own.min is not None else default.min
        hi = own.max if own is not None and own.max is not None else default.max
        if lo is None or hi is None:
            key = f"{where}[{i}].tension" if own is not None else "cable.tension"
            problems.append((f"{key}.{'min' if lo is None else 'max'}", "missing key"))
            continue
        t_min[i], t_max[i] = lo, hi
    return t_min, t_max


def _required(spec: RequiredSpec | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Disturbance bounds (6,), (6,) and further required wrenches (k, 6) [N, N m]; zeros where absent."""
    lo, hi, extra = np.zeros(6), np.zeros(6), np.zeros((0, 6))
    if spec is None:
        return lo, hi, extra
    for part, rows in (("force", slice(0, 3)), ("moment", slice(3, 6))):
        rng = getattr(spec.disturbance, part) if spec.disturbance is not None else None
        if rng is not None:
            lo[rows], hi[rows] = rng.min, rng.max
    if spec.wrenches:
        extra = np.array(spec.wrenches, dtype=float)
    return lo, hi, extra


def _cable_lists(spec: RobotSpec, problems: list[tuple[str, str]]):
    """Anchors, attachments, per-cable overrides and names from either form."""
    if spec.cables is not None and (spec.anchors is not None or spec.attachments is not None):
        problems.append(("cables", "give the cables either as 'cables' or as 'anchors' and "
                                   "'attachments' lists, not both"))
        return [], [], [], [], "cables"
    if spec.cables is not None:
        anchors, attachments = [], []
        for i, c in enumerate(spec.cables):
            anchors.append(c.anchor)
            if c.attachment is None:
                if spec.motion != "point":
                    problems.append((f"cables[{i}].attachment", "missing key"))
                attachments.append([0.0, 0.0, 0.0])
            else:
                attachments.append(c.attachment)
        names = [c.name or f"cable {i + 1}" for i, c in enumerate(spec.cables)]
        if not spec.cables:
            problems.append(("cables", "no cables given"))
        return anchors, attachments, list(spec.cables), names, "cables"
    if spec.anchors is None:
        problems.append(("cables", "missing key (or give 'anchors' and 'attachments' lists)"))
        return [], [], [], [], "cables"
    anchors = list(spec.anchors)
    if spec.attachments is None:
        if spec.motion != "point":
            problems.append(("attachments", "missing key"))
        attachments = [[0.0, 0.0, 0.0]] * len(anchors)
    else:
        attachments = list(spec.attachments)
        if len(attachments) != len(anchors):
            problems.append(("attachments", f"{len(attachments)} attachments for {len(anchors)} anchors: "
                                            "give one attachment per anchor"))
    overrides = [CableSpec(anchor=a) for a in anchors]
    names = [f"cable {i + 1}" for i in range(len(anchors))]
    return anchors, attachments, overrides, names, "anchors"


def _region(ws: WorkspaceSpec | None) -> Workspace | None:
    if ws is None:
        return None
    if ws.cylinder is not None:
        c = ws.cylinder
        return CylinderRegion(np.array(c.center, dtype=float), float(c.radius), float(c.height))
    b = ws.box
    assert b is not None
    return BoxRegion(np.array(b.min, dtype=float), np.array(b.max, dtype=float))


class _FileKeys(RobotKeys):
    """The key paths of a robot file, for :func:`~wrenchset.robot.consistency_problems`: the cables
    are ``cables[i]`` or ``anchors``/``attachments`` (``where``), a tension is the cable's own or
    the default ``cable.tension``.
    """

    payload = "platform.payload"
    center_of_mass = "platform.center_of_mass"
    needs_n_cables = True

    def __init__(self, where: str, overrides: list[CableSpec]):
        self.cables = where
        self._own_tension = [o.tension is not None for o in overrides]

    def point(self, what: str, i: int) -> str:
        return _point_key(self.cables, i, what)

    def tension(self, i: int) -> str:
        return f"{self.cables}[{i}].tension" if self._own_tension[i] else "cable.tension"

    def workspace(self, region: Workspace) -> str:
        return "workspace.cylinder" if isinstance(region, CylinderRegion) else "workspace.box"

    def disturbance(self, part: str, bound: str | None) -> str:
        return f"required.disturbance.{part}" + (f".{bound}" if bound else "")

    def wrench(self, i: int) -> str:
        return f"required.wrenches[{i}]"


def _point_key(where: str, i: int, what: str) -> str:
    if where == "cables":
        return f"cables[{i}].{what}"
    return f"{what}s[{i}]"
