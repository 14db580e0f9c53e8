"""Platform statics: external wrench, W_x and f_cab (Eqs 19-25), and the
square solve of Eq 26.

Equilibrium of the platform with heavy parabolic cables, Eq 22:

    W_x tau_x + f_cab = f_e,

with W_x = [w_x1 ... w_xm] (Eqs 20, 24), w_xi = [r_i; Q b_i x r_i],
r_i = [cos gamma_i, sin gamma_i, tan beta_0i], and f_cab = sum_i f_cab_i
(Eqs 21, 25), f_i = [0, 0, rho g L_i / 2].  The massless straight cable is the
case rho = 0.  Internally the unknowns are the chord forces
t_i = tau_x,i / cos(beta_0i), whose matrix ``W_u = W_x diag(cos beta_0)`` has
unit-chord columns and stays finite for a vertical cable.

Rows: the 6-D wrench is ``[Fx, Fy, Fz, Mx, My, Mz]``; point-mass robots keep
the forces, planar robots (x-z plane) keep Fx, Fz and My.
"""

from __future__ import annotations

import numpy as np

from ._jit import njit
from .exceptions import ModelError, PoseError
from .geometry import ChordGeometry, chord_geometry
from .linalg import lu_solve_inplace
from .parallel import run_batch
from .pose_core import balance_residual, columns_into_inlined, pose_chords
from .poses import Poses, as_poses, real_array
from .robot import Robot
from .status import OK, SINGULAR, SLACK
from .tolerances import tol

__all__ = [
    "external_wrench",
    "wrench_matrix",
    "cable_weight_wrench",
    "equilibrium_residual",
    "solve_statics",
    "linear_square_solve",
    "require_square",
    "require_in_plane",
]


def external_wrench(robot: Robot, poses: Poses | np.ndarray, payload=None, wrench=None) -> np.ndarray:
    """The wrench f_e applied to the platform at O_B, (P, n) [N, N m].

    Parameters
    ----------
    robot
    poses : Poses, or array_like (3,) or (P, 3)
        The poses (a position alone is at zero orientation).
    payload : float or array_like (P,), optional
        [kg] payload carried at the centre of mass; default the robot's
        minimal payload.
    wrench : array_like (6,), (n,), (P, 6) or (P, n), optional
        [N, N m] an applied wrench at O_B, added to gravity.  A 6-D wrench
        is reduced to the robot's rows.

    Raises
    ------
    PoseError
        A payload or wrench that is not real numbers or of the wrong shape, a
        negative or non-finite payload, a non-finite wrench.  A payload so
        large that the weight overflows float64 does not raise: its rows of
        f_e are infinite and the computations give those poses status
        ``invalid``.

    Notes
    -----
    Gravity of platform and payload, ``[0, 0, -(M + m_p) g]``, acts at the
    centre of mass c; its moment about O_B is ``(Q c) x F`` (the f_e of
    Eqs 7 and 22).
    """
    poses = as_poses(poses)
    P = len(poses)
    mp = real_array(robot.payload_min if payload is None else payload, "payload")
    mp = np.broadcast_to(mp, (P,)) if mp.ndim == 0 else mp
    if mp.shape != (P,):
        raise PoseError(f"payload: expected a number or {P} values, got shape {mp.shape}")
    if not np.all(np.isfinite(mp) & (mp >= 0.0)):
        bad = int(np.flatnonzero(~(np.isfinite(mp) & (mp >= 0.0)))[0])
        raise PoseError(f"payload[{bad}]: expected a finite mass of at least 0 kg, got {mp[bad]!r}")
    with np.errstate(over="ignore"):
        fz = -(robot.mass + mp) * robot.gravity
    f6 = np.zeros((P, 6))
    f6[:, 2] = fz
    if np.any(robot.center_of_mass != 0.0):
        arm = poses.rotation @ robot.center_of_mass  # (P, 3)
        with np.errstate(over="ignore", invalid="ignore"):
            f6[:, 3] = arm[:, 1] * fz
            f6[:, 4] = -arm[:, 0] * fz
    rows = list(robot.wrench_rows)
    fe = f6 if robot.n == 6 else f6[:, rows]
    if wrench is not None:
        w = real_array(wrench, "wrench")
        if w.ndim == 1:
            w = w[None, :]
        if w.ndim != 2 or w.shape[0] not in (1, P) or w.shape[1] not in (6, robot.n):
            raise PoseError(f"wrench: expected shape (6,), ({robot.n},), (P, 6) or (P, {robot.n}) "
                            f"with P = {P}, got {np.shape(wrench)}")
        if not np.all(np.isfinite(w)):
            raise PoseError("wrench: non-finite value")
        if w.shape[1] == 6 and robot.n != 6:
            w = w[:, rows]
        fe = fe + w
    return fe


