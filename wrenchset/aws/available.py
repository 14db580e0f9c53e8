"""The available wrench set (AWS) of one pose as an exact polytope.

With Irvine's parabolic cables the platform statics is linear (Eq 22),
``W_x tau_x + f_cab = f_e``, so the external wrenches the cables can balance
within their force bounds form the zonotope

    AWS = f_cab + W_x [tau_x,min, tau_x,max] = f_cab + W_u [t_min, t_max]

in R^n, with ``W_u = W_x diag(cos beta_0)`` the unit-chord wrench matrix and
t the chord forces (finite for a vertical cable, where W_x is not).  Its
centre is ``f_cab + W_u (t_min + t_max) / 2``; its half-generators are the
columns of W_u times ``(t_max - t_min) / 2``.  The bounds come from the
tension limits (:func:`wrenchset.bounds.chord_force_bounds`).

Forces [N] and moments [N m] are compared in a scaled wrench space where the
moments are divided by a characteristic length [m]: by default the platform
radius ``max_i |b_i|`` (1 m when every attachment is at O_B).  A moment of
M N m then weighs as much as a force of M / radius N at the platform's rim.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..bounds import BoundCode, deprecated_alias, model_limits, validity_factor
from ..exceptions import PoseError, WrenchError, short_repr
from ..poses import as_poses
from ..robot import Robot
from ..statics import require_in_plane
from ..tolerances import tol
from .pose_kernels import pose_aws
from .required import as_required
from .zonotope import Zonotope

__all__ = ["AvailableWrenchSet", "available_wrench_set", "characteristic_length_for", "wrench_scale"]


def characteristic_length_for(robot: Robot, value: float | None = None) -> float:
    """The length [m] that moments are divided by to compare with forces.

    ``value`` when given (checked), else the platform radius
    ``max_i |b_i|``, or 1 m when every attachment is at O_B.
    """
    if value is not None:
        ell = float(value)
        if not np.isfinite(ell) or ell <= 0:
            raise WrenchError(f"characteristic_length: expected a positive length [m], got {short_repr(value)}")
        return ell
    radius = float(np.linalg.norm(robot.attachments, axis=1).max(initial=0.0))
    return radius if radius > 0 else 1.0


def wrench_scale(robot: Robot, length: float) -> np.ndarray:
    """(n,) weights of the scaled wrench space: 1 on forces, 1 / length on moments."""
    return np.array([1.0 if r < 3 else 1.0 / length for r in robot.wrench_rows])


@dataclass(frozen=True, eq=False)
class AvailableWrenchSet:
    """The AWS of one pose: facets, vertices and their incidence, membership, margin.

    Attributes
    ----------
    robot : Robot
    position : ndarray (3,)
        [m] the pose.
    rpy : ndarray (3,)
        [rad]
    characteristic_length : float
        [m] moments are divided by it in :meth:`margin` (see the module notes).
    wrench_matrix : ndarray (n, m)
        W_u, unit-chord columns ``[e_i; Q b_i x e_i]``.
    cable_weight : ndarray (n,)
        [N, N m] f_cab (Eqs 21, 25).
    t_lo, t_hi : ndarray (m,)
        [N] chord-force bounds (``t_min`` and ``t_max`` are deprecated names
        of the same arrays).
    tau_x_min, tau_x_max : ndarray (m,)
        [N] the same bounds on tau_x (the paper's variable).
    bound_codes : ndarray (m,) int8
        :class:`~wrenchset.bounds.BoundCode` per cable; the AWS is empty when
        one is non-zero.
    zonotope : Zonotope or None
        The polytope (None when empty).
    """

    robot: Robot = field(repr=False)
    position: np.ndarray
    rpy: np.ndarray
    characteristic_length: float
    wrench_matrix: np.ndarray = field(repr=False)
    cable_weight: np.ndarray = field(repr=False)
    t_lo: np.ndarray = field(repr=False)
    t_hi: np.ndarray = field(repr=False)
    tau_x_min: np.ndarray = field(repr=False)
    tau_x_max: np.ndarray = field(repr=False)
    bound_codes: np.ndarray = field(repr=False)
    zonotope: Zonotope | None = field(repr=False)

    # ----------------------------------------------------------------- description
    @property
    def n(self) -> int:
        """Number of wrench components (the robot's DOF)."""
        return self.wrench_matrix.shape[0]

    @property
    def t_min(self) -> np.ndarray:
        """Deprecated name of :attr:`t_lo`."""
        return deprecated_alias(self.t_lo, "AvailableWrenchSet.t_min", "t_lo")

    @property
    def t_max(self) -> np.ndarray:
        """Deprecated name of :attr:`t_hi`."""
        return deprecated_alias(self.t_hi, "AvailableWrenchSet.t_max", "t_hi")

    @property
    def empty(self) -> bool:
        """True when some cable has no feasible force: no wrench is available."""
        return self.zonotope is None

    @property
    def reason(self) -> str:
        """Why the AWS is empty ("" when it is not)."""
        bad = np.flatnonzero(self.bound_codes)
        return "; ".join(f"cable {i}: {BoundCode(int(self.bound_codes[i])).message}" for i in bad)

    @property
    def centre(self) -> np.ndarray:
        """(n,) [N, N m] ``f_cab + W_u (t_lo + t_hi) / 2``."""
        return self.cable_weight + self.wrench_matrix @ (0.5 * (self.t_lo + self.t_hi))

    @property
    def generators(self) -> np.ndarray:
        """(n, m) [N, N m] half-generators ``W_u[:, i] (t_hi - t_lo)_i / 2``."""
        return self.wrench_matrix * (0.5 * (self.t_hi - self.t_lo))

    def _z(self) -> Zonotope:
        if self.zonotope is None:
            raise WrenchError(f"the available wrench set is empty at this pose ({self.reason}): "
                                 "it has no facets nor vertices")
        return self.zonotope

    @property
    def dimension(self) -> int:
        """Dimension of the AWS (n unless W_u is rank deficient); -1 when empty."""
        return -1 if self.zonotope is None else self.zonotope.dimension

    @property
    def flat(self) -> bool:
        """True when the AWS has no interior in R^n (rank-deficient W_u, or
        cables with t_min = t_max).
        """
        return self.zonotope is not None and self.zonotope.flat

    @property
    def normals(self) -> np.ndarray:
        """(F, n) unit outward normals: the AWS is ``normals @ w <= offsets``
        (plus :attr:`equalities` when flat).  Facets come in opposite pairs.
        """
        return self._z().normals

    @property
    def offsets(self) -> np.ndarray:
        """(F,) [N, N m] facet offsets (the support function along each normal)."""
        return self._z().offsets

    @property
    def equalities(self) -> tuple[np.ndarray, np.ndarray]:
        """``(E, e)``: the affine hull ``E @ w = e`` of a flat AWS (empty otherwise)."""
        return self._z().equalities

    @property
    def vertices(self) -> np.ndarray:
        """(V, n) [N, N m] the vertices."""
        return self._z().vertices

    @property
    def vertex_signs(self) -> np.ndarray:
        """(V, m) int8: +1 where the vertex has the cable at t_max, -1 at t_min,
        0 when the cable's bounds coincide.
        """
        return self._z().sign_vectors

    @property
    def vertex_chord_forces(self) -> np.ndarray:
        """(V, m) [N] the chord forces t that produce each vertex."""
        mid, half = 0.5 * (self.t_lo + self.t_hi), 0.5 * (self.t_hi - self.t_lo)
        return mid + self.vertex_signs * half

    @property
    def incidence(self) -> tuple[np.ndarray, ...]:
        """Indices into :attr:`vertices` of the vertices on each facet."""
        return self._z().incidence

    @property
    def scale(self) -> np.ndarray:
        """(n,) weights of the scaled wrench space (1 on forces, 1 / length on moments)."""
        return wrench_scale(self.robot, self.characteristic_length)

    # ----------------------------------------------------------------- queries
    def contains(self, wrench, rtol: float | None = None):
        """Whether external wrench(es) (n,) or (K, n) [N, N m] can be balanced.

        The slack is ``rtol`` (default ``tol.membership``) times the AWS size.
        """
        w = _wrenches(wrench, self.n)
        if self.zonotope is None:
            return False if np.ndim(wrench) == 1 else np.zeros(len(w), dtype=bool)
        return self.zonotope.contains(w if np.ndim(wrench) > 1 else w[0], rtol)

    def margin(self, required=None) -> float:
        """Capacity margin [N] of a required set: the signed distance, in the
        scaled wrench space, from it to the AWS boundary, positive inside.

        ``min_j (offset_j - h_R(normal_j))`` over the facets (unit normals in
        the scaled space), h_R the required set's support function; for a
        flat AWS its equalities count as pairs of facets, so that the margin
        is at most 0.  ``required``: None (the robot's
        :func:`~wrenchset.aws.required_wrench_set`), a
        :class:`RequiredWrenchSet`, or one wrench (n,) or (6,).  -inf when the
        AWS is empty.
        """
        if self.zonotope is None:
            return -np.inf
        R = as_required(self.robot, required).at(self.robot, self.rpy)
        return float(np.min(self.zonotope.margins(R.support), initial=np.inf))

    def feasible(self, required=None) -> bool:
        """Whether the required set lies in the AWS (margin >= -tol.membership x size)."""
        if self.zonotope is None:
            return False
        return self.margin(required) >= -tol.membership * self.zonotope.size


def _wrenches(wrench, n: int) -> np.ndarray:
    w = np.atleast_2d(np.asarray(wrench, dtype=float))
    if w.ndim != 2 or w.shape[1] != n:
        raise WrenchError(f"wrench: expected shape ({n},) or (K, {n}), got {np.shape(wrench)}")
    return w


def available_wrench_set(robot: Robot, position, rpy=None, *, validity: bool | float = False, k: float | None = None,
                         characteristic_length: float | None = None) -> AvailableWrenchSet:
    """The available wrench set of ``robot`` at one pose.

    Parameters
    ----------
    robot
    position : array_like (3,)
        [m] platform position (or a :class:`~wrenchset.poses.Poses` of one pose).
    rpy : array_like (3,), optional
        [rad] roll, pitch, yaw; zero by default.
    validity
        Also bound the forces by the validity criterion of Eq 13,
        tau_x >= k rho g L (``True``: k = 1; a number: k; see
        :func:`wrenchset.bounds.tension_bounds`).
    k
        Deprecated: the factor of Eq 13 with ``validity=True``; pass
        ``validity=k`` instead.
    characteristic_length
        [m] moments are divided by it in margins; default the platform radius.

    Raises
    ------
    PoseError
        Not exactly one pose, a non-finite one, or a pose of a planar robot
        off its plane (:func:`~wrenchset.statics.require_in_plane`).
    """
    poses = as_poses(position, rpy)
    if len(poses) != 1:
        raise PoseError(f"available_wrench_set takes one pose, got {len(poses)}: "
                        "use capacity_margin for a batch")
    if not poses.finite[0]:
        raise PoseError(f"available_wrench_set: the pose has a non-finite value: position "
                        f"{poses.position[0].tolist()} m, rpy {poses.rpy[0].tolist()} rad")
    require_in_plane(robot, poses)
    W, fcab, cos_beta, t_lo, t_hi, codes = pose_aws(
        poses.position[0], poses.rpy[0], robot.anchors, robot.attachments,
        np.ascontiguousarray(robot.weight_per_length, dtype=float),
        np.ascontiguousarray(robot.tension_min, dtype=float), np.ascontiguousarray(robot.tension_max, dtype=float),
        model_limits(robot, validity_factor(validity, k, WrenchError)), np.array(robot.wrench_rows, dtype=np.int64))
    ell = characteristic_length_for(robot, characteristic_length)
    zono = None
    if not np.any(codes):
        zono = Zonotope._of_checked(fcab + W @ (0.5 * (t_lo + t_hi)), W * (0.5 * (t_hi - t_lo)),
                                    wrench_scale(robot, ell))
    return AvailableWrenchSet(robot, poses.position[0], poses.rpy[0], ell, W, fcab, t_lo, t_hi,
                              t_lo * cos_beta, t_hi * cos_beta, codes, zono)
