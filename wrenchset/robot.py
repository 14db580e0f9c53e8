"""The validated description of a cable robot.

:class:`Robot` holds plain numpy arrays, cables on the leading axis, and is
what every computation in wrenchset takes.  Its constructor validates every
attribute with the rules and messages of the robot file
(``docs/robot-files.md``): a mistake is refused with one :class:`ConfigError`
whose lines name the attribute and what is wrong.  A robot file is read into
a :class:`Robot` by :func:`load_robot` (:mod:`wrenchset.exchange.robot_reader`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ._validate import (
    axes_problem,
    checked_array,
    checked_scalar,
    checked_text,
    finite,
    float_array,
    key_path,
    non_negative,
    order_problem,
    positive,
    positive_or_infinite,
    positive_or_unset,
    raise_problems,
    settle,
    shape_text,
)
from .exceptions import ConfigError, short_repr, shorten
from .regions import BoxRegion, CylinderRegion, Workspace
from .tolerances import tol

if TYPE_CHECKING:
    from .exchange.robot_reader import load_robot, robot_from_mapping

__all__ = [
    "Robot",
    "Workspace",
    "CylinderRegion",
    "BoxRegion",
    "load_robot",
    "robot_from_mapping",
    "MOTIONS",
    "WRENCH_NAMES",
]

#: The names of the components of a 6-D wrench ``[F; M]``: force [N] and moment [N m] about O_B.
WRENCH_NAMES: tuple[str, ...] = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")

#: Degrees of freedom of each kind of platform motion, and the rows of the
#: 6-D wrench ``[Fx, Fy, Fz, Mx, My, Mz]`` that they keep.
MOTIONS: dict[str, tuple[int, ...]] = {
    "spatial": (0, 1, 2, 3, 4, 5),
    "point": (0, 1, 2),
    "planar": (0, 2, 4),  # x-z plane: Fx, Fz and the moment about y
}

#: The default ``cable.max_sag_ratio``: a mid-span sag at most as deep as the chord is long
#: (a validity ratio, Eq 13, of 1/8 for a level chord; see wrenchset.bounds).
DEFAULT_MAX_SAG_RATIO = 1.0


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
            problems += consistency_problems(values, _ROBOT_KEYS)
        settle(self, values, "Robot", problems)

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
        raise_problems("Robot.with_changes", unknown)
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
def motion_message(value: Any) -> str:
    """The message of a ``motion`` that is none of :data:`MOTIONS`."""
    return f"expected one of 'spatial', 'point' or 'planar', got {short_repr(value)}"


def _robot_fields(r: Robot, problems: list[tuple[str, str]]) -> dict[str, Any]:
    """The attributes of ``r`` converted (floats, float arrays of the robot's shapes) and checked one by one."""
    v: dict[str, Any] = {"name": checked_text(r.name, "name", problems)}
    if not (isinstance(r.motion, str) and r.motion in MOTIONS):
        problems.append(("motion", motion_message(r.motion)))
    v["gravity"] = checked_scalar(r.gravity, "gravity", positive, problems)
    v["mass"] = checked_scalar(r.mass, "mass", positive, problems)
    v["payload_min"] = checked_scalar(r.payload_min, "payload_min", non_negative, problems)
    v["payload_max"] = checked_scalar(r.payload_max, "payload_max", non_negative, problems)
    v["max_sag_ratio"] = checked_scalar(r.max_sag_ratio, "max_sag_ratio", positive_or_infinite, problems)
    v["center_of_mass"] = checked_array(r.center_of_mass, (3,), "center_of_mass", finite, problems)
    anchors = float_array(r.anchors, "anchors", problems)
    if anchors is not None and (anchors.ndim != 2 or anchors.shape[1] != 3):
        problems.append(("anchors", f"expected an (m, 3) array, one point per cable, got shape "
                                    f"{shape_text(anchors.shape)}"))
        anchors = None
    if anchors is None:
        return v
    m = len(anchors)
    v["anchors"] = checked_array(anchors, (m, 3), "anchors", finite, problems)
    v["attachments"] = checked_array(r.attachments, (m, 3), "attachments", finite, problems)
    v["linear_density"] = checked_array(r.linear_density, (m,), "linear_density", non_negative, problems)
    v["axial_stiffness"] = checked_array(r.axial_stiffness, (m,), "axial_stiffness", positive_or_unset, problems)
    v["tension_min"] = checked_array(r.tension_min, (m,), "tension_min", non_negative, problems)
    v["tension_max"] = checked_array(r.tension_max, (m,), "tension_max", positive, problems)
    names = r.cable_names
    if isinstance(names, (list, tuple)) and len(names) == m and all(isinstance(c, str) for c in names):
        v["cable_names"] = tuple(names)
    else:
        problems.append(("cable_names", f"expected {m} strings, one per cable, got {short_repr(names)}"))
    if r.workspace is not None and not isinstance(r.workspace, (CylinderRegion, BoxRegion)):
        problems.append(("workspace", f"expected a CylinderRegion, a BoxRegion or None, got {short_repr(r.workspace)}"))
    v["disturbance_min"] = checked_array(r.disturbance_min, (6,), "disturbance_min", finite, problems)
    v["disturbance_max"] = checked_array(r.disturbance_max, (6,), "disturbance_max", finite, problems)
    wrenches = float_array(r.required_wrenches, "required_wrenches", problems)
    if wrenches is not None:
        if wrenches.size == 0:
            wrenches = np.zeros((0, 6))
        elif wrenches.ndim == 1:
            wrenches = wrenches[None, :]
        if wrenches.ndim != 2 or wrenches.shape[1] != 6:
            problems.append(("required_wrenches", f"expected a (k, 6) array of wrenches [Fx, Fy, Fz, Mx, My, Mz], "
                                                  f"got shape {shape_text(wrenches.shape)}"))
        else:
            v["required_wrenches"] = checked_array(wrenches, wrenches.shape, "required_wrenches", finite, problems)
    checked_text(r.description, "description", problems, optional=True)
    checked_text(r.source, "source", problems)
    if not isinstance(r.raw, Mapping):
        problems.append(("raw", f"expected a mapping, got {type(r.raw).__name__}"))
    v["motion"], v["workspace"] = r.motion, r.workspace
    return v


class RobotKeys:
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


_ROBOT_KEYS = RobotKeys()


def consistency_problems(v: Mapping[str, Any], keys: RobotKeys) -> list[tuple[str, str]]:
    """What the values of a robot, each valid alone, forbid together: a min above its max, fewer
    cables than DOF (in a file), what the motion forbids, a cable of no length at the workspace centre.

    Both a robot file and the :class:`Robot` constructor are checked here; ``keys`` names the
    key paths (the file's, or the attributes).
    """
    problems: list[tuple[str, str]] = []
    motion, anchors, attachments = v["motion"], v["anchors"], v["attachments"]
    if problem := order_problem(v["payload_min"], v["payload_max"], "kg"):
        problems.append((keys.payload, problem))
    for i, (lo, hi) in enumerate(zip(v["tension_min"], v["tension_max"], strict=True)):
        if problem := order_problem(lo, hi, "N"):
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
    return problems


def _motion_problems(motion: str, keys: RobotKeys, anchors: np.ndarray, attachments: np.ndarray,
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


def _required_problems(motion: str, keys: RobotKeys, lo: np.ndarray, hi: np.ndarray,
                       wrenches: np.ndarray) -> list[tuple[str, str]]:
    """A disturbance range with its min above its max, and any component of the required set that
    the platform's motion does not keep (a moment on a point mass, Fy on a planar robot): such a
    component must be zero, as it could not be balanced, nor would it be checked.
    """
    problems: list[tuple[str, str]] = []
    dropped = [k for k in range(6) if k not in MOTIONS[motion]]
    for part, rows in (("force", slice(0, 3)), ("moment", slice(3, 6))):
        if problem := axes_problem(lo[rows], hi[rows]):
            problems.append((keys.disturbance(part, None), problem))
        for bound, values in (("min", lo), ("max", hi)):
            bad = [WRENCH_NAMES[k] for k in dropped if rows.start <= k < rows.stop and values[k] != 0.0]
            if bad:
                problems.append((keys.disturbance(part, bound), _dropped_message(motion, bad)))
    for i, w in enumerate(wrenches):
        bad = [WRENCH_NAMES[k] for k in dropped if w[k] != 0.0]
        if bad:
            problems.append((keys.wrench(i), _dropped_message(motion, bad)))
    return problems


def _dropped_message(motion: str, names: list[str]) -> str:
    kept = ", ".join(WRENCH_NAMES[k] for k in MOTIONS[motion])
    kind = "point-mass" if motion == "point" else motion
    return f"a {kind} platform takes only {kept}: {', '.join(names)} must be 0"


# --------------------------------------------------------------------------- reading robot files
#: The readers of robot files, where they live (:mod:`wrenchset.exchange.robot_reader` imports this module).
_READERS = {"load_robot", "robot_from_mapping"}


def __getattr__(name: str) -> Any:
    if name in _READERS:
        from .exchange import robot_reader

        return getattr(robot_reader, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
