"""The catenary cable, inextensible (Eqs 1-4) and elastic (``docs/conventions.md``).

With w = rho g, unstrained length l0, compliance kappa = 1 / EA (zero for an
inextensible cable) and end force (tau_x, tau_z) at B_i, write
V_B = tau_z and V_A = tau_z - w l0 for the vertical force at either end and
T_B, T_A for the end tensions.  The position of B_i in the cable plane
(docs/conventions.md; Eqs 1-2 when kappa = 0) is

    B_x = tau_x l0 kappa + (tau_x / w) [asinh(V_B / tau_x) - asinh(V_A / tau_x)]
    B_z = l0 (V_A + V_B) kappa / 2 + (T_B - T_A) / w

and is evaluated here as divided differences,
B_x = tau_x l0 (kappa + G), B_z = l0 (V_A + V_B) (kappa / 2 + 1 / (T_A + T_B)),
with G = [asinh(V_B/tau_x) - asinh(V_A/tau_x)] / (V_B - V_A), so that the
equations stay exact as w -> 0 (massless limit) and tau_x -> 0 (vertical
cable).  The robot statics with m = n couples these 2m equations with the n
equilibrium equations ``W_1 tau_x + W_3 tau_z = f_e`` (Eqs 5-7); it is solved
by Newton's method from the parabolic solution, batched over poses.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .._jit import njit
from ..batch import BATCH_CHUNK
from ..geometry import ChordGeometry, chord_geometry
from ..tolerances import tol
from .base import CableModel, CableState, StaticsResult, StaticsStatus, finish_statics
from .parabolic import ParabolicCable, asinhc

if TYPE_CHECKING:  # pragma: no cover
    from ..poses import Poses
    from ..robot import Robot

__all__ = [
    "CatenaryCable",
    "catenary_endpoint",
    "catenary_jacobian",
    "catenary_state",
    "catenary_given_tau_x",
    "equilibrium_columns",
]


@njit
def _asinhc_into(x, out) -> None:
    for i in range(x.shape[0]):
        out[i] = asinhc(x[i])


def _asinhc(x):
    """asinh(x) / x elementwise, continuous at 0 (the parabolic model's kernel)."""
    x = np.asarray(x, dtype=float)
    out = np.empty(x.size)
    _asinhc_into(np.ascontiguousarray(x).reshape(-1), out)
    return out.reshape(x.shape) if x.ndim else out[0]


def _divided(vb, va, tau):
    """G and H: divided differences over [V_A, V_B] of asinh(V / tau_x) and of V / T(V)."""
    tb = np.hypot(tau, vb)
    ta = np.hypot(tau, va)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        same = vb * va > 0.0
        equal = vb == va
        den = vb * ta + va * tb
        x = (vb - va) * (vb + va) / den
        g_same = _asinhc(x) * (vb + va) / den
        h_same = tau * tau * (vb + va) / (tb * ta * den)
        diff = vb - va
        g_other = (np.arcsinh(vb / tau) - np.arcsinh(va / tau)) / diff
        h_other = (vb / tb - va / ta) / diff
        g_eq = 1.0 / tb
        h_eq = tau * tau / tb**3
    g = np.where(same, g_same, np.where(equal, g_eq, g_other))
    h = np.where(same, h_same, np.where(equal, h_eq, h_other))
    return g, h, ta, tb


def catenary_endpoint(tau_x, tau_z, l0, w, compliance):
    """Position (B_x, B_z) [m] of the cable end in the cable plane (docs/conventions.md).

    Parameters
    ----------
    tau_x, tau_z
        [N] force the platform applies to the cable at B_i (tau_x >= 0).
    l0
        [m] unstrained length.
    w
        [N/m] weight per unstrained length, rho g.
    compliance
        [1/N] 1 / EA; zero for the inextensible catenary (Eqs 1-2).
    """
    va = tau_z - w * l0
    g, _, ta, tb = _divided(tau_z, va, tau_x)
    with np.errstate(invalid="ignore", over="ignore"):  # NaN where no catenary exists (tau_x = 0, span > 0)
        bx = tau_x * l0 * (compliance + g)
        bz = l0 * (va + tau_z) * (0.5 * compliance + 1.0 / (ta + tb))
    return bx, bz


def catenary_jacobian(tau_x, tau_z, l0, w, compliance):
    """Partial derivatives of (B_x, B_z) with respect to (tau_x, tau_z, l0).

    Returns the six arrays dBx/dtau_x, dBx/dtau_z, dBx/dl0, dBz/dtau_x,
    dBz/dtau_z, dBz/dl0 (the 2x3 Jacobian is symmetric in its force block).
    """
    va = tau_z - w * l0
    g, h, ta, tb = _divided(tau_z, va, tau_x)
    cross = -tau_x * l0 * (tau_z + va) / (ta * tb * (ta + tb))
    return (l0 * (compliance + g - h), cross, tau_x * (compliance + 1.0 / ta),
            cross, l0 * (compliance + h), va * (compliance + 1.0 / ta))


def catenary_state(tau_x, tau_z, l0, w, validity_weight, chord_length) -> CableState:
    """Cable state from the end force and unstrained length."""
    va = tau_z - w * l0
    ta = np.hypot(tau_x, va)
    tb = np.hypot(tau_x, tau_z)
    nan = np.full_like(tau_x, np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = tau_x / (validity_weight * chord_length)
    return CableState(tau_x=tau_x, tau_z=tau_z, tension_a=ta, tension_b=tb, tension_max=np.maximum(ta, tb),
                      length=l0, validity_ratio=ratio, sag=nan, chord_force=nan)


def _start_from_parabolic(robot: Robot, poses: Poses, fe: np.ndarray, compliance: np.ndarray):
    """Parabolic solution (Eq 26, Eq 17, Section V.D), with l0 shortened by the mean stretch."""
    para = ParabolicCable().square_statics(robot, poses, fe)
    c = para.cables
    tau = np.maximum(c.tau_x, 0.0)
    mean_tension = 0.5 * (c.tension_a + c.tension_b)
    l0 = c.length / (1.0 + compliance * mean_tension)
    return para, tau, c.tau_z.copy(), l0


def equilibrium_columns(robot: Robot, geom: ChordGeometry):
    """W_1 and W_3 of Eq 5, (P, n, m) each: the wrenches of a unit tau_x and of a unit tau_z.

    Eq 7 reads ``W_1 tau_x + W_3 tau_z = f_e``.  For a vertical cable the
    column of tau_x uses the fixed x axis (its tau_x is zero).
    """
    rows = list(robot.wrench_rows)
    q1 = geom.direction
    z = np.zeros_like(q1)
    z[..., 2] = 1.0
    w1 = np.concatenate([q1, np.cross(geom.arm, q1)], axis=-1)[..., rows]
    w3 = np.concatenate([z, np.cross(geom.arm, z)], axis=-1)[..., rows]
    return np.swapaxes(w1, -1, -2), np.swapaxes(w3, -1, -2)


def _square_newton(geom: ChordGeometry, W1, W3, fe, tau, vz, l0, w, kappa):
    """Newton's method on the 3m x 3m system, scaled, with projection and backtracking.

    Unknowns are scaled by a force scale S per pose (tau_x, tau_z) and by the
    chord (l0); residuals are the endpoint errors over the chord and the
    equilibrium error over S.  Returns tau_x, tau_z, l0, the final relative
    residual and the iteration count per pose.
    """
    P, m = tau.shape
    L = geom.length
    S = np.maximum(np.abs(fe).max(-1), (w * L).sum(-1))[:, None]
    x = np.concatenate([tau / S, vz / S, l0 / L], axis=1)

    def unpack(x, rows):
        return x[:, :m] * S[rows], x[:, m:2 * m] * S[rows], x[:, 2 * m:] * L[rows]

    def residual(x, rows):
        t, v, l = unpack(x, rows)
        bx, bz = catenary_endpoint(t, v, l, w, kappa)
        eq = np.einsum("pnm,pm->pn", W1[rows], t) + np.einsum("pnm,pm->pn", W3[rows], v) - fe[rows]
        r = np.concatenate([(bx - geom.span[rows]) / L[rows], (bz - geom.rise[rows]) / L[rows],
                            eq / S[rows]], axis=1)
        f = np.abs(r).max(-1)
        return r, np.where(np.isfinite(f), f, np.inf)

    everything = np.arange(P)
    r, f = residual(x, everything)
    iters = np.zeros(P, dtype=int)
    live = np.ones(P, dtype=bool)
    idx = np.arange(m)
    for _ in range(tol.newton_max_iter):
        act = np.flatnonzero(live & (f > tol.newton_rtol))
        if act.size == 0:
            break
        t, v, l = unpack(x[act], act)
        jx_t, jx_v, jx_l, jz_t, jz_v, jz_l = catenary_jacobian(t, v, l, w, kappa)
        Sa, La = S[act], L[act]
        J = np.zeros((act.size, 3 * m, 3 * m))
        J[:, idx, idx] = jx_t * Sa / La
        J[:, idx, m + idx] = jx_v * Sa / La
        J[:, idx, 2 * m + idx] = jx_l
        J[:, m + idx, idx] = jz_t * Sa / La
        J[:, m + idx, m + idx] = jz_v * Sa / La
        J[:, m + idx, 2 * m + idx] = jz_l
        J[:, 2 * m:, :m] = W1[act]
        J[:, 2 * m:, m:2 * m] = W3[act]
        rhs = -r[act]
        bad = ~(np.all(np.isfinite(J), axis=(1, 2)) & np.all(np.isfinite(rhs), axis=1))
        J[bad] = np.eye(3 * m)
        rhs[bad] = 0.0
        try:
            dx = np.linalg.solve(J, rhs[..., None])[..., 0]
        except np.linalg.LinAlgError:
            dx = np.einsum("pij,pj->pi", np.linalg.pinv(J), rhs)
        iters[act] += 1
        live[act[bad]] = False
        # Backtracking on the largest residual, keeping tau_x >= 0 and l0 > 0.
        alpha = np.ones(act.size)
        pending = ~bad
        for _ in range(16):
            k = np.flatnonzero(pending)
            if k.size == 0:
                break
            rows = act[k]
            trial = x[rows] + alpha[k, None] * dx[k]
            trial[:, :m] = np.maximum(trial[:, :m], 0.0)
            trial[:, 2 * m:] = np.maximum(trial[:, 2 * m:], 1e-3 * x[rows, 2 * m:])
            rt, ft = residual(trial, rows)
            good = ft < f[rows]
            x[rows[good]], r[rows[good]], f[rows[good]] = trial[good], rt[good], ft[good]
            pending[k[good]] = False
            alpha[k[~good]] *= 0.5
        live[act[pending]] = False  # no decrease along the Newton direction: stalled
    t, v, l = unpack(x, everything)
    return t, v, l, f, iters


class CatenaryCable(CableModel):
    """The inextensible catenary (Eqs 1-4): heavy, sagging, rigid cables."""

    name = "catenary"
    #: the Newton solve's work arrays are several times the result: a chunk at a time
    batch_chunk = BATCH_CHUNK

    def compliance(self, robot: Robot) -> np.ndarray:
        """[1/N] 1 / EA of each cable (zero: inextensible)."""
        return np.zeros(robot.m)

    def square_statics(self, robot: Robot, poses: Poses, external_wrench: np.ndarray) -> StaticsResult:
        """The coupled statics (Eqs 4-7 or their elastic form), by Newton's
        method from the parabolic solution; status per pose.
        """
        kappa = self.compliance(robot)
        para, tau0, vz0, l00 = _start_from_parabolic(robot, poses, external_wrench, kappa)
        P, m = tau0.shape
        status = np.full(P, StaticsStatus.OK, dtype=np.int8)
        # singular, or a non-finite pose or wrench (invalid): no start, nothing to solve
        unsolved = (para.status == StaticsStatus.SINGULAR) | (para.status == StaticsStatus.INVALID)
        status[unsolved] = para.status[unsolved]
        go = np.flatnonzero(~unsolved)
        w = robot.weight_per_length
        tau = np.full((P, m), np.nan)
        vz = np.full((P, m), np.nan)
        l0 = np.full((P, m), np.nan)
        resid = np.full(P, np.nan)
        iters = np.zeros(P, dtype=int)
        if go.size:
            sub = poses[go]
            geom = chord_geometry(robot, sub)
            W1, W3 = equilibrium_columns(robot, geom)
            t, v, l, f, it = _square_newton(geom, W1, W3, external_wrench[go], tau0[go], vz0[go], l00[go],
                                               w, kappa)
            tau[go], vz[go], l0[go], resid[go], iters[go] = t, v, l, f, it
            converged = f <= tol.newton_accept
            was_slack = para.status[go] == StaticsStatus.SLACK
            at_zero = np.any((t <= 0.0) & (geom.span > tol.coincide), axis=1)
            failed = ~converged
            status[go[failed & (was_slack | at_zero)]] = StaticsStatus.SLACK
            status[go[failed & ~(was_slack | at_zero)]] = StaticsStatus.NOT_CONVERGED
        chord = chord_geometry(robot, poses).length
        with np.errstate(invalid="ignore", over="ignore"):
            state = catenary_state(tau, vz, l0, w, robot.weight_per_length, chord)
        return finish_statics(self.name, poses, external_wrench, status, state, resid, iters, tol.newton_accept,
                              keep_slack=False)


def catenary_given_tau_x(geometry: ChordGeometry, tau_x: np.ndarray, w: np.ndarray, compliance: np.ndarray,
                         tau_z0: np.ndarray, l00: np.ndarray, max_iter: int | None = None):
    """The catenary through A_i and B_i that carries a given tau_x, per cable.

    Solves the two endpoint equations (Eqs 1-2, or their elastic form in
    docs/conventions.md) for (tau_z, l0) by a damped Newton method, batched over every
    cable of every pose; used to check a tension distribution computed with
    the parabolic model a posteriori.

    Parameters
    ----------
    geometry
        Chords of the P poses (m cables).
    tau_x
        [N] horizontal forces (P, m), >= 0.
    w
        [N/m] weight per unstrained length rho g, (m,).
    compliance
        [1/N] 1 / EA, (m,); zero for the inextensible catenary.
    tau_z0, l00
        [N], [m] starting point (P, m), e.g. the parabolic tau_z (Eq 17) and
        length (Section V.D).
    max_iter
        Iteration cap; default ``tol.newton_max_iter``.

    Returns
    -------
    tau_z, l0 : ndarray (P, m)
        [N], [m].  A vertical cable (zero span) has tau_x = 0 and its
        geometry fixes only l0: its tau_z is kept at ``tau_z0``.
    residual : ndarray (P, m)
        max(|B_x - span|, |B_z - rise|) / L at the returned point; at most
        ``tol.newton_rtol`` where the solve converged (inf for non-finite
        input).
    """
    shape = geometry.length.shape

    def flat(a):
        return np.array(np.broadcast_to(np.asarray(a, dtype=float), shape)).ravel()

    L, span, rise = flat(geometry.length), flat(geometry.span), flat(geometry.rise)
    tau, w, kappa = flat(tau_x), flat(w), flat(compliance)
    v, l = flat(tau_z0), flat(l00)

    def misfit(k, vk, lk):
        bx, bz = catenary_endpoint(tau[k], vk, lk, w[k], kappa[k])
        ex, ez = bx - span[k], bz - rise[k]
        f = np.maximum(np.abs(ex), np.abs(ez)) / L[k]
        return ex, ez, np.where(np.isnan(f), np.inf, f)

    ex, ez, res = misfit(slice(None), v, l)
    res[~(tau >= 0.0)] = np.inf  # a pushing (or undefined) force has no catenary
    live = np.isfinite(res)
    for _ in range(tol.newton_max_iter if max_iter is None else max_iter):
        k = np.flatnonzero(live & (res > tol.newton_rtol))
        if k.size == 0:
            break
        vk, lk, tk = v[k], l[k], tau[k]
        _, jx_v, jx_l, _, jz_v, jz_l = catenary_jacobian(tk, vk, lk, w[k], kappa[k])
        det = jx_v * jz_l - jx_l * jz_v
        with np.errstate(divide="ignore", invalid="ignore"):
            dv = np.where(tk > 0.0, -(jz_l * ex[k] - jx_l * ez[k]) / det, 0.0)
            dl = np.where(tk > 0.0, -(-jz_v * ex[k] + jx_v * ez[k]) / det, -ez[k] / jz_l)
            # Keep l0 positive: at most halve it in one step.
            alpha = np.where(dl < 0.0, np.minimum(1.0, -0.5 * lk / dl), 1.0)
        pending = np.isfinite(dv) & np.isfinite(dl)
        for _ in range(30):  # backtracking: take the first step that lowers the misfit
            j = np.flatnonzero(pending)
            if j.size == 0:
                break
            vt, lt = vk[j] + alpha[j] * dv[j], lk[j] + alpha[j] * dl[j]
            ext, ezt, rt = misfit(k[j], vt, lt)
            better = rt < res[k[j]]
            acc = k[j[better]]
            v[acc], l[acc], ex[acc], ez[acc], res[acc] = vt[better], lt[better], ext[better], ezt[better], rt[better]
            pending[j[better]] = False
            alpha[j[~better]] *= 0.5
        # No finite step, or no decrease along it: this cable cannot improve.
        live[k[~(np.isfinite(dv) & np.isfinite(dl)) | pending]] = False
    return v.reshape(shape), l.reshape(shape), res.reshape(shape)
