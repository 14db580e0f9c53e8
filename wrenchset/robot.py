"""The validated description of a cable robot, read from a YAML file.

A robot file (see ``docs/robot-files.md``) is checked against a schema before
anything is computed: a mistake is refused with one :class:`ConfigError` whose
lines name the file, the key path and what is wrong.  The validated
:class:`Robot` holds plain numpy arrays, cables on the leading axis, and is
what every computation in wrenchset takes.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal, Mapping

import numpy as np
import yaml
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    model_validator,
)

from .exceptions import ConfigError
from .tolerances import tol

__all__ = [
    "Robot",
    "Workspace",
    "CylinderRegion",
    "BoxRegion",
    "load_robot",
    "robot_from_mapping",
    "MOTIONS",
]

#: Degrees of freedom of each kind of platform motion, and the rows of the
#: 6-D wrench ``[Fx, Fy, Fz, Mx, My, Mz]`` that they keep.
MOTIONS: dict[str, tuple[int, ...]] = {
    "spatial": (0, 1, 2, 3, 4, 5),
    "point": (0, 1, 2),
    "planar": (0, 2, 4),  # x-z plane: Fx, Fz and the moment about y
}


# --------------------------------------------------------------------------- schema
def _finite(v: Any) -> Any:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"expected a number, got {v!r}")
    try:
        x = float(v)
    except OverflowError:
        raise ValueError(f"expected a finite number, got an integer of {len(str(v))} digits") from None
    if not math.isfinite(x):
        raise ValueError(f"expected a finite number, got {v}")
    return x


def _numbers(count: int):
    """A validator of a list of exactly ``count`` finite numbers."""

    def check(v: Any) -> Any:
        if not isinstance(v, (list, tuple)):
            raise ValueError(f"expected {count} numbers, got {v!r}")
        if len(v) != count:
            raise ValueError(f"expected {count} numbers, got {len(v)}")
        return [_finite(x) for x in v]

    return check


Number = Annotated[float, BeforeValidator(_finite)]
Vec3 = Annotated[list[float], BeforeValidator(_numbers(3))]
Vec6 = Annotated[list[float], BeforeValidator(_numbers(6))]
Positive = Annotated[float, BeforeValidator(_finite), Field(gt=0)]
NonNegative = Annotated[float, BeforeValidator(_finite), Field(ge=0)]


#: The default ``cable.max_sag_ratio``: a mid-span sag at most as deep as the chord is long
#: (a validity ratio, Eq 13, of 1/8 for a level chord; see wrenchset.bounds).
DEFAULT_MAX_SAG_RATIO = 1.0


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class _TensionSpec(_Strict):
    min: NonNegative | None = None
    max: Positive | None = None


class _CableDefaults(_Strict):
    linear_density: Positive
    axial_stiffness: Positive | None = None
    tension: _TensionSpec
    max_sag_ratio: Positive = DEFAULT_MAX_SAG_RATIO


class _CableSpec(_Strict):
    anchor: Vec3
    attachment: Vec3 | None = None
    name: str | None = None
    linear_density: Positive | None = None
    axial_stiffness: Positive | None = None
    tension: _TensionSpec | None = None


class _PayloadSpec(_Strict):
    min: NonNegative = 0.0
    max: NonNegative = 0.0

    @model_validator(mode="after")
    def _ordered(self) -> "_PayloadSpec":
        if self.min > self.max:
            raise ValueError(f"min ({self.min:g} kg) is above max ({self.max:g} kg)")
        return self


class _PlatformSpec(_Strict):
    mass: Positive
    center_of_mass: Vec3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])
    payload: _PayloadSpec = Field(default_factory=_PayloadSpec)


class _CylinderSpec(_Strict):
    center: Vec3
    radius: Positive
    height: NonNegative


class _RangeSpec(_Strict):
    """An axis-aligned range of 3-vectors: a box [m], or a force [N] or moment [N m] range."""

    min: Vec3
    max: Vec3

    @model_validator(mode="after")
    def _ordered(self) -> "_RangeSpec":
        bad = [ax for ax, lo, hi in zip("xyz", self.min, self.max) if lo > hi]
        if bad:
            raise ValueError(f"min is above max along {', '.join(bad)}")
        return self


class _WorkspaceSpec(_Strict):
    cylinder: _CylinderSpec | None = None
    box: _RangeSpec | None = None

    @model_validator(mode="after")
    def _one_region(self) -> "_WorkspaceSpec":
        if (self.cylinder is None) == (self.box is None):
            raise ValueError("give exactly one region: 'cylinder' or 'box'")
        return self


class _DisturbanceSpec(_Strict):
    force: _RangeSpec | None = None
    moment: _RangeSpec | None = None


class _RequiredSpec(_Strict):
    disturbance: _DisturbanceSpec | None = None
    wrenches: list[Vec6] = Field(default_factory=list)


class _RobotSpec(_Strict):
    name: str
    description: str | None = None
    motion: Literal["spatial", "point", "planar"] = "spatial"
    gravity: Positive = 9.81
    platform: _PlatformSpec
    cable: _CableDefaults
    cables: list[_CableSpec] | None = None
    anchors: list[Vec3] | None = None
    attachments: list[Vec3] | None = None
    workspace: _WorkspaceSpec | None = None
    required: _RequiredSpec | None = None


# --------------------------------------------------------------------------- regions
@dataclass(frozen=True)
class CylinderRegion:
    """Vertical cylinder: its axis through ``center`` [m], from ``center[2]`` up
    to ``center[2] + height`` [m], of radius ``radius`` [m]."""

    center: np.ndarray
    radius: float
    height: float

    @property
    def centroid(self) -> np.ndarray:
        """[m] (3,) centre of the cylinder, half-way up its axis."""
        return self.center + np.array([0.0, 0.0, self.height / 2])

    @property
    def z_range(self) -> tuple[float, float]:
        """[m] lowest and highest z of the cylinder."""
        return float(self.center[2]), float(self.center[2] + self.height)

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """[m] corners (3,), (3,) of the bounding box."""
        r = self.radius
        lo = self.center + np.array([-r, -r, 0.0])
        hi = self.center + np.array([r, r, self.height])
        return lo, hi

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Which of ``points`` (..., 3) [m] lie in the cylinder (boundary included)."""
        p = np.asarray(points, dtype=float)
        d2 = (p[..., 0] - self.center[0]) ** 2 + (p[..., 1] - self.center[1]) ** 2
        z0, z1 = self.z_range
        eps = tol.coincide
        return (d2 <= (self.radius + eps) ** 2) & (p[..., 2] >= z0 - eps) & (p[..., 2] <= z1 + eps)


