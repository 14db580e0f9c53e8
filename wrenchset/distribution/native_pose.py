"""The native tension distribution at one pose per call, for planning code.

:class:`PoseSolver` packs the robot once (:func:`pack_model`), allocates its
work buffers once (:func:`pose_work`) and runs the compiled single-pose kernel
:func:`solve_pose_into`, which is the batch kernel
(:func:`~wrenchset.distribution.native_kernel.solve_block`) inlined for one
pose: the same arithmetic, the same results to the bit.
"""

from __future__ import annotations

import numpy as np

from .._jit import bound_call, njit
from ..bounds import model_limits, validity_factor
from ..exceptions import DistributionError, short_repr
from ..pose_core import finite_pose_and_wrench
from ..poses import real_array
from ..robot import Robot
from ..tolerances import tol
from .native_kernel import BAD_INPUT, NativeStatus, solve_one_block
from .native_layout import MODEL_TAIL, TAIL, borrowed_view, carve_work, model_arrays, model_size, tail_index, work_sizes
from .validation import check_redundant, min_norm_reference, min_norm_weights

__all__ = ["NATIVE_OBJECTIVES", "PoseSolver", "objective_code", "pack_model", "pose_buffers", "robot_arrays",
           "solve_pose_into", "tolerances"]

#: Objectives of the native solver and their kernel codes.
NATIVE_OBJECTIVES: dict[str, int] = {"min-norm": 0, "min-sum": 1}


def objective_code(objective: str) -> int:
    """The kernel code of a native objective; :class:`~wrenchset.exceptions.DistributionError` for another."""
    try:
        return NATIVE_OBJECTIVES[objective]
    except KeyError:
        raise DistributionError(f"the native solver handles objective {' or '.join(map(repr, NATIVE_OBJECTIVES))}, "
                                f"not {objective!r}: use solver='cvxpy' or 'qpsolvers:...' for it") from None


def robot_arrays(robot: Robot) -> tuple[np.ndarray, ...]:
    """anchors, attachments (m, 3) [m], rho g, tension_min, tension_max (m,) [N/m, N, N], as the kernels take them."""
    return (np.ascontiguousarray(robot.anchors, dtype=float), np.ascontiguousarray(robot.attachments, dtype=float),
            np.ascontiguousarray(robot.weight_per_length, dtype=float),
            np.ascontiguousarray(robot.tension_min, dtype=float),
            np.ascontiguousarray(robot.tension_max, dtype=float))


def tolerances() -> tuple[float, float, float, int, float]:
    """(feasibility, pivot, singular, iteration cap, accepted residual) of the native solver, from ``tol``."""
    return (float(tol.distribution_feasibility), float(tol.distribution_pivot), float(tol.singular),
            int(tol.distribution_max_iter), float(tol.residual_accept))


def pack_model(robot: Robot, objective: int, weights: np.ndarray, reference: np.ndarray, validity_k: float,
               weight: float) -> np.ndarray:
    """Everything :func:`solve_pose_into` needs of a robot, in one float64 array (the layout of
    :mod:`wrenchset.distribution.native_layout`): the robot's arrays, the min-norm ``weights`` and
    ``reference`` (m,) [N, NaN: the middle of the bounds], then the scalars of ``MODEL_TAIL``.
    """
    anchors, attachments, w, tension_min, tension_max = robot_arrays(robot)
    feasibility, pivot, singular, max_iter, accept = tolerances()
    k, q = model_limits(robot, validity_k)
    tail = {"weight": weight, "validity_k": k, "objective": objective, "feasibility": feasibility, "pivot": pivot,
            "singular": singular, "max_iter": max_iter, "sag_q": q, "accept": accept}
    model = np.concatenate([anchors.ravel(), attachments.ravel(), w, tension_min, tension_max, weights, reference,
                            np.asarray(robot.center_of_mass, dtype=float), [tail[name] for name in MODEL_TAIL]])
    assert model.shape == (model_size(robot.m),)
    return model


#: Leading entries of the one-pose buffers: of the float64 one, info (5) and the residual (1), then
#: the chord forces and tau_x (2 m) and the packed model; of the int64 one, m, n, the status, code,
#: cable and iterations, then the wrench rows (n).
_FLOAT_HEAD, _INT_HEAD = 6, 6
_TAIL_LENGTH = len(MODEL_TAIL)


