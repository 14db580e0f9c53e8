"""Cable models, one module each, behind the :class:`CableModel` interface.

=====================  ===============================================
name                   model
=====================  ===============================================
``massless``           straight weightless cable
``parabolic``          Irvine's parabolic heavy cable (the paper's)
``catenary``           inextensible catenary (Eqs 1-4)
``elastic-catenary``   elastic catenary (Irvine; docs/conventions.md)
=====================  ===============================================
"""

from __future__ import annotations

from ..exceptions import ModelError
from .base import CableModel, CableState, StaticsResult, StaticsStatus
from .catenary import CatenaryCable
from .elastic import ElasticCatenaryCable
from .massless import MasslessCable
from .parabolic import ParabolicCable

__all__ = [
    "CableModel",
    "CableState",
    "StaticsResult",
    "StaticsStatus",
    "MasslessCable",
    "ParabolicCable",
    "CatenaryCable",
    "ElasticCatenaryCable",
    "MODELS",
    "get_model",
]

MODELS: dict[str, type[CableModel]] = {
    cls.name: cls for cls in (MasslessCable, ParabolicCable, CatenaryCable, ElasticCatenaryCable)
}


def get_model(name: str | CableModel) -> CableModel:
    """The cable model called ``name`` (a model instance is returned as is)."""
    if isinstance(name, CableModel):
        return name
    try:
        return MODELS[name]()
    except KeyError:
        raise ModelError(f"unknown cable model {name!r}; choose one of {', '.join(MODELS)}") from None