@dataclass(frozen=True)
class BoxRegion:
    """Axis-aligned box from ``min`` to ``max`` [m] (a flat box is a plane region)."""

    min: np.ndarray
    max: np.ndarray

    @property
    def centroid(self) -> np.ndarray:
        """[m] (3,) centre of the box."""
        return (self.min + self.max) / 2

    @property
    def z_range(self) -> tuple[float, float]:
        """[m] lowest and highest z of the box."""
        return float(self.min[2]), float(self.max[2])

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """[m] corners (3,), (3,) of the box (copies)."""
        return self.min.copy(), self.max.copy()

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Which of ``points`` (..., 3) [m] lie in the box (boundary included)."""
        p = np.asarray(points, dtype=float)
        eps = tol.coincide
        return np.all((p >= self.min - eps) & (p <= self.max + eps), axis=-1)


Workspace = CylinderRegion | BoxRegion


# --------------------------------------------------------------------------- robot
@dataclass(frozen=True, eq=False)
class Robot:
    """A validated cable robot; arrays have the cables on their leading axis.

    Attributes
    ----------
    name : str
    motion : {"spatial", "point", "planar"}
        Platform mobility: 6 DOF, 3 translations (all cables at the platform
        origin), or 3 DOF in the vertical x-z plane (x, z, rotation about y).
    gravity : float
        [m/s^2] along -z of the fixed frame.
    mass : float
        [kg] platform mass without payload.
    center_of_mass : ndarray (3,)
        [m] platform centre of mass in the platform frame (where the payload
        is carried too).
    payload_min, payload_max : float
        [kg] payload range.
    anchors : ndarray (m, 3)
        [m] drawing points a_i in the fixed frame.
    attachments : ndarray (m, 3)
        [m] attachment points b_i in the platform frame.
    linear_density : ndarray (m,)
        [kg/m] rho_i.
    axial_stiffness : ndarray (m,)
        [N] E*A of each cable; NaN where the file gives none.
    tension_min, tension_max : ndarray (m,)
        [N] allowed tension anywhere along each cable.
    max_sag_ratio : float
        Largest mid-span sag of a cable over its chord that the bounds admit
        (``cable.max_sag_ratio``, default :data:`DEFAULT_MAX_SAG_RATIO`; see
        :mod:`wrenchset.bounds`).
    cable_names : tuple of str
    workspace : CylinderRegion or BoxRegion or None
        The default region of sweeps and reports.
    disturbance_min, disturbance_max : ndarray (6,)
        [N, N m] bounds of the disturbance wrench ``[Fx, Fy, Fz, Mx, My, Mz]``
        at O_B in the fixed frame that must be balanced on top of the gravity
        of platform and payload, for every payload of the payload range
        (the ``required.disturbance`` section); zeros when the file gives none.
    required_wrenches : ndarray (k, 6)
        [N, N m] further wrenches at O_B, fixed frame, that must be available
        (``required.wrenches``); shape (0, 6) when the file gives none.
        Components outside :attr:`wrench_rows` are zero.
    source : str
        The file (or ``"<mapping>"``) the robot was read from.
    """

    name: str
    motion: str
    gravity: float
    mass: float
    center_of_mass: np.ndarray
    payload_min: float
    payload_max: float
    anchors: np.ndarray
    attachments: np.ndarray
    linear_density: np.ndarray
    axial_stiffness: np.ndarray
    tension_min: np.ndarray
    tension_max: np.ndarray
    cable_names: tuple[str, ...]
    workspace: Workspace | None = None
    disturbance_min: np.ndarray = field(default_factory=lambda: np.zeros(6))
    disturbance_max: np.ndarray = field(default_factory=lambda: np.zeros(6))
    required_wrenches: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))
    description: str | None = None
    source: str = "<mapping>"
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False)
    max_sag_ratio: float = DEFAULT_MAX_SAG_RATIO

    @property
    def m(self) -> int:
        """Number of cables."""
        return int(self.anchors.shape[0])

    @property
    def wrench_rows(self) -> tuple[int, ...]:
        """Rows of the 6-D wrench ``[F; M]`` that this robot's statics keep."""
        return MOTIONS[self.motion]

    @property
    def n(self) -> int:
        """Number of degrees of freedom (3 or 6)."""
        return len(self.wrench_rows)

    @property
    def weight_per_length(self) -> np.ndarray:
        """[N/m] rho_i g of each cable."""
        return self.linear_density * self.gravity

    def with_changes(self, **changes: Any) -> "Robot":
        """A copy with some attributes replaced (arrays are broadcast to (m,) or (m, 3)).

        Meant for studies and tests (``robot.with_changes(linear_density=1e-9)``);
        no file-level validation is repeated.
        """
        values = {k: getattr(self, k) for k in self.__dataclass_fields__}
        for key, val in changes.items():
            if key not in values:
                raise AttributeError(f"Robot has no attribute {key!r}")
            old = values[key]
            if key == "required_wrenches":
                val = np.array(val, dtype=float).reshape(-1, 6)
            elif isinstance(old, np.ndarray):
                val = np.broadcast_to(np.asarray(val, dtype=float), old.shape).copy()
            values[key] = val
        return Robot(**values)

    def summary(self) -> str:
        """A few lines describing the robot, for people."""
        lo, hi = self.tension_min, self.tension_max
        lines = [
            f"robot {self.name}: {self.m} cables, {self.n} DOF ({self.motion})",
            f"  platform {self.mass:g} kg, payload {self.payload_min:g}-{self.payload_max:g} kg, "
            f"g = {self.gravity:g} m/s^2",
            f"  cable density {_span(self.linear_density)} kg/m, EA {_span(self.axial_stiffness)} N, "
            f"tension {_span(lo)}..{_span(hi)} N",
        ]
        if self.workspace is not None:
            w = self.workspace
            if isinstance(w, CylinderRegion):
                lines.append(f"  workspace cylinder r = {w.radius:g} m, z {w.z_range[0]:g}..{w.z_range[1]:g} m, "
                             f"axis at ({w.center[0]:g}, {w.center[1]:g})")
            else:
                lines.append(f"  workspace box {np.round(w.min, 6).tolist()} .. {np.round(w.max, 6).tolist()} m")
        if np.any(self.disturbance_min != 0.0) or np.any(self.disturbance_max != 0.0):
            lines.append(f"  required disturbance {np.round(self.disturbance_min, 6).tolist()} .. "
                         f"{np.round(self.disturbance_max, 6).tolist()} N, N m")
        if len(self.required_wrenches):
            lines.append(f"  {len(self.required_wrenches)} further required wrench(es)")
        span = np.ptp(self.anchors, axis=0)
        lines.append(f"  anchor extent {np.round(span, 3).tolist()} m")
        return "\n".join(lines)