def _rows6(vectors: np.ndarray, arm: np.ndarray) -> np.ndarray:
    """Stack forces (..., 3) applied at arm (..., 3) into wrenches (..., 6)."""
    return np.concatenate([vectors, np.cross(arm, vectors)], axis=-1)


def _chords_of(robot: Robot, poses: Poses | np.ndarray | None, geometry: ChordGeometry | None,
               what: str) -> ChordGeometry:
    """``geometry``, else the chords of ``poses``; :class:`PoseError` naming ``what`` without either."""
    if geometry is not None:
        return geometry
    if poses is None:
        raise PoseError(f"{what}: give the poses or their chord geometry (both are None)")
    return chord_geometry(robot, poses)


def wrench_matrix(robot: Robot, poses: Poses | np.ndarray | None = None, geometry: ChordGeometry | None = None,
                  basis: str = "tau_x") -> np.ndarray:
    """The wrench matrix of the parabolic (and massless) cables, (P, n, m).

    Parameters
    ----------
    robot
    poses : Poses, or array_like (3,) or (P, 3), optional
        The poses, unless ``geometry`` is given.
    geometry : ChordGeometry, optional
        Chords already computed for the poses.
    basis : {"tau_x", "chord"}
        ``"tau_x"``: the paper's W_x (Eqs 20, 24), columns per unit of
        horizontal force; infinite for a vertical cable.  ``"chord"``: the
        columns per unit of chord force, ``W_x diag(cos beta_0)``, whose force
        parts are the unit chord vectors A_i -> B_i.

    Raises
    ------
    PoseError
        Neither ``poses`` nor ``geometry`` given, or poses of a wrong shape.
    ModelError
        Another ``basis``.
    """
    g = _chords_of(robot, poses, geometry, "wrench_matrix")
    if basis == "chord":
        r = g.unit_chord
    elif basis == "tau_x":
        with np.errstate(divide="ignore", invalid="ignore"):
            r = g.unit_chord / g.cos_beta[..., None]
    else:
        raise ModelError(f"basis must be 'tau_x' (the paper's W_x) or 'chord' (W_x diag(cos beta_0)), got {basis!r}")
    cols = _rows6(r, g.arm)[..., list(robot.wrench_rows)]  # (P, m, n)
    return np.swapaxes(cols, -1, -2)


def cable_weight_wrench(robot: Robot, poses: Poses | np.ndarray | None = None,
                        geometry: ChordGeometry | None = None,
                        weight_per_length: np.ndarray | None = None) -> np.ndarray:
    """f_cab (Eqs 21, 25), (P, n): half of each chord's weight, rho g L / 2,
    acting upwards on the cable at B_i, at the chords ``geometry`` or those of ``poses``
    (:class:`PoseError` when neither is given).
    """
    g = _chords_of(robot, poses, geometry, "cable_weight_wrench")
    w = robot.weight_per_length if weight_per_length is None else np.asarray(weight_per_length, dtype=float)
    f = np.zeros(g.chord.shape)
    f[..., 2] = 0.5 * w * g.length
    return _rows6(f, g.arm).sum(axis=-2)[..., list(robot.wrench_rows)]


def equilibrium_residual(W: np.ndarray, x: np.ndarray, offset: np.ndarray, fe: np.ndarray) -> np.ndarray:
    """Relative residual of ``W x + offset = fe`` per pose, (P,).

    The infinity norm of the residual over the largest term of the balance:
    ``max(|fe|, |offset|, max_i |x_i| |W[:, i]|)``.
    """
    res = np.einsum("pnm,pm->pn", W, x) + offset - fe
    scale = np.maximum.reduce([np.abs(fe).max(-1), np.abs(offset).max(-1),
                               (np.abs(W).max(-2) * np.abs(x)).max(-1), np.full(len(fe), np.finfo(float).tiny)])
    return np.abs(res).max(-1) / scale



