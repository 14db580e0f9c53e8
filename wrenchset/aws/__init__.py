"""The available wrench set: exact polytopes, wrench feasibility, capacity margin.

With parabolic heavy cables the available wrench set (AWS) of a pose is the
zonotope ``f_cab + W_x [tau_x,min, tau_x,max]`` (Eq 22).  This package gives

* :func:`available_wrench_set`: one pose's AWS with every facet (hyperplane
  shifting), every vertex and their incidence, membership and margin;
* :func:`required_wrench_set` and :class:`RequiredWrenchSet`: what must be
  balanced (a point, a box, a hull of wrenches, the robot's default);
* :func:`capacity_margin`: the signed distance from the required set to the
  AWS boundary and its feasibility, batched over poses in one compiled
  kernel;
* :func:`worst_required_wrench`: the required wrench on which the margin is
  reached;
* :class:`Zonotope`: the robot-free polytope underneath, and
  :func:`chebyshev_center`, the largest ball inside a polytope of halfspaces;
* meshes of the AWS for people (:mod:`wrenchset.aws.mesh`).

See ``docs/aws.md``.
"""

from __future__ import annotations

from . import mesh as _mesh
from .available import AvailableWrenchSet, available_wrench_set, characteristic_length_for, wrench_scale
from .margin import MarginResult, MarginStatus, capacity_margin
from .mesh import *  # noqa: F401,F403 - its own __all__
from .polytope import chebyshev_center
from .required import RequiredWrenchSet, as_required, required_wrench_set, worst_required_wrench
from .zonotope import Zonotope

__all__ = [
    "AvailableWrenchSet",
    "MarginResult",
    "MarginStatus",
    "RequiredWrenchSet",
    "Zonotope",
    "as_required",
    "available_wrench_set",
    "capacity_margin",
    "characteristic_length_for",
    "chebyshev_center",
    "required_wrench_set",
    "worst_required_wrench",
    "wrench_scale",
    *_mesh.__all__,
]