def _span(a: np.ndarray) -> str:
    a = np.asarray(a, dtype=float)
    if np.all(np.isnan(a)):
        return "unset"
    lo, hi = np.nanmin(a), np.nanmax(a)
    return f"{lo:g}" if lo == hi else f"{lo:g}-{hi:g}"


# --------------------------------------------------------------------------- loading
class _PlainLoader(yaml.SafeLoader):
    """The safe loader, reading ``7.85e6`` as a number.

    YAML 1.1 reads a float without a dot or a signed exponent (``7.85e6``,
    ``1e3``) as a string; engineers write numbers that way, so the YAML 1.2
    float forms are numbers here too.
    """


_PlainLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)

_YAML_CORE = "tag:yaml.org,2002:"
#: The tags of plain data; any other (``!!python/...``, ``!!binary``, a local
#: ``!tag``) is refused before anything is constructed.
_PLAIN_TAGS = frozenset(_YAML_CORE + t for t in ("str", "int", "float", "bool", "null", "map", "seq",
                                                  "merge", "timestamp"))


def load_robot(path: str | Path) -> Robot:
    """Read and validate a robot file.

    Parameters
    ----------
    path
        A YAML robot file (``docs/robot-files.md`` documents every key).

    Raises
    ------
    ConfigError
        The file cannot be read, is not plain YAML (bad syntax, a tag, a
        duplicate key), or describes an invalid robot; the message names the
        file and the key path.
    """
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(source, [("", f"cannot read the file: {exc.strerror or exc}")]) from None
    except UnicodeDecodeError as exc:
        raise ConfigError(source, [("", f"not a UTF-8 text file (byte {exc.start}): a robot file is "
                                        "plain YAML text")]) from None
    return robot_from_mapping(_read_plain_yaml(text, source), source=source)