@njit
def pose_scratch(m, n):
    """Per-thread scratch of :func:`solve_square_pose` for m cables and n DOF:
    R, arm, chord, W, A, rhs, t, L, c, s, and ``lane`` for :func:`balance_residual` at one lane:
    W and rhs as (n, m, 1) and (n, 1) views, t (m, 1), f_e (n, 1) and its scratch (2, 1).
    """
    W, rhs = np.empty((n, m)), np.empty(n)
    lane = (W.reshape((n, m, 1)), rhs.reshape((n, 1)), np.empty((m, 1)), np.empty((n, 1)), np.empty((2, 1)))
    return (np.empty((3, 3)), np.empty((m, 3)), np.empty((m, 3)), W, np.empty((n, m)), rhs, np.empty(m), np.empty(m),
            np.empty(m), np.empty(m), lane)


@njit
def solve_square_pose(position, rpy, anchors, attachments, w, fe, rows, singular_tol,
                      R, arm, chord, W, A, rhs, t, L, c, s, lane):
    """Eq 26 at one pose, in chord forces: fills t, L, c, s (m,), returns (status, residual).

    ``R`` (3, 3), ``arm``, ``chord`` (m, 3), ``W``, ``A`` (n, m), ``rhs`` (n,)
    and ``lane`` are scratch, all from one :func:`pose_scratch` call: ``lane``
    holds views of that call's W and rhs, from which the residual is taken.
    The status is a :class:`~wrenchset.cables.StaticsStatus` code: ``OK``, ``SLACK`` (some t < 0,
    or t = 0 for a heavy cable) or ``SINGULAR`` (t is NaN); the residual is
    |W t + f_cab - f_e|_inf over the largest term of the balance.
    """
    n, m = W.shape
    pose_chords(position, rpy, anchors, attachments, R, arm, chord)
    # t (n = m here) holds f_cab until it receives the right-hand side: one array less to pass per pose
    columns_into_inlined(arm, chord, w, rows, W, t, L, c, s)
    for r in range(n):
        rhs[r] = fe[r] - t[r]
    # element loops: a slice assignment compiles numba's shape-mismatch error path, seconds of it
    for r in range(n):
        t[r] = rhs[r]
        for i in range(m):
            A[r, i] = W[r, i]
    ratio = lu_solve_inplace(A, t)
    # ``not >=`` also catches NaN: a cable of zero length has no direction.
    if not ratio >= singular_tol:
        for i in range(m):
            t[i] = np.nan
        return SINGULAR, np.nan
    status = OK
    for i in range(m):
        # a heavy cable at zero force would sag without end: slack as much as a pushing one
        if t[i] < 0.0 or (t[i] == 0.0 and w[i] > 0.0):
            status = SLACK
    W1, rhs1, t1, fe1, res = lane
    for i in range(m):
        t1[i, 0] = t[i]
    for r in range(n):
        fe1[r, 0] = fe[r]
    balance_residual(W1, t1, rhs1, fe1, res, 1)
    return status, res[0, 0]


@njit(nogil=True)
def _linear_square_kernel(first, last, position, rpy, anchors, attachments, w, fe, rows, singular_tol, t, L, c, s,
                          status, residual) -> None:
    m, n = anchors.shape[0], rows.shape[0]
    R, arm, chord, W, A, rhs, _, _, _, _, lane = pose_scratch(m, n)
    for p in range(first, last):
        status[p], residual[p] = solve_square_pose(position[p], rpy[p], anchors, attachments, w, fe[p], rows,
                                                   singular_tol, R, arm, chord, W, A, rhs, t[p], L[p], c[p], s[p],
                                                   lane)


