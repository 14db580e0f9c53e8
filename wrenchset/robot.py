"""The validated description of a cable robot, read from a YAML file.

A robot file (see ``docs/robot-files.md``) is checked against a schema before
anything is computed: a mistake is refused with one :class:`ConfigError` whose
lines name the file, the key path and what is wrong.  The validated
:class:`Robot` holds plain numpy arrays, cables on the leading axis, and is
what every computation in wrenchset takes.
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    model_validator,
)

from .exceptions import ConfigError, short_repr, shorten
from .robot_file import key_path, load_robot_data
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


# --------------------------------------------------------------------------- rules
# Each rule on a number is one function, used both by the file schema below (as a pydantic
# validator) and by the validation of a Robot's arrays (element by element), so that a value is
# refused with the same message wherever it comes from.
def _finite(v: Any) -> float:
    """``v`` as a float; ValueError unless it is a finite real number (not a bool, not complex)."""
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real):
        raise ValueError(f"expected a number, got {short_repr(v)}")
    try:
        x = float(v)
    except OverflowError:
        n = abs(int(math.trunc(v)))  # an int, or a Fraction or Decimal too large for float64
        digits = len(str(n)) if n.bit_length() < 10_000 else int(n.bit_length() * math.log10(2)) + 1
        kind = "an integer" if isinstance(v, numbers.Integral) else "a number"
        raise ValueError(f"expected a finite number, got {kind} of {digits} digits") from None
    if not math.isfinite(x):
        raise ValueError(f"expected a finite number, got {x}")
    return x


def _positive(v: Any) -> float:
    x = _finite(v)
    if not x > 0:
        raise ValueError(f"must be > 0, got {short_repr(v)}")
    return x


def _non_negative(v: Any) -> float:
    x = _finite(v)
    if not x >= 0:
        raise ValueError(f"must be >= 0, got {short_repr(v)}")
    return x


def _positive_or_unset(v: Any) -> float:
    """A positive number, or NaN for "not given" (the axial stiffness of a robot)."""
    if isinstance(v, float) and math.isnan(v):
        return v
    return _positive(v)


def _positive_or_infinite(v: Any) -> float:
    """A positive number, or +inf for "no limit" (the sag ratio of the bounds)."""
    if isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_)) and v == math.inf:
        return math.inf
    return _positive(v)


def _numbers(count: int):
    """A validator of a list of exactly ``count`` finite numbers."""

    def check(v: Any) -> Any:
        if not isinstance(v, (list, tuple)):
            raise ValueError(f"expected {count} numbers, got {short_repr(v)}")
        if len(v) != count:
            raise ValueError(f"expected {count} numbers, got {len(v)}")
        return [_finite(x) for x in v]

    return check


def _order_problem(lo: float, hi: float, unit: str) -> str | None:
    """The message of a ``min`` above its ``max`` (a payload [kg], a tension [N]), or None."""
    return f"min ({lo:g} {unit}) is above max ({hi:g} {unit})" if lo > hi else None


def _axes_problem(lo: Any, hi: Any) -> str | None:
    """The message of a 3-D range whose ``min`` is above its ``max`` along some axis, or None."""
    bad = [ax for ax, a, b in zip("xyz", lo, hi, strict=True) if a > b]
    return f"min is above max along {', '.join(bad)}" if bad else None


def _raise_if(source: str, problems: list[tuple[str, str]]) -> None:
    """Raise one ConfigError listing ``problems`` (at most :data:`MAX_PROBLEMS` of them), if any."""
    if not problems:
        return
    problems = list(dict.fromkeys(problems))
    if len(problems) > MAX_PROBLEMS:
        more = len(problems) - MAX_PROBLEMS
        problems = problems[:MAX_PROBLEMS] + [("", f"{more} more problem(s) not shown: fix these first")]
    raise ConfigError(source, problems)


#: Most problems one ConfigError lists.
MAX_PROBLEMS = 20


# --------------------------------------------------------------------------- schema
Number = Annotated[float, BeforeValidator(_finite)]
Vec3 = Annotated[list[float], BeforeValidator(_numbers(3))]
Vec6 = Annotated[list[float], BeforeValidator(_numbers(6))]
Positive = Annotated[float, BeforeValidator(_positive)]
NonNegative = Annotated[float, BeforeValidator(_non_negative)]
PositiveOrInfinite = Annotated[float, BeforeValidator(_positive_or_infinite)]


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
    max_sag_ratio: PositiveOrInfinite = DEFAULT_MAX_SAG_RATIO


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
    def _ordered(self) -> _PayloadSpec:
        problem = _order_problem(self.min, self.max, "kg")
        if problem:
            raise ValueError(problem)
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
    def _ordered(self) -> _RangeSpec:
        problem = _axes_problem(self.min, self.max)
        if problem:
            raise ValueError(problem)
        return self


class _WorkspaceSpec(_Strict):
    cylinder: _CylinderSpec | None = None
    box: _RangeSpec | None = None

    @model_validator(mode="after")
    def _one_region(self) -> _WorkspaceSpec:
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
    to ``center[2] + height`` [m], of radius ``radius`` [m].
    """

    center: np.ndarray
    radius: float
    height: float

    def __post_init__(self) -> None:
        problems: list[tuple[str, str]] = []
        _settle(self, {"center": _array(self.center, (3,), "center", _finite, problems),
                       "radius": _scalar(self.radius, "radius", _positive, problems),
                       "height": _scalar(self.height, "height", _non_negative, problems)}, "CylinderRegion", problems)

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

    def __post_init__(self) -> None:
        problems: list[tuple[str, str]] = []
        lo = _array(self.min, (3,), "min", _finite, problems)
        hi = _array(self.max, (3,), "max", _finite, problems)
        if not problems and (problem := _axes_problem(lo, hi)):
            problems.append(("", problem))
        _settle(self, {"min": lo, "max": hi}, "BoxRegion", problems)

    @property
    def centroid(self) -> np.ndarray:
        """[m] (3,) centre of the box."""
        return self.min / 2 + self.max / 2  # (min + max) / 2 without overflow near 1e308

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

    The constructor (and so :meth:`with_changes` and ``dataclasses.replace``)
    validates every attribute with the rules and messages of the robot file
    (``docs/robot-files.md``), naming the attribute instead of the key: arrays
    are converted to float and broadcast to their shape (``linear_density=0.5``
    gives every cable 0.5 kg/m), complex, non-finite and out-of-range values
    are refused with a :class:`ConfigError`.  Two rules differ from the file: a
    ``linear_density`` of 0 is accepted (a massless cable, as the comparisons
    with the massless model use), where a file needs > 0; and fewer cables
    than degrees of freedom are accepted (the solvers refuse such a robot).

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

    def __post_init__(self) -> None:
        problems: list[tuple[str, str]] = []
        values = _robot_fields(self, problems)
        if not problems:
            problems += _consistency_problems(values, _ROBOT_KEYS)
        _settle(self, values, "Robot", problems)

    def with_changes(self, **changes: Any) -> Robot:
        """A copy with some attributes replaced, validated as the constructor does.

        Meant for studies and tests (``robot.with_changes(linear_density=1e-9)``).
        Arrays are broadcast to the robot's shapes: (m,) or (m, 3) per cable,
        (3,), (6,), (k, 6) for ``required_wrenches``.

        Raises
        ------
        ConfigError
            An unknown attribute, or a value the robot cannot take (the same
            rules and messages as a robot file; the key is the attribute).
        """
        values = {k: getattr(self, k) for k in self.__dataclass_fields__}
        unknown = [(key_path((k,)), "unknown attribute: see wrenchset.Robot for its attributes")
                   for k in changes if k not in values]
        _raise_if("Robot.with_changes", unknown)
        values.update(changes)
        try:
            return Robot(**values)
        except ConfigError as exc:
            raise ConfigError("Robot.with_changes", exc.problems) from None

    def summary(self) -> str:
        """A few lines describing the robot, for people."""
        with np.errstate(over="ignore", invalid="ignore"):  # values near 1e308 are shown as inf
            return self._summary()

    def _summary(self) -> str:
        lo, hi = self.tension_min, self.tension_max
        lines = [
            f"robot {shorten(self.name, 80)}: {self.m} cables, {self.n} DOF ({self.motion})",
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


# --------------------------------------------------------------------------- validation of a Robot
_VECTOR_OK: dict[Callable[[Any], float], Callable[[np.ndarray], np.ndarray]] = {
    _finite: np.isfinite,
    _positive: lambda a: np.isfinite(a) & (a > 0),
    _non_negative: lambda a: np.isfinite(a) & (a >= 0),
    _positive_or_unset: lambda a: np.isnan(a) | (np.isfinite(a) & (a > 0)),
}


def _settle(obj: Any, values: dict[str, Any], source: str, problems: list[tuple[str, str]]) -> None:
    """Raise the ``problems`` found by a constructor, else store its converted ``values``."""
    _raise_if(source, problems)
    for name, value in values.items():
        object.__setattr__(obj, name, value)


def _scalar(value: Any, key: str, rule, problems: list[tuple[str, str]]) -> float:
    try:
        return rule(value)
    except ValueError as exc:
        problems.append((key, str(exc)))
        return math.nan


def _float_array(value: Any, key: str, problems: list[tuple[str, str]]) -> np.ndarray | None:
    """``value`` as a float array, or None (and a problem) unless it holds real numbers."""
    try:
        a = np.asarray(value)
        if a.dtype.kind in "iuf":
            return a.astype(float)
        if a.dtype.kind == "c":
            problems.append((key, f"expected real numbers, got complex ones: {short_repr(value)}"))
            return None
        if a.dtype.kind == "O" and all(isinstance(x, numbers.Real) and not isinstance(x, (bool, np.bool_))
                                       for x in a.flat):
            return a.astype(float)  # Python ints too large for int64, fractions...
    except (TypeError, ValueError, OverflowError):
        pass
    problems.append((key, f"expected numbers, got {short_repr(value)}"))
    return None


def _shape_text(shape: tuple[int, ...]) -> str:
    return "(" + ", ".join(map(str, shape)) + ("," if len(shape) == 1 else "") + ")"


def _array(value: Any, shape: tuple[int, ...], key: str, rule, problems: list[tuple[str, str]]) -> np.ndarray:
    """``value`` as a float array broadcast to ``shape``, each element checked by ``rule`` (one of
    the number rules above: the problem of an element is the message the rule gives it).
    """
    a = _float_array(value, key, problems)
    if a is None:
        return np.full(shape, np.nan)
    try:
        a = np.broadcast_to(a, shape).copy()
    except ValueError:
        problems.append((key, f"expected shape {_shape_text(shape)}, got {_shape_text(a.shape)}"))
        return np.full(shape, np.nan)
    bad = ~_VECTOR_OK[rule](a)
    if np.any(bad):
        for idx in np.argwhere(bad)[:MAX_PROBLEMS]:
            where = key + (f"[{idx[0]}]" if a.ndim else "")
            try:
                rule(float(a[tuple(idx)]))
            except ValueError as exc:
                problems.append((where, str(exc)))
    return a


def _text(value: Any, key: str, problems: list[tuple[str, str]], optional: bool = False) -> Any:
    if not isinstance(value, str) and not (optional and value is None):
        problems.append((key, f"expected a string, got {short_repr(value)}"))
    return value


def _motion_message(value: Any) -> str:
    return f"expected one of 'spatial', 'point' or 'planar', got {short_repr(value)}"


def _robot_fields(r: Robot, problems: list[tuple[str, str]]) -> dict[str, Any]:
    """The attributes of ``r`` converted (floats, float arrays of the robot's shapes) and checked one by one."""
    v: dict[str, Any] = {"name": _text(r.name, "name", problems)}
    if not (isinstance(r.motion, str) and r.motion in MOTIONS):
        problems.append(("motion", _motion_message(r.motion)))
    v["gravity"] = _scalar(r.gravity, "gravity", _positive, problems)
    v["mass"] = _scalar(r.mass, "mass", _positive, problems)
    v["payload_min"] = _scalar(r.payload_min, "payload_min", _non_negative, problems)
    v["payload_max"] = _scalar(r.payload_max, "payload_max", _non_negative, problems)
    v["max_sag_ratio"] = _scalar(r.max_sag_ratio, "max_sag_ratio", _positive_or_infinite, problems)
    v["center_of_mass"] = _array(r.center_of_mass, (3,), "center_of_mass", _finite, problems)
    anchors = _float_array(r.anchors, "anchors", problems)
    if anchors is not None and (anchors.ndim != 2 or anchors.shape[1] != 3):
        problems.append(("anchors", f"expected an (m, 3) array, one point per cable, got shape "
                                    f"{_shape_text(anchors.shape)}"))
        anchors = None
    if anchors is None:
        return v
    m = len(anchors)
    v["anchors"] = _array(anchors, (m, 3), "anchors", _finite, problems)
    v["attachments"] = _array(r.attachments, (m, 3), "attachments", _finite, problems)
    v["linear_density"] = _array(r.linear_density, (m,), "linear_density", _non_negative, problems)
    v["axial_stiffness"] = _array(r.axial_stiffness, (m,), "axial_stiffness", _positive_or_unset, problems)
    v["tension_min"] = _array(r.tension_min, (m,), "tension_min", _non_negative, problems)
    v["tension_max"] = _array(r.tension_max, (m,), "tension_max", _positive, problems)
    names = r.cable_names
    if isinstance(names, (list, tuple)) and len(names) == m and all(isinstance(c, str) for c in names):
        v["cable_names"] = tuple(names)
    else:
        problems.append(("cable_names", f"expected {m} strings, one per cable, got {short_repr(names)}"))
    if r.workspace is not None and not isinstance(r.workspace, (CylinderRegion, BoxRegion)):
        problems.append(("workspace", f"expected a CylinderRegion, a BoxRegion or None, got {short_repr(r.workspace)}"))
    v["disturbance_min"] = _array(r.disturbance_min, (6,), "disturbance_min", _finite, problems)
    v["disturbance_max"] = _array(r.disturbance_max, (6,), "disturbance_max", _finite, problems)
    wrenches = _float_array(r.required_wrenches, "required_wrenches", problems)
    if wrenches is not None:
        if wrenches.size == 0:
            wrenches = np.zeros((0, 6))
        elif wrenches.ndim == 1:
            wrenches = wrenches[None, :]
        if wrenches.ndim != 2 or wrenches.shape[1] != 6:
            problems.append(("required_wrenches", f"expected a (k, 6) array of wrenches [Fx, Fy, Fz, Mx, My, Mz], "
                                                  f"got shape {_shape_text(wrenches.shape)}"))
        else:
            v["required_wrenches"] = _array(wrenches, wrenches.shape, "required_wrenches", _finite, problems)
    _text(r.description, "description", problems, optional=True)
    _text(r.source, "source", problems)
    if not isinstance(r.raw, Mapping):
        problems.append(("raw", f"expected a mapping, got {type(r.raw).__name__}"))
    v["motion"], v["workspace"] = r.motion, r.workspace
    return v


class _RobotKeys:
    """The key paths that the checks of a whole robot name: the attributes of :class:`Robot`.
    :class:`_FileKeys` names a robot file's keys instead.
    """

    cables = "anchors"
    payload = "payload_min"
    center_of_mass = "center_of_mass"
    #: A robot file needs at least n cables; a Robot built in code may have fewer (the solvers
    #: refuse it), so that code can study an under-constrained robot.
    needs_n_cables = False

    def point(self, what: str, i: int) -> str:
        return f"{what}s[{i}]"

    def tension(self, i: int) -> str:
        return f"tension_min[{i}]"

    def workspace(self, region: Workspace) -> str:
        return "workspace"

    def disturbance(self, part: str, bound: str | None) -> str:
        return f"disturbance_{bound or 'min'}"

    def wrench(self, i: int) -> str:
        return f"required_wrenches[{i}]"


_ROBOT_KEYS = _RobotKeys()


class _FileKeys(_RobotKeys):
    payload = "platform.payload"
    center_of_mass = "platform.center_of_mass"
    needs_n_cables = True

    def __init__(self, where: str, overrides: list[_CableSpec]):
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


def _consistency_problems(v: Mapping[str, Any], keys: _RobotKeys) -> list[tuple[str, str]]:
    """What the values of a robot, each valid alone, forbid together: a min above its max, fewer
    cables than DOF (in a file), what the motion forbids, a cable of no length at the workspace centre.

    Both a robot file and the :class:`Robot` constructor are checked here; ``keys`` names the
    key paths (the file's, or the attributes).
    """
    problems: list[tuple[str, str]] = []
    motion, anchors, attachments = v["motion"], v["anchors"], v["attachments"]
    if problem := _order_problem(v["payload_min"], v["payload_max"], "kg"):
        problems.append((keys.payload, problem))
    for i, (lo, hi) in enumerate(zip(v["tension_min"], v["tension_max"], strict=True)):
        if problem := _order_problem(lo, hi, "N"):
            problems.append((keys.tension(i), problem))
    m, n = len(anchors), len(MOTIONS[motion])
    if m < n and keys.needs_n_cables:
        problems.append((keys.cables, f"{m} cables for a {n}-DOF ({motion}) platform: at least {n} are needed"))
    problems += _motion_problems(motion, keys, anchors, attachments, v["center_of_mass"], v["workspace"])
    problems += _required_problems(motion, keys, v["disturbance_min"], v["disturbance_max"], v["required_wrenches"])
    region = v["workspace"]
    if region is not None and not problems:
        centre = region.centroid
        with np.errstate(over="ignore", invalid="ignore"):  # points near 1e308 m: an infinite gap is no coincidence
            gap = np.linalg.norm(anchors - (centre + attachments), axis=1)
        for i in np.flatnonzero(gap <= tol.coincide).tolist():
            problems.append((keys.point("attachment", i),
                             f"coincides with its anchor when the platform is at the workspace centre "
                             f"{np.round(centre, 6).tolist()} m: the cable has no length there"))
    return list(dict.fromkeys(problems))  # a bad default is reported once, not per cable


def _motion_problems(motion: str, keys: _RobotKeys, anchors: np.ndarray, attachments: np.ndarray,
                     com: np.ndarray, region: Workspace | None) -> list[tuple[str, str]]:
    """What a point-mass or planar platform forbids: off-origin attachments, points out of the plane."""
    problems: list[tuple[str, str]] = []
    if motion == "point":
        for i in np.flatnonzero(np.any(attachments != 0.0, axis=1)).tolist():
            problems.append((keys.point("attachment", i),
                             "a point-mass platform has every cable at its origin: use [0, 0, 0] or omit it"))
        if np.any(com != 0.0):
            problems.append((keys.center_of_mass,
                             "a point-mass platform carries its mass at its origin: use [0, 0, 0] or omit it"))
    elif motion == "planar":
        out_of_plane = "a planar robot lies in the x-z plane: y must be 0"
        problems += [(keys.point("anchor", i), out_of_plane) for i in np.flatnonzero(anchors[:, 1] != 0.0).tolist()]
        problems += [(keys.point("attachment", i), out_of_plane)
                     for i in np.flatnonzero(attachments[:, 1] != 0.0).tolist()]
        if com[1] != 0.0:
            problems.append((keys.center_of_mass, out_of_plane))
        if isinstance(region, CylinderRegion):
            problems.append((keys.workspace(region), "a planar robot moves in the x-z plane: give a flat box "
                                                     "with min[1] = max[1] = 0 instead"))
        elif isinstance(region, BoxRegion) and (region.min[1] != 0.0 or region.max[1] != 0.0):
            problems.append((keys.workspace(region), "a planar robot moves in the x-z plane: y must be 0 in "
                                                     "min and max"))
    return problems


_WRENCH_NAMES = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")


def _required_problems(motion: str, keys: _RobotKeys, lo: np.ndarray, hi: np.ndarray,
                       wrenches: np.ndarray) -> list[tuple[str, str]]:
    """A disturbance range with its min above its max, and any component of the required set that
    the platform's motion does not keep (a moment on a point mass, Fy on a planar robot): such a
    component must be zero, as it could not be balanced, nor would it be checked.
    """
    problems: list[tuple[str, str]] = []
    dropped = [k for k in range(6) if k not in MOTIONS[motion]]
    for part, rows in (("force", slice(0, 3)), ("moment", slice(3, 6))):
        if problem := _axes_problem(lo[rows], hi[rows]):
            problems.append((keys.disturbance(part, None), problem))
        for bound, values in (("min", lo), ("max", hi)):
            bad = [_WRENCH_NAMES[k] for k in dropped if rows.start <= k < rows.stop and values[k] != 0.0]
            if bad:
                problems.append((keys.disturbance(part, bound), _dropped_message(motion, bad)))
    for i, w in enumerate(wrenches):
        bad = [_WRENCH_NAMES[k] for k in dropped if w[k] != 0.0]
        if bad:
            problems.append((keys.wrench(i), _dropped_message(motion, bad)))
    return problems


def _dropped_message(motion: str, names: list[str]) -> str:
    kept = ", ".join(_WRENCH_NAMES[k] for k in MOTIONS[motion])
    kind = "point-mass" if motion == "point" else motion
    return f"a {kind} platform takes only {kept}: {', '.join(names)} must be 0"


def _point_key(where: str, i: int, what: str) -> str:
    if where == "cables":
        return f"cables[{i}].{what}"
    return f"{what}s[{i}]"


# --------------------------------------------------------------------------- loading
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
        path.  See :mod:`wrenchset.robot_file` for the limits.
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
    try:
        spec = _RobotSpec.model_validate(dict(data))
    except ValidationError as exc:
        _raise_if(source, [_describe(e) for e in exc.errors()])
    except RecursionError:  # a structure that holds itself, given as Python objects
        raise ConfigError(source, [("", "the mapping holds itself (a recursive structure)")]) from None
    return _build(spec, dict(data), source)


def _describe(err: Mapping[str, Any]) -> tuple[str, str]:
    loc = tuple(err["loc"])
    kind = err["type"]
    if kind == "missing":
        return key_path(loc), "missing key"
    if kind == "extra_forbidden":
        return key_path(loc), "unknown key"
    msg = shorten(err["msg"], 120)
    if kind == "value_error":
        msg = msg.removeprefix("Value error, ")
    elif kind in ("model_type", "dict_type"):
        msg = f"expected a mapping of keys, got {type(err['input']).__name__}"
    elif kind == "list_type":
        msg = f"expected a list, got {type(err['input']).__name__}"
    elif kind == "string_type":
        msg = f"expected a string, got {short_repr(err['input'])}"
    elif kind == "literal_error":
        msg = _motion_message(err["input"])
    return key_path(loc), msg


def _build(spec: _RobotSpec, raw: dict, source: str) -> Robot:
    problems: list[tuple[str, str]] = []
    anchors, attachments, overrides, names, where = _cable_lists(spec, problems)
    _raise_if(source, problems)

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
    problems += _consistency_problems(values, _FileKeys(where, overrides))
    _raise_if(source, problems)
    return Robot(**values, description=spec.description, source=source, raw=raw)


def _tension_limits(default: _TensionSpec, overrides: list[_CableSpec], where: str,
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
    problems[:] = list(dict.fromkeys(problems))  # a bad default is reported once, not per cable
    return t_min, t_max


def _required(spec: _RequiredSpec | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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
