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
    newton_max_iter : int
        Iteration cap of the catenary Newton solves.
    """

    coincide: float = 1e-9
    singular: float = 1e-12
    newton_rtol: float = 1e-12
    newton_max_iter: int = 60


tol = Tolerances()
