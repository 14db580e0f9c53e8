"""The tension-distribution problem of a redundant robot (m >= n), batched over poses.

At each pose, find chord forces t (tau_x = t cos(beta_0)) with

    W_u t = f_e - f_cab          (Eq 22 in the chord basis, W_u = W_x diag(cos beta_0))
    t_lo <= t <= t_hi            (the tension limits, :mod:`wrenchset.bounds`)
    A_eq tau_x = b_eq,  G tau_x <= h   (optional constraints of the user)

minimising one of the objectives of :mod:`wrenchset.distribution.objectives`.

Backends
--------
A backend is a callable ``solve(problem, option) -> DistributionResult``
registered in :data:`wrenchset.distribution.backends.BACKENDS` under its
name (``"native"``, ``"cvxpy"``, ``"qpsolvers"``); ``option`` is the text
after the colon of ``solver="name:option"`` (or None).  The compiled
``native`` backend receives the problem and calls
``wrenchset.distribution.native.solve_native(robot, poses, wrench,
objective=..., weights=..., reference=..., validity=k, geometry=True)``,
which returns per pose the chord forces, tau_x, status, bound code, cable,
active set (P, m) int8, iterations, residual and the chord lengths, cos and
sin of beta_0; the backend turns those arrays into a
:class:`~wrenchset.distribution.solution.DistributionResult` with
:meth:`~wrenchset.distribution.solution.DistributionResult.from_chord_forces`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..bounds import Bounds, tension_bounds, validity_factor
from ..exceptions import DistributionError
from ..geometry import ChordGeometry, chord_geometry
from ..poses import Poses, as_poses, real_array
from ..robot import Robot
from ..statics import cable_weight_wrench, external_wrench, require_in_plane, wrench_matrix
from .objectives import PoseProgram, check_objective
from .validation import check_redundant, min_norm_reference, min_norm_weights

__all__ = ["DistributionProblem", "distribution_problem", "objective_terms"]


@dataclass(eq=False)
class DistributionProblem:
    """Tension distributions of one robot at P poses.

    Attributes
    ----------
    robot : Robot
    poses : Poses
    wrench : ndarray (P, n)
        [N, N m] the external wrench f_e at O_B (gravity of platform and
        payload plus any applied wrench).
    objective : str
        ``"min-norm"``, ``"min-sum"`` or ``"min-max"``.
    weights : ndarray (m,)
        w_i > 0 of ``min-norm``.
    reference : ndarray (P, m)
        [N] ref_i of ``min-norm`` on tau_x; NaN: the middle of the bounds.
    validity : float
        Factor k of Eq 13 (tau_x >= k rho g L), 0 when off.
    A_eq, b_eq : ndarray (k, m), (P, k)
        User equalities ``A_eq tau_x = b_eq`` [N].
    G, h : ndarray (l, m), (P, l)
        User inequalities ``G tau_x <= h`` [N].
    """

    robot: Robot
    poses: Poses
    wrench: np.ndarray
    objective: str
    weights: np.ndarray
    reference: np.ndarray
    validity: float
    A_eq: np.ndarray
    b_eq: np.ndarray
    G: np.ndarray
    h: np.ndarray

    def __len__(self) -> int:
        return len(self.poses)

    def take(self, index: slice | np.ndarray) -> DistributionProblem:
        """The same problem at some of the poses (``index`` a slice or indices)."""
        poses = (Poses(self.poses.position[index], self.poses.rpy[index]) if isinstance(index, slice) else
                 self.poses[index])  # a slice: views of the rows
        return DistributionProblem(self.robot, poses, self.wrench[index], self.objective, self.weights,
                                   self.reference[index], self.validity, self.A_eq, self.b_eq[index], self.G,
                                   self.h[index])

    @property
    def has_constraints(self) -> bool:
        """True when the user added equalities or inequalities."""
        return self.A_eq.shape[0] > 0 or self.G.shape[0] > 0

    @property
    def reference_given(self) -> bool:
        """Whether ``reference`` holds any value (all NaN: the middle of the bounds at every pose)."""
        return not np.isnan(self.reference).all()

    @cached_property
    def bounds(self) -> Bounds:
        """Bounds on every cable's chord force (:func:`wrenchset.bounds.tension_bounds`)."""
        return tension_bounds(self.robot, self.geometry, validity=self.validity)

    @cached_property
    def geometry(self) -> ChordGeometry:
        """The chords of the robot's cables at the poses."""
        return chord_geometry(self.robot, self.poses)

    @cached_property
    def chord_matrix(self) -> np.ndarray:
        """(P, n, m) W_u, the chord-basis wrench matrix."""
        return wrench_matrix(self.robot, geometry=self.geometry, basis="chord")

    @cached_property
    def cable_wrench(self) -> np.ndarray:
        """(P, n) f_cab (Eqs 21, 25)."""
        return cable_weight_wrench(self.robot, geometry=self.geometry)

    def program(self, p: int) -> PoseProgram:
        """Pose ``p`` as a QP/LP for the general-purpose backends."""
        g = self.geometry
        with np.errstate(divide="ignore", invalid="ignore"):
            c = g.span[p] / g.length[p]
        b = self.bounds
        rhs = self.wrench[p] - self.cable_wrench[p]
        # the force unit of the solver's variables: the size of the wrench to balance (or of the forces the
        # lower bounds impose), so that interior-point tolerances are relative to the forces that matter
        scale = float(max(np.abs(rhs).max(initial=0.0), b.t_lo[p].max(initial=0.0), 1.0))
        return PoseProgram.build(self.objective, scale, self.chord_matrix[p], rhs, b.t_lo[p], b.t_hi[p], c,
                                 self.weights, self.reference[p], self.A_eq, self.b_eq[p], self.G, self.h[p])


