"""The four cable models side by side: limits, known solutions, where the tension is largest."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from scipy.integrate import quad

import wrenchset as ws
from reference import MODELS, catenary_end, plane_columns, point_robot, robots_and_poses
from wrenchset.geometry import chord_geometry

POSES = [[0.0, 0.0, 0.0], [2.0, -1.0, 0.0], [1.0, 1.0, 4.0], [-1.5, 0.5, 2.5]]


def relative(a, b):
    return float(np.max(np.abs(np.asarray(a) / np.asarray(b) - 1.0)))


def test_every_model_fills_the_same_fields(robocrane):
    results = {m: ws.solve_statics(robocrane, POSES, model=m) for m in MODELS}
    for model, result in results.items():
        assert result.model == model
        assert result.status.shape == (4,) and result.external_wrench.shape == (4, 6)
        for field in ("tau_x", "tau_z", "tension_a", "tension_b", "tension_max", "length", "validity_ratio"):
            values = getattr(result.cables, field)
            assert values.shape == (4, 6) and np.all(np.isfinite(values)), (model, field)
        assert np.array_equal(result.cables.tension_max,
                              np.maximum(result.cables.tension_a, result.cables.tension_b))
    # The validity ratio is the model's tau_x over the real chord weight, whatever the model neglects.
    geom = chord_geometry(robocrane, ws.as_poses(POSES))
    for result in results.values():
        assert np.allclose(result.cables.validity_ratio,
                           result.cables.tau_x / (robocrane.weight_per_length * geom.length), rtol=1e-14)


@pytest.mark.parametrize("model", ["parabolic", "catenary", "elastic-catenary"])
def test_weightless_cables_give_the_massless_answer(robocrane, model):
    massless = ws.solve_statics(robocrane, POSES, model="massless").cables
    light = robocrane.with_changes(linear_density=1e-9)
    cables = ws.solve_statics(light, POSES, model=model).cables
    assert relative(cables.tau_x, massless.tau_x) < 1e-8
    assert relative(cables.tension_a, massless.tension_a) < 1e-8
    assert relative(cables.tension_b, massless.tension_b) < 1e-8
    chord = chord_geometry(robocrane, ws.as_poses(POSES)).length
    if model == "elastic-catenary":  # a straight bar under the tension T: L = l0 (1 + T / EA)
        chord = chord / (1.0 + massless.tension_a / robocrane.axial_stiffness)
    assert relative(cables.length, chord) < 1e-12


def test_parabolic_tends_to_the_catenary_as_the_sag_vanishes(robocrane):
    """The error of the parabola shrinks with the sag ratio |d| / B_x (Eq 12), here like its square."""
    sags, errors, length_errors = [], [], []
    for scale in (1.0, 0.1, 0.01):
        robot = robocrane.with_changes(linear_density=0.343 * scale)
        para = ws.solve_statics(robot, POSES, model="parabolic").cables
        cat = ws.solve_statics(robot, POSES, model="catenary").cables
        sags.append(np.max(np.abs(para.sag) / chord_geometry(robot, ws.as_poses(POSES)).span))
        errors.append(relative(para.tension_max, cat.tension_max))
        length_errors.append(relative(para.length, cat.length))
    assert all(e <= s for e, s in zip(errors, sags, strict=True))
    orders = np.diff(np.log(errors)) / np.diff(np.log(sags))
    assert np.all((orders > 1.9) & (orders < 2.1))
    assert length_errors[0] < 1e-3 and length_errors[2] < 1e-10


def test_heavy_cable_chord_forces_are_massless_ones_under_the_half_chord_weights(robocrane):
    """Eq 22 read as a massless problem: W_u t = f_e - f_cab, with f_cab half of each chord's weight at B_i."""
    poses = ws.as_poses(POSES)
    para = ws.solve_statics(robocrane, poses, model="parabolic").cables
    weight = np.empty((len(poses), 6))
    for p in range(len(poses)):
        _, w3, span, rise = plane_columns(robocrane, poses.position[p])
        weight[p] = w3 @ (robocrane.weight_per_length * np.hypot(span, rise) / 2)
    massless = ws.solve_statics(robocrane, poses, model="massless", wrench=-weight).cables
    assert np.allclose(para.chord_force, massless.tension_a, rtol=1e-12, atol=0)
    # Neglecting the cables' weight underestimates every tension of this suspended robot.
    plain = ws.solve_statics(robocrane, poses, model="massless").cables
    assert np.all(plain.tension_max < para.tension_max)


