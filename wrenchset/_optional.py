"""The optional extras of wrenchset and the packages they install.

``pip install wrenchset`` installs what it takes to load a robot, solve the
statics, distribute tensions (native, cvxpy with Clarabel or OSQP, qpsolvers)
and compute available wrench sets.  The rest comes with extras, imported only
by the features that use them:

===========  ==========================================================  ===========================
extra        packages                                                    needed by
===========  ==========================================================  ===========================
``report``   matplotlib, pandas, pyarrow, plotly, scikit-image, tqdm     ``wrenchset report``,
                                                                         ``wrenchset compare``
``dask``     dask[distributed]                                           ``wrenchset report --dask``
``solvers``  daqp, quadprog, highspy                                     ``qpsolvers:daqp``, ...
===========  ==========================================================  ===========================

``[all]`` is every extra.  A feature whose extra is missing raises
:class:`~wrenchset.exceptions.MissingDependencyError` with the ``pip
install`` to run, instead of an :class:`ImportError` from deep inside.
"""

from __future__ import annotations

import importlib
import importlib.util
from types import ModuleType

from .exceptions import MissingDependencyError

__all__ = ["EXTRAS", "check_extra", "install_hint", "require"]

#: extra -> {top-level module: the distribution that installs it}
EXTRAS: dict[str, dict[str, str]] = {
    "report": {"matplotlib": "matplotlib", "pandas": "pandas", "pyarrow": "pyarrow", "plotly": "plotly",
               "skimage": "scikit-image", "tqdm": "tqdm"},
    "dask": {"dask": "dask", "distributed": "distributed"},
    "solvers": {"daqp": "daqp", "quadprog": "quadprog", "highspy": "highspy"},
}


def install_hint(feature: str, modules: list[str], extra: str) -> str:
    """``"<feature> needs <packages>, from the [<extra>] extra: pip install "wrenchset[<extra>]""``."""
    names = [EXTRAS.get(extra, {}).get(m, m) for m in modules]
    listed = names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]
    return f'{feature} needs {listed}, from the [{extra}] extra: pip install "wrenchset[{extra}]"'


def require(module: str, extra: str, feature: str,
            error: type[MissingDependencyError] = MissingDependencyError) -> ModuleType:
    """Import ``module`` (a package of the optional ``extra``, or one of its
    submodules) for ``feature``.

    Parameters
    ----------
    module : str
        What to import, e.g. ``"matplotlib.figure"``.
    extra : str
        The extra that installs it, a key of :data:`EXTRAS`.
    feature : str
        What needs it, as the user knows it (``"wrenchset report"``): the
        message starts with it.
    error : type
        The exception raised, :class:`MissingDependencyError` or a subclass.

    Returns
    -------
    module

    Raises
    ------
    MissingDependencyError
        ``module`` cannot be imported; the message names the ``pip install``
        that adds it.
    """
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        top = module.partition(".")[0]
        message = install_hint(feature, [top], extra)
        if exc.name is not None and exc.name.partition(".")[0] != top:
            # the package is there but something it imports is not: reinstalling the extra mends it
            message += f" (importing {top} failed: {exc})"
        raise error(message, name=top) from exc


def check_extra(extra: str, feature: str, modules: list[str] | None = None) -> None:
    """Make sure that the packages of ``extra`` (or ``modules`` of them) are
    installed, before a long run that would need them at its end.

    Nothing is imported: each package is only looked up.

    Raises
    ------
    MissingDependencyError
        Some are missing; the message names them all and the ``pip install``.
    """
    wanted = list(EXTRAS[extra]) if modules is None else modules
    missing = [m for m in wanted if _find(m) is None]
    if missing:
        raise MissingDependencyError(install_hint(feature, missing, extra), name=missing[0])


def _find(module: str):
    try:
        return importlib.util.find_spec(module)
    except (ImportError, ValueError):  # a broken package (no __spec__) counts as missing
        return None
