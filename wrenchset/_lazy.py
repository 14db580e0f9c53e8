"""Packages whose public names are imported on first use (PEP 562).

``import wrenchset`` must stay cheap: the command line's ``--help`` and a
robot-file check need neither the compiled kernels nor the large libraries
(cvxpy, trimesh, matplotlib...) that the computations import.  A package
lists where each public name lives; the module holding it is imported the
first time the name is looked up, and the value is then kept in the
package's namespace, so later look-ups cost what an eager import would.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["attach"]


def attach(package: str, exports: Mapping[str, str]) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The module ``__getattr__`` and ``__dir__`` of a package with lazy public names.

    Parameters
    ----------
    package : str
        The package's ``__name__`` (it must be in ``sys.modules``, as it is
        while its ``__init__`` runs).
    exports : mapping
        Public name -> the module that defines it, relative to the package as
        in an import statement (``".bounds"``, ``"..statics"``).

    Returns
    -------
    __getattr__, __dir__
        To assign to the package's own ``__getattr__`` and ``__dir__``.
        Besides the exports, ``__getattr__`` imports any submodule looked up
        as an attribute (``wrenchset.statics``), as an eager package would
        have it.

    Examples
    --------
    In a package's ``__init__.py``::

        __getattr__, __dir__ = attach(__name__, {"Robot": ".robot", "load_robot": ".robot"})
    """
    namespace = sys.modules[package].__dict__

    def __getattr__(name: str) -> Any:
        module = exports.get(name)
        if module is not None:
            value = getattr(importlib.import_module(module, package), name)
            namespace[name] = value
            return value
        if name.isidentifier() and not name.startswith("__") and importlib.util.find_spec(f"{package}.{name}"):
            return importlib.import_module(f"{package}.{name}")
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(exports))

    return __getattr__, __dir__