def _read_plain_yaml(text: str, source: str) -> Any:
    """Parse YAML text into plain Python data, refusing tags and duplicate keys.

    The document is composed into nodes and checked before any object is
    constructed, so a ``!!python/...`` tag never reaches a constructor.
    """
    loader = _PlainLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            raise ConfigError(source, [("", "the file is empty: a robot file is a mapping of keys "
                                            "(see docs/robot-files.md)")])
        problems = _plain_yaml_problems(node)
        if problems:
            raise ConfigError(source, problems)
        return loader.construct_document(node)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise ConfigError(source, [("", f"{where}not valid YAML: {problem}")]) from None
    finally:
        loader.dispose()


def _plain_yaml_problems(root: yaml.Node) -> list[tuple[str, str]]:
    """``(key_path, message)`` for every non-plain tag and duplicate key under ``root``."""
    problems: list[tuple[int, str, str]] = []
    seen: set[int] = set()  # aliases share nodes; a recursive alias would loop
    stack: list[tuple[yaml.Node, tuple[Any, ...]]] = [(root, ())]
    while stack:
        node, loc = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        line = node.start_mark.line + 1
        if node.tag not in _PLAIN_TAGS:
            tag = node.tag.replace(_YAML_CORE, "!!")
            problems.append((line, _key_path(loc), f"line {line}: the tag {tag} is refused: a robot file is plain "
                                             "YAML (mappings, lists, numbers, strings), nothing is executed"))
            continue
        if isinstance(node, yaml.MappingNode):
            first: dict[str, int] = {}
            for key_node, value_node in node.value:
                key = key_node.value if isinstance(key_node, yaml.ScalarNode) else str(key_node.start_mark)
                key_line = key_node.start_mark.line + 1
                if key in first and key_node.tag != _YAML_CORE + "merge":
                    problems.append((key_line, _key_path(loc + (key,)),
                                     f"line {key_line}: duplicate key (first given on line {first[key]}): "
                                     "give each key once"))
                first.setdefault(key, key_line)
                stack.append((key_node, loc + (key,)))
                stack.append((value_node, loc + (key,)))
        elif isinstance(node, yaml.SequenceNode):
            stack.extend((item, loc + (i,)) for i, item in enumerate(node.value))
    return [(path, msg) for _, path, msg in sorted(problems)]