def distribution_problem(robot: Robot, position, rpy=None, *, payload=None, wrench=None, external=None,
                         objective: str = "min-norm", weights=None, reference=None, validity: bool | float = False,
                         A_eq=None, b_eq=None, G=None, h=None) -> DistributionProblem:
    """Build and validate a :class:`DistributionProblem`.

    Parameters
    ----------
    robot
        A robot with at least as many cables as DOF.
    position, rpy
        One pose or P poses (:func:`~wrenchset.poses.as_poses`), or a
        :class:`~wrenchset.poses.Poses` as ``position``.
    payload : float or (P,), optional
        [kg] payload at the centre of mass (default the robot's minimum).
    wrench : array_like (6,), (n,), (P, 6) or (P, n), optional
        [N, N m] wrench applied at O_B, added to gravity.
    external : array_like (P, n), optional
        [N, N m] the whole f_e instead (then ``payload`` and ``wrench`` are
        not used).
    objective : {"min-norm", "min-sum", "min-max"}
    weights : float or (m,), optional
        min-norm weights w_i > 0 (default 1).
    reference : (m,) or (P, m), optional
        [N] min-norm reference on tau_x (default the middle of the bounds).
    validity : bool or float
        Impose Eq 13, tau_x >= k rho g L (True: k = 1; a number: k).
    A_eq, b_eq : (k, m) and (k,) or (P, k), optional
        Equalities ``A_eq tau_x = b_eq`` [N].
    G, h : (l, m) and (l,) or (P, l), optional
        Inequalities ``G tau_x <= h`` [N].

    Raises
    ------
    DistributionError
        Unknown objective, fewer cables than DOF, or an argument of the wrong
        shape (the message gives the expected one).
    PoseError
        Bad poses or payload; a pose of a planar robot off its plane
        (:func:`~wrenchset.statics.require_in_plane`).  A pose with a
        non-finite value does not raise: it gets status ``invalid``.
    """
    check_objective(objective)
    check_redundant(robot)
    poses = as_poses(position, rpy)
    require_in_plane(robot, poses)
    P, m, n = len(poses), robot.m, robot.n
    if external is not None:
        fe = _matrix(external, "external", (P, n), broadcast=True)
    else:
        fe = external_wrench(robot, poses, payload, wrench)
    wt, ref, k = objective_terms(robot, objective, weights, reference, validity, 1 if reference is None else P)
    if reference is None:  # the default, NaN at every pose: one row for the whole batch
        ref = np.broadcast_to(ref, (P, m))
    A, beq = _constraints(A_eq, b_eq, "A_eq", "b_eq", P, m)
    Gm, hv = _constraints(G, h, "G", "h", P, m)
    return DistributionProblem(robot, poses, fe, objective, wt, ref, k, A, beq, Gm, hv)


def objective_terms(robot: Robot, objective: str, weights=None, reference=None, validity: bool | float = False,
                    P: int = 1) -> tuple[np.ndarray, np.ndarray, float]:
    """The validated objective options of :func:`distribution_problem` for P poses.

    Returns
    -------
    weights : ndarray (m,)
        min-norm weights w_i > 0 (default 1).
    reference : ndarray (P, m)
        [N] min-norm reference on tau_x, NaN (the middle of the bounds) when
        not given.
    k : float
        The factor of Eq 13, 0 when the validity criterion is off.

    Raises
    ------
    DistributionError
        Unknown objective, fewer cables than DOF, or an option of the wrong
        shape or value.
    """
    check_objective(objective)
    check_redundant(robot)
    ref = min_norm_reference(robot, reference, P)
    if ref.shape[0] != P:
        ref = np.array(np.broadcast_to(ref, (P, robot.m)))
    return min_norm_weights(robot, weights), ref, validity_factor(validity)


def _matrix(value, name: str, shape: tuple[int, int], broadcast: bool) -> np.ndarray:
    a = real_array(value, name, DistributionError)
    if broadcast and a.ndim == 1 and a.shape[0] == shape[1]:
        a = np.broadcast_to(a, shape)
    if a.shape != shape:
        raise DistributionError(f"{name}: expected shape ({shape[1]},) or {shape}, got {np.shape(value)}")
    if not np.all(np.isfinite(a)):
        raise DistributionError(f"{name}: non-finite value")
    return np.array(a, order="C")  # a writable copy: compiled kernels are specialised on read-only arrays


def _constraints(M, v, mname: str, vname: str, P: int, m: int):
    if M is None and v is None:
        return np.zeros((0, m)), np.zeros((P, 0))
    if M is None or v is None:
        raise DistributionError(f"{mname} and {vname} go together: give both or neither")
    Ma = np.atleast_2d(real_array(M, mname, DistributionError))
    if Ma.ndim != 2 or Ma.shape[1] != m or not np.all(np.isfinite(Ma)):
        raise DistributionError(f"{mname}: expected a finite matrix (k, {m}) acting on tau_x, got shape {np.shape(M)}")
    return Ma, _matrix(v, vname, (P, Ma.shape[0]), broadcast=True)