def require_in_plane(robot: Robot, poses: Poses, what: str = "poses") -> None:
    """Raise :class:`PoseError` unless every pose of a planar robot lies in its x-z plane.

    A planar platform moves along x and z and turns about y; a pose with
    y, roll or yaw off zero takes its cables out of the plane, where the kept
    rows (Fx, Fz, My) no longer describe the equilibrium.  ``what`` names
    the poses in the message (``poses[3]: ...``).
    """
    if robot.motion != "planar":
        return
    off = np.abs(np.column_stack([poses.position[:, 1], poses.rpy[:, 0], poses.rpy[:, 2]])) > tol.coincide
    if np.any(off):
        p = int(np.flatnonzero(off.any(axis=1))[0])
        raise PoseError(f"{what}[{p}]: {robot.name} is planar (x-z plane): y, roll and yaw must be 0, got "
                        f"position {poses.position[p].tolist()} m and rpy {poses.rpy[p].tolist()} rad")


def require_square(robot: Robot) -> None:
    """Raise :class:`ModelError` unless the robot has as many cables as DOF (m = n)."""
    if robot.m != robot.n:
        raise ModelError(f"the square statics needs as many cables as DOF; {robot.name} has {robot.m} cables "
                         f"for {robot.n} DOF: use the tension distribution (wrenchset.distribute)")


def linear_square_solve(robot: Robot, poses: Poses, external: np.ndarray, weight_per_length: np.ndarray):
    """Eq 26 for cables of weight ``weight_per_length`` (zero: massless), batched.

    Returns chord forces t (P, m) [N], chord lengths L, cos and sin of beta_0
    (P, m), status codes (P,) and relative residuals (P,).
    """
    require_square(robot)
    P, m = len(poses), robot.m
    t, L, c, s = (np.empty((P, m)) for _ in range(4))
    status, residual = np.zeros(P, dtype=np.int8), np.empty(P)
    run_batch(_linear_square_kernel, P, np.ascontiguousarray(poses.position), np.ascontiguousarray(poses.rpy),
              robot.anchors, robot.attachments, np.ascontiguousarray(weight_per_length, dtype=float),
              np.ascontiguousarray(external, dtype=float), np.array(robot.wrench_rows, dtype=np.int64), tol.singular,
              t, L, c, s, status, residual)
    return t, L, c, s, status, residual


def solve_statics(robot: Robot, position, rpy=None, *, model: str = "parabolic", payload=None, wrench=None):
    """Statics of a robot with as many cables as DOF, at one pose or a batch.

    Parameters
    ----------
    robot
        A :class:`~wrenchset.robot.Robot` with m = n.
    position, rpy
        One pose or P poses (see :func:`~wrenchset.poses.as_poses`), or a
        :class:`~wrenchset.poses.Poses` as ``position``.
    model : {"massless", "parabolic", "catenary", "elastic-catenary"}
    payload : float or (P,), optional
        [kg] payload; default the robot's minimal payload.
    wrench : optional
        [N, N m] wrench applied at O_B besides gravity (see
        :func:`external_wrench`).

    Returns
    -------
    StaticsResult
        Per-pose status, cable forces, tensions and lengths.  Poses that fail
        get their status; nothing is raised for them.

    Raises
    ------
    ModelError
        An unknown model, a robot with m != n, or (elastic catenary) a cable
        without axial stiffness.
    PoseError
        Bad poses, payload or wrench; a pose of a planar robot off its plane
        (:func:`require_in_plane`, the check every entry point shares).  A
        pose with a non-finite value does not raise: it gets status
        ``invalid``.

    The poses are solved :data:`~wrenchset.batch.BATCH_CHUNK` at a time
    (:func:`~wrenchset.batch.chunked`), each as in one call on the whole
    batch, so that the working memory beyond the result stays bounded.
    """
    from .batch import chunked
    from .cables import get_model

    cable_model = get_model(model)
    poses = as_poses(position, rpy)
    require_in_plane(robot, poses)
    fe = external_wrench(robot, poses, payload, wrench)

    def solve_rows(start: int, stop: int):
        if (start, stop) == (0, len(poses)):
            return cable_model.square_statics(robot, poses, fe)
        return cable_model.square_statics(robot, poses[start:stop], fe[start:stop])

    chunk = cable_model.batch_chunk or max(len(poses), 1)
    return chunked(len(poses), solve_rows, shared={"poses": poses, "external_wrench": fe}, size=chunk)