def robot_from_mapping(data: Any, source: str = "<mapping>") -> Robot:
    """Validate a robot description already parsed into Python objects.

    Raises
    ------
    ConfigError
        With one ``(key_path, message)`` per problem.
    """
    if not isinstance(data, Mapping):
        raise ConfigError(source, [("", f"expected a mapping of keys at the top level, got "
                                        f"{type(data).__name__}")])
    try:
        spec = _RobotSpec.model_validate(dict(data))
    except ValidationError as exc:
        raise ConfigError(source, [_describe(e) for e in exc.errors()]) from None
    return _build(spec, dict(data), source)


def _key_path(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


def _describe(err: Mapping[str, Any]) -> tuple[str, str]:
    loc = tuple(err["loc"])
    kind = err["type"]
    if kind == "missing":
        return _key_path(loc), "missing key"
    if kind == "extra_forbidden":
        return _key_path(loc), "unknown key"
    msg = err["msg"]
    if kind == "value_error":
        msg = msg.removeprefix("Value error, ")
    elif kind in ("greater_than", "greater_than_equal"):
        bound = err.get("ctx", {}).get("gt", err.get("ctx", {}).get("ge"))
        sign = ">" if kind == "greater_than" else ">="
        msg = f"must be {sign} {bound}, got {err['input']!r}"
    elif kind in ("model_type", "dict_type"):
        msg = f"expected a mapping of keys, got {type(err['input']).__name__}"
    elif kind == "list_type":
        msg = f"expected a list, got {type(err['input']).__name__}"
    elif kind == "string_type":
        msg = f"expected a string, got {err['input']!r}"
    elif kind == "literal_error":
        msg = f"expected one of {err.get('ctx', {}).get('expected')}, got {err['input']!r}"
    return _key_path(loc), msg


def _build(spec: _RobotSpec, raw: dict, source: str) -> Robot:
    problems: list[tuple[str, str]] = []
    anchors, attachments, overrides, names, where = _cable_lists(spec, problems)
    if problems:
        raise ConfigError(source, problems)

    m = len(anchors)
    dflt = spec.cable
    rho = np.array([o.linear_density or dflt.linear_density for o in overrides])
    ea = np.array([o.axial_stiffness or dflt.axial_stiffness or np.nan for o in overrides])
    t_min, t_max = _tension_limits(dflt.tension, overrides, where, problems)

    motion = spec.motion
    n = len(MOTIONS[motion])
    if m < n:
        problems.append((where, f"{m} cables for a {n}-DOF ({motion}) platform: at least {n} are needed"))
    anchors_a = np.array(anchors, dtype=float).reshape(m, 3)
    attach_a = np.array(attachments, dtype=float).reshape(m, 3)
    com = np.array(spec.platform.center_of_mass, dtype=float)
    problems.extend(_motion_problems(motion, where, anchors_a, attach_a, com, spec.workspace))
    disturbance_min, disturbance_max, required = _required(spec.required, motion, problems)

    region = _region(spec.workspace)
    if region is not None and not problems:
        centre = region.centroid
        gap = np.linalg.norm(anchors_a - (centre + attach_a), axis=1)
        for i in np.flatnonzero(gap <= tol.coincide):
            problems.append((_point_key(where, i, "attachment"),
                             f"coincides with its anchor when the platform is at the workspace centre "
                             f"{np.round(centre, 6).tolist()} m: the cable has no length there"))
    if problems:
        raise ConfigError(source, problems)

    return Robot(
        name=spec.name,
        motion=motion,
        gravity=float(spec.gravity),
        mass=float(spec.platform.mass),
        center_of_mass=com,
        payload_min=float(spec.platform.payload.min),
        payload_max=float(spec.platform.payload.max),
        anchors=anchors_a,
        attachments=attach_a,
        linear_density=rho,
        axial_stiffness=ea,
        tension_min=t_min,
        tension_max=t_max,
        cable_names=tuple(names),
        workspace=region,
        disturbance_min=disturbance_min,
        disturbance_max=disturbance_max,
        required_wrenches=required,
        description=spec.description,
        source=source,
        raw=raw,
        max_sag_ratio=float(dflt.max_sag_ratio),
    )


def _tension_limits(default: _TensionSpec, overrides: list[_CableSpec], where: str,
                    problems: list[tuple[str, str]]) -> tuple[np.ndarray, np.ndarray]:
    """[N] tension_min, tension_max (m,): each cable's override, else the default."""
    t_min, t_max = np.empty(len(overrides)), np.empty(len(overrides))
    for i, o in enumerate(overrides):
        own = o.tension
        lo = own.min if own is not None and own.min is not None else default.min
        hi = own.max if own is not None and own.max is not None else default.max
        key = f"{where}[{i}].tension" if own is not None else "cable.tension"
        if lo is None or hi is None:
            problems.append((f"{key}.{'min' if lo is None else 'max'}", "missing key"))
            continue
        if lo > hi:
            problems.append((key, f"min ({lo:g} N) is above max ({hi:g} N)"))
        t_min[i], t_max[i] = lo, hi
    problems[:] = list(dict.fromkeys(problems))  # a bad default is reported once, not per cable
    return t_min, t_max


def _motion_problems(motion: str, where: str, anchors: np.ndarray, attachments: np.ndarray, com: np.ndarray,
                     workspace: _WorkspaceSpec | None) -> list[tuple[str, str]]:
    """What a point-mass or planar platform forbids: off-origin attachments, points out of the plane."""
    problems: list[tuple[str, str]] = []
    if motion == "point":
        for i in np.flatnonzero(np.any(attachments != 0.0, axis=1)):
            problems.append((_point_key(where, i, "attachment"),
                             "a point-mass platform has every cable at its origin: use [0, 0, 0] or omit it"))
        if np.any(com != 0.0):
            problems.append(("platform.center_of_mass",
                             "a point-mass platform carries its mass at its origin: use [0, 0, 0] or omit it"))
    elif motion == "planar":
        out_of_plane = "a planar robot lies in the x-z plane: y must be 0"
        problems += [(_point_key(where, i, "anchor"), out_of_plane) for i in np.flatnonzero(anchors[:, 1] != 0.0)]
        problems += [(_point_key(where, i, "attachment"), out_of_plane)
                     for i in np.flatnonzero(attachments[:, 1] != 0.0)]
        if com[1] != 0.0:
            problems.append(("platform.center_of_mass", out_of_plane))
        problems += _planar_workspace_problems(workspace)
    return problems


def _planar_workspace_problems(ws: _WorkspaceSpec | None) -> list[tuple[str, str]]:
    if ws is None:
        return []
    if ws.cylinder is not None:
        return [("workspace.cylinder", "a planar robot moves in the x-z plane: give a flat box "
                                       "with min[1] = max[1] = 0 instead")]
    assert ws.box is not None
    if ws.box.min[1] != 0.0 or ws.box.max[1] != 0.0:
        return [("workspace.box", "a planar robot moves in the x-z plane: y must be 0 in min and max")]
    return []


_WRENCH_NAMES = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")


def _required(spec: _RequiredSpec | None, motion: str, problems: list[tuple[str, str]]):
    """Disturbance bounds (6,), (6,) and further required wrenches (k, 6) [N, N m].

    A component that the platform's motion does not keep (a moment on a
    point mass, Fy on a planar robot) must be zero: it could not be balanced,
    nor would it be checked.
    """
    lo, hi, extra = np.zeros(6), np.zeros(6), np.zeros((0, 6))
    if spec is None:
        return lo, hi, extra
    dropped = [k for k in range(6) if k not in MOTIONS[motion]]
    parts = (("force", slice(0, 3)), ("moment", slice(3, 6)))
    for part, rows in parts:
        rng = getattr(spec.disturbance, part) if spec.disturbance is not None else None
        if rng is None:
            continue
        lo[rows], hi[rows] = rng.min, rng.max
        for bound, values in (("min", lo), ("max", hi)):
            bad = [_WRENCH_NAMES[k] for k in dropped if rows.start <= k < rows.stop and values[k] != 0.0]
            if bad:
                problems.append((f"required.disturbance.{part}.{bound}", _dropped_message(motion, bad)))
    if spec.wrenches:
        extra = np.array(spec.wrenches, dtype=float)
        for i, w in enumerate(extra):
            bad = [_WRENCH_NAMES[k] for k in dropped if w[k] != 0.0]
            if bad:
                problems.append((f"required.wrenches[{i}]", _dropped_message(motion, bad)))
    return lo, hi, extra


def _dropped_message(motion: str, names: list[str]) -> str:
    kept = ", ".join(_WRENCH_NAMES[k] for k in MOTIONS[motion])
    kind = "point-mass" if motion == "point" else motion
    return f"a {kind} platform takes only {kept}: {', '.join(names)} must be 0"


def _point_key(where: str, i: int, what: str) -> str:
    if where == "cables":
        return f"cables[{i}].{what}"
    return f"{what}s[{i}]"


def _cable_lists(spec: _RobotSpec, problems: list[tuple[str, str]]):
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
    overrides = [_CableSpec(anchor=a) for a in anchors]
    names = [f"cable {i + 1}" for i in range(len(anchors))]
    return anchors, attachments, overrides, names, "anchors"


def _region(ws: _WorkspaceSpec | None) -> Workspace | None:
    if ws is None:
        return None
    if ws.cylinder is not None:
        c = ws.cylinder
        return CylinderRegion(np.array(c.center, dtype=float), float(c.radius), float(c.height))
    b = ws.box
    assert b is not None
    return BoxRegion(np.array(b.min, dtype=float), np.array(b.max, dtype=float))
