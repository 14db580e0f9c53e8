"""Capacity margin and wrench feasibility, batched over poses.

The capacity margin of a pose is the signed distance from the required
wrench set R to the boundary of the available wrench set, positive when R is
inside:

    margin = min_j (offset_j - h_R(normal_j)),

over the AWS facets, unit normals in the scaled wrench space (moments
divided by a characteristic length, see :mod:`wrenchset.aws.available`),
h_R the support function of R.  Inside, it is the radius of the largest
ball (in that space) that can be added to every required wrench; outside, it
is minus the largest violation of a facet inequality, a lower bound on the
distance from the farthest required wrench to the AWS.

The batch is one compiled kernel (:func:`wrenchset.aws.margin_kernel.margin_kernel`):
per pose it builds the geometry, the unit-chord wrench matrix, f_cab and the
chord-force bounds, then enumerates the facets from the wrench matrix itself;
nothing of size (P, m, ...) is stored.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import status as codes
from ..bounds import model_limits, validity_factor
from ..exceptions import WrenchError
from ..parallel import run_batch
from ..poses import Poses, as_poses
from ..robot import Robot
from ..statics import require_in_plane
from ..status import PoseStatus
from ..tolerances import tol
from .available import available_wrench_set, characteristic_length_for, wrench_scale
from .margin_kernel import EMPTY, FLAT, OK, margin_kernel
from .required import as_required
from .zonotope import index_sets

__all__ = ["MarginResult", "MarginStatus", "capacity_margin"]

class MarginStatus(PoseStatus):
    """How the margin of a pose was obtained."""

    #: the AWS is full-dimensional: facets from the compiled kernel.
    OK = OK
    #: some cable has no feasible force: the AWS is empty, margin -inf.
    EMPTY = EMPTY
    #: the AWS is flat (rank-deficient W_u): margin <= 0 from the exact polytope.
    FLAT = FLAT
    #: the pose has a non-finite value: no margin (NaN), not feasible.
    INVALID = codes.INVALID


@dataclass(frozen=True, eq=False)
class MarginResult:
    """Capacity margins of P poses.

    Attributes
    ----------
    margin : ndarray (P,)
        [N] signed scaled distance from the required set to the AWS boundary,
        positive inside; -inf where the AWS is empty.
    feasible : ndarray (P,) bool
        The required set lies in the AWS (``margin >= -tol.membership`` times
        the AWS size).
    status : ndarray (P,) int8
        :class:`MarginStatus` per pose.
    characteristic_length : float
        [m] the length moments were divided by.
    """

    margin: np.ndarray
    feasible: np.ndarray
    status: np.ndarray
    characteristic_length: float

    def __len__(self) -> int:
        return self.margin.shape[0]


def capacity_margin(robot: Robot, poses: Poses | np.ndarray, required=None, *, rpy=None,
                    characteristic_length: float | None = None, validity: bool | float = False,
                    k: float | None = None) -> MarginResult:
    """Capacity margin of a required wrench set at every pose, batched.

    Parameters
    ----------
    robot
    poses : Poses or array_like (P, 3)
        The poses (positions [m], with ``rpy`` [rad] when not a Poses).
    required : RequiredWrenchSet or array_like (6,) or (n,), optional
        The wrenches to balance; default :func:`~wrenchset.aws.required_wrench_set`
        (gravity of platform and every payload of the range, plus the robot
        file's disturbance box and required wrenches).
    characteristic_length : float, optional
        [m] moments are divided by it; default the platform radius max |b_i|
        (1 m when every b_i is 0).
    validity
        Bound the forces by Eq 13 too (tau_x >= k rho g L; ``True``: k = 1;
        a number: k).
    k
        Deprecated: the factor of Eq 13 with ``validity=True``; pass
        ``validity=k`` instead.

    Returns
    -------
    MarginResult
        A pose with a non-finite value gets status ``invalid`` and a NaN
        margin; the others are not affected.

    Raises
    ------
    PoseError
        Bad poses; a pose of a planar robot off its plane
        (:func:`~wrenchset.statics.require_in_plane`).
    """
    poses = as_poses(poses, rpy)
    require_in_plane(robot, poses)
    R = as_required(robot, required)
    ell = characteristic_length_for(robot, characteristic_length)
    n, m = robot.n, robot.m
    factor = validity_factor(validity, k, WrenchError)
    kk = model_limits(robot, factor)
    rows = np.array(robot.wrench_rows, dtype=np.int64)
    sets = index_sets(m, n)
    margin, status, size = _run(robot, poses, R, ell, kk, rows, sets)
    feasible = margin >= -tol.membership * size
    bad = ~poses.finite
    status[bad], margin[bad], feasible[bad] = MarginStatus.INVALID, np.nan, False
    for p in np.flatnonzero(status == FLAT):
        aws = available_wrench_set(robot, poses.position[p], poses.rpy[p], validity=factor,
                                   characteristic_length=ell)
        margin[p] = aws.margin(R)
        feasible[p] = aws.feasible(R)
    return MarginResult(margin, feasible, status, ell)


def _run(robot: Robot, poses: Poses, R, ell: float, kk: tuple[float, float], rows: np.ndarray,
         sets) -> tuple[np.ndarray, ...]:
    P = len(poses)
    margin, status, size = np.empty(P), np.zeros(P, dtype=np.int8), np.empty(P)
    # a pose is C(m, n - 1) hyperplanes: small batches run on one thread, weighed in units of 16 of them
    run_batch(margin_kernel, P, np.ascontiguousarray(poses.position), np.ascontiguousarray(poses.rpy), robot.anchors,
              robot.attachments, np.ascontiguousarray(robot.weight_per_length, dtype=float),
              np.ascontiguousarray(robot.tension_min, dtype=float),
              np.ascontiguousarray(robot.tension_max, dtype=float), kk, rows, wrench_scale(robot, ell), *sets,
              *kernel_required(R), tol.flat, margin, status, size,
              cost=max(1, math.comb(robot.m, robot.n - 1) // 16))
    return margin, status, size


def kernel_required(R) -> tuple[np.ndarray, ...]:
    """The required set as :func:`~wrenchset.aws.margin_kernel.margin_kernel` takes it:
    centre (n,), generators (k, n), vertices (v, n), box half-widths (n,),
    force centre (3,), force generators (j, 3) and force point (3,).

    Generators along one wrench axis (the sides of a disturbance box) are
    summed per axis into the box: the kernel takes them through the normal's
    components, for free, instead of as columns of its tableau.
    """
    G = np.asarray(R.generators, dtype=float)
    single = np.count_nonzero(G, axis=0) == 1
    box = np.abs(G[:, single]).sum(axis=1)
    return (np.ascontiguousarray(R.centre, dtype=float), np.ascontiguousarray(G[:, ~single].T),
            np.ascontiguousarray(R.vertices, dtype=float), box,
            np.ascontiguousarray(R.force_centre, dtype=float), np.ascontiguousarray(R.force_generators.T, dtype=float),
            np.ascontiguousarray(R.force_point, dtype=float))
