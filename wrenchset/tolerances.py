"""One place for the numerical tolerances used across wrenchset.

Change them on the shared object, ``wrenchset.tol``, rather than passing
literals around::

    import wrenchset
    wrenchset.tol.newton_rtol = 1e-13
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Tolerances", "tol"]


@dataclass
class Tolerances:
    """Numerical tolerances.

    Attributes
    ----------
    coincide : float
        [m] Two points closer than this are the same point (an attachment
        on its anchor, coincident anchors).
    singular : float
        A square wrench matrix whose column-normalised determinant
        (Hadamard ratio, in [0, 1]) is below this is singular.
    newton_rtol : float
        Relative tolerance of the catenary Newton solves: geometric residual
        relative to the chord length, equilibrium residual relative to the
        wrench scale.
    newton_accept : float
        A catenary statics whose final scaled residual (as for
        ``newton_rtol``) is at most this is a solution (status ``ok``); above
        it the pose is ``not-converged`` (or ``slack``).  Looser than
        ``newton_rtol``, which Newton aims at, so that a pose stopped by the
        iteration cap a step short of it still counts when it is accurate.
    newton_max_iter : int
        Iteration cap of the catenary Newton solves.
    flat : float
        Relative size below which a 3-D set is flat or a direction vanishes
        in the wrench-set meshes: an inscribed ball smaller than ``flat``
        times the set's size, a cross product smaller than ``flat`` times
        the product of its factors' norms.  The exact polytopes of
        :mod:`wrenchset.aws` use it for their rank tests too: parallel
        generators, a flat zonotope, a subset of generators spanning no
        facet.
    parallel : float
        Unit generators of a zonotope that differ (up to sign) by at most
        this are merged into one.  Ten times ``flat``, so that two
        generators are either merged or far enough from parallel for the
        rank tests at ``flat`` to treat them as independent, never both.
    membership : float
        Relative slack of the wrench-set membership and feasibility tests: a
        required set is inside an available wrench set when no facet is
        violated by more than ``membership`` times the set's size
        (``|centre| + sum_i |generator_i|`` in the scaled wrench space).
    distribution_feasibility : float
        Relative slack of the tension-distribution bounds: a chord force
        beyond its bound by less than this times the pose's force scale
        (the largest finite bound) counts as within it.
    distribution_pivot : float
        The min-norm objective restricted to the equilibrium solutions is
        singular when a Cholesky pivot falls below this times the largest
        diagonal entry (vertical cables whose forces it does not determine).
    distribution_max_iter : int
        Iteration cap of the native tension-distribution active-set solver.
    distribution_active : float
        A chord force within this times its upper bound of a bound counts as
        at that bound in the reported active set of the general-purpose
        (cvxpy, qpsolvers) backends, whose interior-point solvers stop just
        inside the bounds.
    solver_accuracy : float
        Absolute and relative tolerance asked of those solvers (on forces
        scaled to order one).
    residual_accept : float
        The largest relative equilibrium residual (Eq 22, over the largest
        term of the balance) of a pose reported ``ok`` by the linear statics
        or ``optimal`` by a tension distribution; a larger one, or any
        non-finite force, makes the pose fail with its reason.  Far above
        the solvers' accuracy, so that only a solution that does not balance
        the platform is refused.
    """

    coincide: float = 1e-9
    singular: float = 1e-12
    newton_rtol: float = 1e-12
    newton_accept: float = 1e-10
    newton_max_iter: int = 60
    flat: float = 1e-9
    parallel: float = 1e-8
    membership: float = 1e-9
    distribution_feasibility: float = 1e-11
    distribution_pivot: float = 1e-12
    distribution_max_iter: int = 200
    distribution_active: float = 1e-7
    solver_accuracy: float = 1e-10
    residual_accept: float = 1e-6


tol = Tolerances()