def test_a_vertical_cable_has_finite_exact_numbers_in_every_model():
    """A point mass hanging under a vertical cable, held sideways by two weightless level cables."""
    mass, rho, ea, L = 20.0, 0.5, 1e6, 10.0
    robot = point_robot([[0, 0, L], [10, 0, 0], [0, 10, 0]], density=rho, stiffness=ea, mass=mass)
    robot = robot.with_changes(linear_density=[rho, 0.0, 0.0])
    load, w = mass * robot.gravity, rho * robot.gravity
    # L = l0 + (F l0 + w l0^2 / 2) / EA
    stretched = (-(1 + load / ea) + np.sqrt((1 + load / ea) ** 2 + 2 * w * L / ea)) / (w / ea)
    for model in MODELS:
        result = ws.solve_statics(robot, [0.0, 0.0, 0.0], model=model, wrench=[-1000.0, -2000.0, 0.0])
        c = result.cables
        assert result.status_labels() == ["ok"], model
        assert c.tau_x[0, 0] == 0.0 and np.all(np.isfinite(c.tau_z))
        assert c.tension_b[0, 0] == pytest.approx(load, rel=1e-12)
        top = load if model == "massless" else load + w * c.length[0, 0]
        assert c.tension_a[0, 0] == pytest.approx(top, rel=1e-12)
        assert c.tension_max[0, 0] == c.tension_a[0, 0]
        assert c.tension_a[0, 1:] == pytest.approx([1000.0, 2000.0], rel=1e-12)
        expected = stretched if model == "elastic-catenary" else L
        assert c.length[0, 0] == pytest.approx(expected, rel=1e-12)
    assert stretched < L - load * L / ea  # the stretch is more than the load's alone: the cable's weight too


def _anchored_below():
    """A point robot, fully constrained: two anchors above and one below the platform."""
    return point_robot([[-5, -5, 10], [5, -5, 10], [0, 10, -1]], density=2.0, mass=30.0)


@pytest.mark.parametrize("model", MODELS[1:])
def test_a_cable_anchored_below_is_tightest_at_the_platform(model):
    robot = _anchored_below()
    c = ws.solve_statics(robot, [0.0, 0.0, 0.0], model=model).cables
    assert np.all(c.tension_max[0, :2] == c.tension_a[0, :2])  # anchors above: the top end, A_i
    assert c.tension_max[0, 2] == c.tension_b[0, 2] > c.tension_a[0, 2]  # anchor below: B_i
    if model == "catenary":  # along a catenary the tension grows with height, by rho g per metre
        rise = chord_geometry(robot, ws.as_poses([0.0, 0.0, 0.0])).rise[0]
        assert c.tension_b[0] - c.tension_a[0] == pytest.approx(robot.weight_per_length * rise, rel=1e-10)


def test_parabolic_anchor_tension_uses_the_arc_length():
    robot = _anchored_below()
    geom = chord_geometry(robot, ws.as_poses([0.0, 0.0, 0.0]))
    c = ws.solve_statics(robot, [0.0, 0.0, 0.0], model="parabolic").cables
    w = robot.weight_per_length

    def slope(x, i, L, span, rise):  # Eq 8
        return (w[i] * L / (2 * c.tau_x[0, i] * span)) * (2 * x - span) + rise / span

    for i in range(3):
        L, span, rise = geom.length[0, i], geom.span[0, i], geom.rise[0, i]
        arc, _ = quad(lambda x, *cable: np.sqrt(1 + slope(x, *cable) ** 2), 0.0, span, args=(i, L, span, rise),
                      epsabs=0, epsrel=1e-13)
        assert c.length[0, i] == pytest.approx(arc, rel=1e-11)
        assert c.tension_a[0, i] == pytest.approx(np.hypot(c.tau_x[0, i], c.tau_z[0, i] - w[i] * arc), rel=1e-12)


@given(robots_and_poses())
def test_random_robots_catenaries_meet_their_ends(case):
    robot, position, rpy, payload = case
    geom = chord_geometry(robot, ws.as_poses(position, rpy))
    for model, ea in (("catenary", np.inf), ("elastic-catenary", robot.axial_stiffness)):
        result = ws.solve_statics(robot, position, rpy, model=model, payload=payload)
        assert result.ok[0] and result.iterations[0] <= 6
        c = result.cables
        bx, bz = catenary_end(c.tau_x, c.tau_z, c.length, robot.weight_per_length, ea)
        assert np.max(np.abs(bx - geom.span) / geom.length) <= 1e-10
        assert np.max(np.abs(bz - geom.rise) / geom.length) <= 1e-10