def pose_buffers(robot: Robot, model: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The three buffers of :func:`solve_pose_into` for ``robot`` and its packed ``model``.

    float64: info (5: status, code, cable, iterations, relative residual), the
    residual, the chord forces and tau_x (2 m), the packed model, then the
    work floats of one lane; int64: m, n, status, code, cable, iterations, the
    wrench rows (n), then the work ints; int8: the active bounds (m), then the
    work bytes (:mod:`wrenchset.distribution.native_layout`).  One call passes
    these three (and the pose and wrench) rather than some forty arrays,
    because each array passed from Python costs the call its unboxing.
    """
    m, n = robot.m, robot.n
    floats, ints, bytes_ = work_sizes(m, n, 1)
    fbuf = np.zeros(_FLOAT_HEAD + 2 * m + model.shape[0] + floats)
    fbuf[_FLOAT_HEAD + 2 * m:_FLOAT_HEAD + 2 * m + model.shape[0]] = model
    ibuf = np.zeros(_INT_HEAD + n + ints, dtype=np.int64)
    ibuf[0], ibuf[1] = m, n
    ibuf[_INT_HEAD:_INT_HEAD + n] = robot.wrench_rows
    return fbuf, ibuf, np.zeros(m + bytes_, dtype=np.int8)


@njit
def solve_pose_into(pose, wrench, fbuf, ibuf, bbuf):
    """The single-pose entry point for planning code: compiled, allocation-free.

    Parameters
    ----------
    pose : float64 (6,)
        [m, rad] x, y, z, roll, pitch, yaw of the platform.
    wrench : float64 (n,)
        [N, N m] wrench applied at O_B besides gravity, the robot's rows of
        [F; M] (:attr:`~wrenchset.robot.Robot.wrench_rows`).
    fbuf, ibuf, bbuf : float64, int64, int8
        The buffers of :func:`pose_buffers`: the packed model (the robot,
        objective and tolerances of :func:`pack_model`; the gravity of
        platform and payload, ``[0, 0, -weight]`` at ``Q com``, is added to
        ``wrench``) and the work arrays in, and out: the chord forces t [N]
        and tau_x [N] (NaN unless the status is optimal), the active bounds
        (-1 / 0 / +1: at the lower bound / free / at the upper bound) and
        info (status, code, cable, iterations and the relative residual).

    The arrays of the solve are views of these five arguments that count no
    reference (:data:`~wrenchset.distribution.native_layout.borrowed_view`):
    the caller holds them for the whole call.

    Returns
    -------
    int
        The status, a :class:`~wrenchset.distribution.native_kernel.NativeStatus`
        code, or -1 (nothing written) when the pose or the wrench has a
        non-finite value.
    """
    if not finite_pose_and_wrench(pose, wrench):
        return BAD_INPUT
    m, n = ibuf[0], ibuf[1]
    info, residual = borrowed_view(fbuf, 0, (5,)), borrowed_view(fbuf, 5, (1,))
    out = borrowed_view(fbuf, _FLOAT_HEAD, (2, m))
    model = fbuf[_FLOAT_HEAD + 2 * m:]
    anchors, attachments, w, tension_min, tension_max, weights, ref, com, o = model_arrays(model, m)
    work_floats = model[o + _TAIL_LENGTH:]
    status, code = borrowed_view(ibuf, 2, (1,)), borrowed_view(ibuf, 3, (1,))
    cable, iterations = borrowed_view(ibuf, 4, (1,)), borrowed_view(ibuf, 5, (1,))
    rows = borrowed_view(ibuf, _INT_HEAD, (n,))
    work_ints = ibuf[_INT_HEAD + n:]
    active = borrowed_view(bbuf, 0, (1, m))
    work_bytes = bbuf[m:]
    no_geometry, no_state = borrowed_view(residual, 0, (0, m)), borrowed_view(residual, 0, (9, 0, m))
    position, rpy, fe = borrowed_view(pose, 0, (1, 3)), borrowed_view(pose, 3, (1, 3)), borrowed_view(wrench, 0, (1, n))
    t_out, tau_out = borrowed_view(out, 0, (1, m)), borrowed_view(out, m, (1, m))
    solve_one_block(0, 1, position, rpy, fe,
                    model[o + TAIL.weight], com, (anchors, attachments, w, tension_min, tension_max, w),
                    (model[o + TAIL.validity_k], model[o + TAIL.sag_q]), rows, int(model[o + TAIL.objective]),
                    weights, borrowed_view(ref, 0, (1, m)),
                    (model[o + TAIL.feasibility], model[o + TAIL.pivot], model[o + TAIL.singular],
                     int(model[o + TAIL.max_iter]), model[o + TAIL.accept]),
                    carve_work(work_floats, work_ints, work_bytes, m, n, 1)[0],
                    (t_out, tau_out, status, code, cable, active, iterations, residual),
                    (no_geometry, no_geometry, no_geometry, no_state, no_geometry), ((), (), (0,)))
    info[0] = status[0]
    info[1] = code[0]
    info[2] = cable[0]
    info[3] = iterations[0]
    info[4] = residual[0]
    return status[0]


class PoseSolver:
    """The native distribution at one pose per call, with little overhead.

    Built once for a robot and an objective; each :meth:`solve` runs the
    compiled single-pose kernel :func:`solve_pose_into` (W_u, f_cab and the
    bounds included) and writes into buffers owned by the object:
    ``chord_force`` and ``tau_x`` (m,) [N], ``active`` (m,) int8 and
    ``info`` (status, code, cable, iterations, residual).  They are
    overwritten by the next call: copy what you keep.

    Parameters
    ----------
    robot
        A robot with m >= n cables.
    objective, weights, validity
        As in :func:`~wrenchset.distribution.native.solve_native`.
    reference : array_like (m,), optional
        [N] min-norm reference on tau_x (default the middle of the bounds).
    payload : float, optional
        [kg] payload carried at the centre of mass (default the robot's
        minimal payload); change it with :meth:`set_payload`.

    Examples
    --------
    >>> solver = PoseSolver(robot)                        # doctest: +SKIP
    >>> solver.solve(np.array([0., 0., 10., 0., 0., 0.]))  # doctest: +SKIP
    0
    >>> solver.tau_x                                       # doctest: +SKIP
    """

    def __init__(self, robot: Robot, objective: str = "min-norm", *, weights=None, reference=None,
                 validity: bool | float = False, payload: float | None = None):
        check_redundant(robot)
        self.robot = robot
        self.objective = objective
        m, n = robot.m, robot.n
        ref = min_norm_reference(robot, reference, 1)[0].copy()
        model = pack_model(robot, objective_code(objective), min_norm_weights(robot, weights), ref,
                           validity_factor(validity), 0.0)
        fbuf, ibuf, bbuf = pose_buffers(robot, model)
        self._buffers = (fbuf, ibuf, bbuf)
        self.info = fbuf[:5]
        self._out = fbuf[_FLOAT_HEAD:_FLOAT_HEAD + 2 * m].reshape(2, m)
        self.chord_force = self._out[0]
        self.tau_x = self._out[1]
        self.active = bbuf[:m]
        self._model = fbuf[_FLOAT_HEAD + 2 * m:_FLOAT_HEAD + 2 * m + model.shape[0]]
        self._weight_at = tail_index(m, "weight")
        self._zero_wrench = np.zeros(n)
        self._pose = np.zeros(6)
        self._rows = list(robot.wrench_rows)
        self.set_payload(robot.payload_min if payload is None else payload)
        self._call = self._compiled_call()

    def _compiled_call(self):
        """The compiled :func:`solve_pose_into` for this object's argument types, called
        without numba's type dispatch (a float64 C-contiguous pose and wrench: see
        :meth:`_as_pose` and :meth:`_as_wrench`).
        """
        return bound_call(solve_pose_into, (self._pose, self._zero_wrench, *self._buffers))

    def set_payload(self, payload: float) -> None:
        """[kg] the payload carried from the next :meth:`solve` on."""
        mp = float(real_array(payload, "payload", DistributionError)) if np.ndim(payload) == 0 else np.nan
        if not (np.isfinite(mp) and mp >= 0):
            raise DistributionError(f"payload: expected a mass >= 0 [kg], got {short_repr(payload)}")
        self._model[self._weight_at] = (self.robot.mass + mp) * self.robot.gravity

    def solve(self, pose: np.ndarray, wrench: np.ndarray | None = None) -> int:
        """Distribution at one pose; returns the :class:`~wrenchset.distribution.native_kernel.NativeStatus` code.

        Parameters
        ----------
        pose : ndarray (6,) or (3,)
            [m, rad] x, y, z and optionally roll, pitch, yaw (float64).
        wrench : ndarray (6,) or (n,), optional
            [N, N m] wrench applied at O_B besides gravity.
        """
        pose = self._as_pose(pose)
        w = self._zero_wrench if wrench is None else self._as_wrench(wrench)
        fbuf, ibuf, bbuf = self._buffers
        status = self._call(pose, w, fbuf, ibuf, bbuf)
        if status < 0:
            raise DistributionError(f"pose {pose.tolist()} or wrench {w.tolist()}: non-finite value")
        return status

    @property
    def status(self) -> NativeStatus:
        """Status of the last :meth:`solve`."""
        return NativeStatus(int(self.info[0]))

    def _as_pose(self, pose) -> np.ndarray:
        if (type(pose) is np.ndarray and pose.shape == (6,) and pose.dtype == np.float64
                and pose.flags.c_contiguous and pose.flags.writeable):
            return pose  # the compiled call checks that it is finite
        p = np.asarray(pose, dtype=float).ravel()
        if p.shape not in ((3,), (6,)):
            raise DistributionError("pose: expected 3 or 6 finite numbers (x, y, z [, roll, pitch, yaw]), got "
                                    f"{short_repr(pose)}")
        self._pose[:] = 0.0
        self._pose[: p.shape[0]] = p
        return self._pose

    def _as_wrench(self, wrench) -> np.ndarray:
        n = self.robot.n
        w = np.asarray(wrench, dtype=float)
        if w.shape == (6,) and n != 6:
            w = w[self._rows]
        if w.shape != (n,):
            raise DistributionError(f"wrench: expected 6 or {n} finite numbers [N, N m], got {short_repr(wrench)}")
        return np.require(w, np.float64, ("C", "W"))  # the types the compiled call was bound to
