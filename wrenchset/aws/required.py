"""Required wrench sets: the wrenches a pose must be able to balance.

A required wrench set is stored as

    R = r0 + Z(G) + conv(V) + {[f; (Q p) x f] : f in f0 + Z(G_f)},

a zonotope ``r0 + Z(G)`` (``Z(G) = {G u : |u_i| <= 1}``), plus the convex
hull of a list of wrenches V, plus forces of a zonotope ``f0 + Z(G_f)``
applied at a point p fixed in the platform frame (so that their moment about
O_B turns with the platform, rotation Q).  All wrenches are
``[Fx, Fy, Fz, Mx, My, Mz]`` [N, N m] at O_B in the fixed frame.  Its support
function, ``h_R(nu) = max_{w in R} nu . w``, is what the capacity margin
needs.

Vectors may be given with 6 components or with the robot's n (its
:attr:`~wrenchset.robot.Robot.wrench_rows`, e.g. ``[Fx, Fz, My]`` for a
planar robot); they are reduced to the robot's rows when used.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..exceptions import EmptySetError, WrenchError, short_repr
from ..poses import rotation_matrices
from ..robot import Robot

__all__ = ["RequiredWrenchSet", "required_wrench_set", "as_required", "worst_required_wrench"]


def _array(value, name: str, ndim: int) -> np.ndarray:
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise WrenchError(f"{name}: expected numbers, got {short_repr(value)}") from None
    if a.ndim != ndim:
        shape = "(k,)" if ndim == 1 else "(k, 6) or (k, n)"
        raise WrenchError(f"{name}: expected shape {shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise WrenchError(f"{name}: non-finite value in {short_repr(a.tolist())}")
    return a


@dataclass(frozen=True, eq=False)
class RequiredWrenchSet:
    """A set of wrenches at O_B that must be available, with its support function.

    Build one with :meth:`point`, :meth:`box`, :meth:`from_vertices` or
    :func:`required_wrench_set` (the robot's default), and combine with ``+``
    (the Minkowski sum: every wrench of one added to every wrench of the
    other).

    Attributes
    ----------
    centre : ndarray (c,)
        [N, N m] r0; c = 6, or the robot's n.
    generators : ndarray (c, k)
        [N, N m] half-generators of the zonotope part.
    vertices : ndarray (v, c)
        [N, N m] V, whose convex hull is added (none: nothing added).
    force_centre : ndarray (3,)
        [N] f0 of the forces applied at ``force_point``.
    force_generators : ndarray (3, j)
        [N] their half-generators.
    force_point : ndarray (3,)
        [m] the platform-frame point they are applied at.
    label : str
        What the set is, for people.
    """

    centre: np.ndarray
    generators: np.ndarray
    vertices: np.ndarray
    force_centre: np.ndarray = field(default_factory=lambda: np.zeros(3))
    force_generators: np.ndarray = field(default_factory=lambda: np.zeros((3, 0)))
    force_point: np.ndarray = field(default_factory=lambda: np.zeros(3))
    label: str = ""

    # ----------------------------------------------------------------- constructors
    @classmethod
    def point(cls, wrench) -> RequiredWrenchSet:
        """One wrench (6,) or (n,) [N, N m]."""
        w = _array(wrench, "required wrench", 1)
        return cls(w, np.zeros((len(w), 0)), np.zeros((0, len(w))), label="one wrench")

    @classmethod
    def box(cls, lower, upper) -> RequiredWrenchSet:
        """The axis-aligned box ``lower <= w <= upper`` (6,) or (n,) [N, N m]."""
        lo = _array(lower, "box lower corner", 1)
        hi = _array(upper, "box upper corner", 1)
        if lo.shape != hi.shape:
            raise WrenchError(f"box: lower corner has shape {lo.shape} but upper corner {hi.shape}")
        if np.any(lo > hi):
            bad = np.flatnonzero(lo > hi).tolist()
            raise WrenchError(f"box: lower corner above upper corner in component(s) {bad}: swap them")
        half = 0.5 * (hi - lo)
        keep = half > 0
        return cls(0.5 * (lo + hi), np.diag(half)[:, keep], np.zeros((0, len(lo))), label="box")

    @classmethod
    def from_vertices(cls, vertices) -> RequiredWrenchSet:
        """The convex hull of wrenches (k, 6) or (k, n) [N, N m]."""
        V = _array(vertices, "required vertices", 2)
        if len(V) == 0:
            raise WrenchError("required vertices: give at least one wrench")
        return cls(np.zeros(V.shape[1]), np.zeros((V.shape[1], 0)), V, label=f"hull of {len(V)} wrenches")

    def __add__(self, other: RequiredWrenchSet) -> RequiredWrenchSet:
        if not isinstance(other, RequiredWrenchSet):
            return NotImplemented
        if self.width != other.width:
            raise WrenchError(f"cannot add wrench sets of {self.width} and {other.width} components: "
                                 "give both with 6 components")
        if self.force_generators.shape[1] and other.force_generators.shape[1] and \
                not np.array_equal(self.force_point, other.force_point):
            raise WrenchError("cannot add two sets of forces applied at different platform points")
        mine, theirs = self.vertices, other.vertices
        if len(mine) and len(theirs):
            V = (mine[:, None, :] + theirs[None, :, :]).reshape(-1, self.width)
        else:
            V = mine if len(mine) else theirs
        point = self.force_point if self.force_generators.shape[1] or np.any(self.force_centre) else other.force_point
        return RequiredWrenchSet(self.centre + other.centre, np.hstack([self.generators, other.generators]), V,
                                 self.force_centre + other.force_centre,
                                 np.hstack([self.force_generators, other.force_generators]), point,
                                 " + ".join(x for x in (self.label, other.label) if x))

    # ----------------------------------------------------------------- use
    @property
    def width(self) -> int:
        """Number of wrench components of the stored vectors (6 or n)."""
        return self.centre.shape[0]

    def reduced(self, robot: Robot) -> RequiredWrenchSet:
        """The same set with the robot's n components (forces kept 3-D).

        Raises
        ------
        WrenchError
            The vectors have neither 6 nor n components.
        """
        if self.width == robot.n:
            return self
        if self.width != 6:
            raise WrenchError(f"required wrench set: {self.width} components for a robot of "
                                 f"{robot.n} DOF: give 6 components [Fx, Fy, Fz, Mx, My, Mz] or {robot.n}")
        rows = list(robot.wrench_rows)
        return RequiredWrenchSet(self.centre[rows], self.generators[rows], self.vertices[:, rows],
                                 self.force_centre, self.force_generators, self.force_point, self.label)

    def at(self, robot: Robot, rpy=None) -> RequiredWrenchSet:
        """The set at one platform orientation ``rpy`` (3,) [rad], with n
        components and the applied forces folded into the wrench parts.
        """
        R = self.reduced(robot)
        Q = rotation_matrices(np.zeros(3) if rpy is None else np.asarray(rpy, dtype=float))[0]
        arm = Q @ R.force_point
        rows = list(robot.wrench_rows)

        def wrench(f: np.ndarray) -> np.ndarray:
            return np.concatenate([f, np.cross(arm, f, axisb=0, axisc=0)], axis=0)[rows]

        centre = R.centre + wrench(R.force_centre)
        gens = np.hstack([R.generators, wrench(R.force_generators)]) if R.force_generators.shape[1] else R.generators
        return RequiredWrenchSet(centre, gens, R.vertices, label=R.label)

    def support(self, directions) -> np.ndarray:
        """``h_R(d) = max_{w in R} d . w`` for each row of ``directions`` (K, c)
        of a set without applied forces (see :meth:`at`).
        """
        if self.force_generators.shape[1] or np.any(self.force_centre):
            raise WrenchError("this required set has forces applied at a platform point: "
                                 "take it at an orientation first (set.at(robot, rpy))")
        D = np.atleast_2d(np.asarray(directions, dtype=float))
        h = D @ self.centre + np.abs(D @ self.generators).sum(axis=1)
        if len(self.vertices):
            h = h + (D @ self.vertices.T).max(axis=1)
        return h

    def corners(self) -> np.ndarray:
        """Every ``r0 + G sigma + v`` (sigma in {-1, 1}^k, v in V): a finite set
        whose convex hull is R (of a set without applied forces).
        """
        k = self.generators.shape[1]
        signs = np.array(np.meshgrid(*[[-1.0, 1.0]] * k, indexing="ij")).reshape(k, -1).T if k else np.zeros((1, 0))
        pts = self.centre + signs @ self.generators.T
        if len(self.vertices):
            pts = (pts[:, None, :] + self.vertices[None, :, :]).reshape(-1, self.width)
        return pts


def as_required(robot: Robot, required) -> RequiredWrenchSet:
    """A :class:`RequiredWrenchSet` with the robot's n components from ``None``
    (the robot's default), a set, or one wrench (6,) / (n,).
    """
    if required is None:
        required = required_wrench_set(robot)
    elif not isinstance(required, RequiredWrenchSet):
        required = RequiredWrenchSet.point(required)
    return required.reduced(robot)


def required_wrench_set(robot: Robot, payload=None, *, disturbance: bool = True,
                        wrenches: bool = True) -> RequiredWrenchSet:
    """The wrenches a robot must balance by default.

    Parameters
    ----------
    robot
    payload : float or (float, float), optional
        [kg] one payload or a range; default the robot's payload range
        ``[payload_min, payload_max]``.
    disturbance
        Add the box ``[disturbance_min, disturbance_max]`` of the robot file
        (``required.disturbance``).
    wrenches
        Add the robot file's ``required.wrenches``.

    Returns
    -------
    RequiredWrenchSet
        ``G + B + conv({0} + W)``: G the gravity of platform and payload,
        ``[0, 0, -(M + m_p) g]`` at the centre of mass, for every payload
        m_p of the range (a segment of forces; with a centre-of-mass offset
        its moment about O_B, ``(Q c) x F``, varies with the payload and the
        orientation); B the disturbance box; W the further required wrenches,
        each of which may act or not (hence the 0).

    Raises
    ------
    WrenchError
        A payload range whose minimum is above its maximum, or a negative
        payload.
    """
    lo, hi = (robot.payload_min, robot.payload_max) if payload is None else _payload_range(payload)
    g = robot.gravity
    z = np.array([0.0, 0.0, 1.0])
    gravity = RequiredWrenchSet(np.zeros(6), np.zeros((6, 0)), np.zeros((0, 6)),
                                force_centre=-(robot.mass + 0.5 * (lo + hi)) * g * z,
                                force_generators=(0.5 * (hi - lo) * g * z)[:, None] if hi > lo else np.zeros((3, 0)),
                                force_point=np.asarray(robot.center_of_mass, dtype=float).copy(),
                                label=f"gravity of {robot.mass:g} kg + payload {lo:g}-{hi:g} kg")
    out = gravity
    if disturbance and (np.any(robot.disturbance_min) or np.any(robot.disturbance_max)):
        box = RequiredWrenchSet.box(robot.disturbance_min, robot.disturbance_max)
        out = out + RequiredWrenchSet(box.centre, box.generators, box.vertices, label="disturbance box")
    if wrenches and len(robot.required_wrenches):
        V = np.vstack([np.zeros((1, 6)), robot.required_wrenches])
        out = out + RequiredWrenchSet(np.zeros(6), np.zeros((6, 0)), V,
                                      label=f"{len(robot.required_wrenches)} required wrench(es)")
    return out


def _payload_range(payload) -> tuple[float, float]:
    try:
        p = np.atleast_1d(np.asarray(payload, dtype=float))
    except (TypeError, ValueError):
        p = np.full(0, np.nan)
    if p.shape not in ((1,), (2,)) or not np.all(np.isfinite(p)):
        raise WrenchError(f"payload: expected a number or (min, max) [kg], got {short_repr(payload)}")
    lo, hi = float(p[0]), float(p[-1])
    if lo < 0 or lo > hi:
        raise WrenchError(f"payload: expected 0 <= min <= max [kg], got {lo:g}..{hi:g}")
    return lo, hi


def worst_required_wrench(aws, required=None) -> tuple[float, np.ndarray]:
    """The capacity margin of a required set and the required wrench that sets it.

    Parameters
    ----------
    aws : AvailableWrenchSet
        A non-empty available wrench set of one pose.
    required
        As for :meth:`~wrenchset.aws.AvailableWrenchSet.margin` (None: the
        robot's default required set).

    Returns
    -------
    margin : float
        [N] the capacity margin (the same as ``aws.margin(required)``).
    wrench : ndarray (n,)
        [N, N m] a corner of the required set on which the margin is reached:
        the point of worst margin.  The margin is the smallest over the set of
        each wrench's own margin, and a linear function reaches its maximum
        over a polytope at a corner, hence a corner.

    Raises
    ------
    WrenchError
        ``aws`` is not an available wrench set.
    EmptySetError
        The available wrench set is empty.
    """
    if not (hasattr(aws, "zonotope") and hasattr(aws, "robot")):
        raise WrenchError(f"worst_required_wrench: expected an available wrench set, got {type(aws).__name__}")
    if aws.zonotope is None:
        raise EmptySetError(f"the available wrench set is empty at this pose ({aws.reason}): no required wrench "
                            "can be balanced, so none is the worst")
    Z = aws.zonotope
    R = as_required(aws.robot, required).at(aws.robot, aws.rpy)
    margins = Z.margins(R.support)
    E, _ = Z.equalities
    directions = np.vstack([Z.normals, E, -E]) if len(E) else Z.normals
    j = int(np.argmin(margins))
    corners = R.corners()
    return float(margins[j]), corners[int(np.argmax(corners @ directions[j]))]
