"""Independent reference formulas for the physics tests.

Everything here is written from the paper (Eqs 1-2, 5-7) and ``docs/conventions.md`` in
plain numpy, without wrenchset's kernels, so that the tests compare the library
against a second, naive implementation.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import lsq_linear

import wrenchset as ws

#: The rows of the 6-D wrench [F; M] kept by each kind of platform.
ROWS = {"spatial": [0, 1, 2, 3, 4, 5], "point": [0, 1, 2], "planar": [0, 2, 4]}


def rotation(rpy) -> np.ndarray:
    """Rz(yaw) @ Ry(pitch) @ Rx(roll), built from the three elementary rotations."""
    roll, pitch, yaw = rpy
    rx = np.array([[1, 0, 0], [0, np.cos(roll), -np.sin(roll)], [0, np.sin(roll), np.cos(roll)]])
    ry = np.array([[np.cos(pitch), 0, np.sin(pitch)], [0, 1, 0], [-np.sin(pitch), 0, np.cos(pitch)]])
    rz = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
    return rz @ ry @ rx


def plane_columns(robot: ws.Robot, position, rpy=(0.0, 0.0, 0.0)):
    """W_1, W_3 of Eq 5 (n, m), span B_x and rise B_z (m,) at one pose.

    The column of cable i for a unit tau_x is [q_i1; Q b_i x q_i1] and for a
    unit tau_z it is [z; Q b_i x z] (Eqs 5-6).
    """
    Q = rotation(rpy)
    arms = robot.attachments @ Q.T
    chords = np.asarray(position, dtype=float) + arms - robot.anchors
    span = np.hypot(chords[:, 0], chords[:, 1])
    q1 = np.zeros_like(chords)
    q1[:, 0] = 1.0  # any horizontal axis will do for a vertical cable: tau_x = 0 there
    flat = span > 0
    q1[flat, :2] = chords[flat, :2] / span[flat, None]
    z = np.tile([0.0, 0.0, 1.0], (robot.m, 1))
    rows = ROWS[robot.motion]
    w1 = np.hstack([q1, np.cross(arms, q1)])[:, rows].T
    w3 = np.hstack([z, np.cross(arms, z)])[:, rows].T
    return w1, w3, span, chords[:, 2]


def gravity_wrench(robot: ws.Robot, rpy=(0.0, 0.0, 0.0), payload: float = 0.0) -> np.ndarray:
    """f_e of platform and payload weight acting at the centre of mass (n,)."""
    force = np.array([0.0, 0.0, -(robot.mass + payload) * robot.gravity])
    moment = np.cross(rotation(rpy) @ robot.center_of_mass, force)
    return np.concatenate([force, moment])[ROWS[robot.motion]]


def equilibrium_error(robot: ws.Robot, position, rpy, tau_x, tau_z, external) -> float:
    """|W_1 tau_x + W_3 tau_z - f_e|_inf over the largest term of the balance (Eq 7)."""
    w1, w3, _, _ = plane_columns(robot, position, rpy)
    terms = np.hstack([w1 * tau_x, w3 * tau_z, -np.asarray(external)[:, None]])
    return float(np.abs(terms.sum(axis=1)).max() / np.abs(terms).max())


def catenary_end(tau_x, tau_z, l0, w, ea=np.inf):
    """B_x, B_z of the elastic catenary written as in docs/conventions.md (Eqs 1-2 for EA = inf)."""
    va = tau_z - w * l0
    bx = tau_x * l0 / ea + tau_x / w * (np.arcsinh(tau_z / tau_x) - np.arcsinh(va / tau_x))
    bz = (tau_z * l0 - w * l0**2 / 2) / ea + (np.hypot(tau_x, tau_z) - np.hypot(tau_x, va)) / w
    return bx, bz


def point_robot(anchors, *, density=0.5, stiffness=1e6, mass=20.0) -> ws.Robot:
    """A 3-DOF point-mass robot with every cable at the platform origin."""
    return ws.robot_from_mapping({
        "name": "point", "motion": "point", "platform": {"mass": mass},
        "cable": {"linear_density": density, "axial_stiffness": stiffness, "tension": {"min": 0.0, "max": 1e7}},
        "anchors": [[float(v) for v in a] for a in anchors],
    })


def coincident_point_robot() -> ws.Robot:
    """A point robot of four cables from two coincident anchor pairs: W_u has rank 2 < 3 at every pose."""
    return ws.robot_from_mapping({
        "name": "coincident", "gravity": 9.81, "motion": "point",
        "platform": {"mass": 10.0, "payload": {"min": 0.0, "max": 1.0}},
        "cable": {"linear_density": 0.1, "tension": {"min": 1.0, "max": 1e4}},
        "cables": [{"anchor": [-5, 0, 10]}, {"anchor": [-5, 0, 10]}, {"anchor": [5, 0, 10]}, {"anchor": [5, 0, 10]}]})


def spatial_robot(anchors, attachments, *, density=0.343, stiffness=7.85e6, mass=50.0,
                  center_of_mass=(0.0, 0.0, 0.0)) -> ws.Robot:
    """A 6-DOF robot with one cable per anchor/attachment pair."""
    return ws.robot_from_mapping({
        "name": "spatial", "platform": {"mass": mass, "center_of_mass": [float(v) for v in center_of_mass]},
        "cable": {"linear_density": density, "axial_stiffness": stiffness, "tension": {"min": 0.0, "max": 1e7}},
        "anchors": [[float(v) for v in a] for a in anchors],
        "attachments": [[float(v) for v in b] for b in attachments],
    })


MODELS = ("massless", "parabolic", "catenary", "elastic-catenary")


# --------------------------------------------------------------------------- random robots
def _ring(radius: float, height: float, phase: float, count: int = 3) -> np.ndarray:
    angles = phase + 2 * np.pi * np.arange(count) / count
    return np.column_stack([radius * np.cos(angles), radius * np.sin(angles), np.full(count, height)])


def robots_and_poses():
    """Hypothesis strategy: (robot, position, rpy, payload) with the anchors above the platform.

    Half are 3-DOF point robots with the platform's plan inside the triangle
    of the anchors; half are Robocrane-like 6-6 robots (two anchors at each
    vertex of a base triangle, each pair going to two neighbouring vertices
    of the platform triangle) with perturbed points and a pose near the axis.
    """
    from hypothesis import strategies as st

    unit = st.floats(0.0, 1.0)

    @st.composite
    def point(draw):
        radius = draw(st.floats(5.0, 40.0))
        anchors = _ring(radius, 0.0, draw(st.floats(0.0, 2 * np.pi)))
        anchors[:, :2] *= [[draw(st.floats(0.7, 1.3))] for _ in range(3)]
        anchors[:, 2] = [draw(st.floats(0.3, 1.5)) * radius for _ in range(3)]
        weights = np.array([0.2 + draw(unit) for _ in range(3)])
        weights /= weights.sum()
        xy = weights @ anchors[:, :2]
        z = anchors[:, 2].min() - draw(st.floats(0.2, 1.0)) * radius
        robot = point_robot(anchors, density=draw(st.floats(0.05, 1.0)), mass=draw(st.floats(20.0, 500.0)))
        return robot, np.array([xy[0], xy[1], z]), np.zeros(3), draw(st.floats(0.0, 200.0))

    @st.composite
    def crane(draw):
        radius = draw(st.floats(5.0, 15.0))
        height = draw(st.floats(6.0, 15.0))
        small = draw(st.floats(0.3, 1.5))
        phase = draw(st.floats(0.0, 2 * np.pi))
        base = _ring(radius, height, phase)
        plate = _ring(small, 0.0, phase + np.pi / 3)
        anchors = np.repeat(base, 2, axis=0)
        attachments = plate[[2, 0, 0, 1, 1, 2]]
        jitter = np.array([[draw(st.floats(-0.2, 0.2)) for _ in range(3)] for _ in range(12)])
        anchors = anchors + jitter[:6]
        attachments = attachments + 0.2 * small * jitter[6:]
        attachments[:, 2] = 0.0
        robot = spatial_robot(anchors, attachments, density=draw(st.floats(0.05, 1.0)),
                              mass=draw(st.floats(50.0, 500.0)))
        position = np.array([draw(st.floats(-0.2, 0.2)) * radius, draw(st.floats(-0.2, 0.2)) * radius,
                             draw(st.floats(0.0, height - 4.0))])
        rpy = np.array([draw(st.floats(-0.1, 0.1)) for _ in range(3)])
        return robot, position, rpy, draw(st.floats(0.0, 500.0))

    return st.one_of(point(), crane())


def kkt_errors(t, W, rhs, lo, hi, grad, lower, upper) -> dict[str, float]:
    """Relative violations of the KKT conditions of min f(t), W t = rhs, lo <= t <= hi.

    grad f = W^T lam + nu with nu_i >= 0 where t_i is on its lower bound (``lower``),
    nu_i <= 0 on its upper bound (``upper``) and nu_i = 0 elsewhere.  The multipliers
    are found by bounded least squares with these signs imposed, so a wrong sign shows
    as a stationarity violation.

    Parameters
    ----------
    t : (m,) the chord forces of the solution; W : (n, m); rhs : (n,);
    lo, hi : (m,) bounds (hi may be infinite); grad : (m,) grad f at t;
    lower, upper : (m,) bool, the bounds t is taken to sit on.
    """
    n, m = W.shape
    lower, upper = np.flatnonzero(lower), np.flatnonzero(upper)
    eye = np.eye(m)
    A = np.hstack([W.T, eye[:, lower], -eye[:, upper]])
    k = lower.size + upper.size
    fit = lsq_linear(A, grad, bounds=([-np.inf] * n + [0.0] * k, [np.inf] * (n + k)), lsmr_tol="auto",
                     tol=1e-14, method="bvls")
    term = max(np.abs(grad).max(), np.abs(A * fit.x).max(), 1e-300)
    tscale = max(np.abs(lo).max(), np.abs(hi[np.isfinite(hi)]).max(initial=0.0))
    return {
        "stationarity": np.abs(A @ fit.x - grad).max() / term,
        "complementarity": max(np.abs(t[lower] - lo[lower]).max(initial=0.0),
                               np.abs(t[upper] - hi[upper]).max(initial=0.0)) / tscale,
        "bounds": max(0.0, (lo - t).max(), (t - hi).max()) / tscale,
        "equilibrium": np.abs(W @ t - rhs).max() / max(np.abs(rhs).max(), np.abs(W * t).max()),
    }
