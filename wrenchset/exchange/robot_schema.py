"""The schema of a robot file: its keys, their types and their rules.

:func:`validate_spec` checks a robot file's data (as
:mod:`wrenchset.exchange.robot_file` reads it) against the schema below and
gives the :class:`RobotSpec` that :mod:`wrenchset.exchange.robot_reader` makes
a :class:`~wrenchset.robot.Robot` of; each mistake is one ``(key_path,
message)`` problem of one :class:`~wrenchset.exceptions.ConfigError`.
``docs/robot-files.md`` documents every key.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, ValidationError, model_validator

from .._validate import (
    axes_problem,
    finite,
    key_path,
    non_negative,
    numbers_list,
    order_problem,
    positive,
    positive_or_infinite,
    raise_problems,
)
from ..exceptions import ConfigError, short_repr, shorten
from ..robot import DEFAULT_MAX_SAG_RATIO, motion_message

__all__ = ["RobotSpec", "CableSpec", "CableDefaults", "TensionSpec", "PayloadSpec", "PlatformSpec",
           "CylinderSpec", "RangeSpec", "WorkspaceSpec", "DisturbanceSpec", "RequiredSpec", "validate_spec"]

Number = Annotated[float, BeforeValidator(finite)]
Vec3 = Annotated[list[float], BeforeValidator(numbers_list(3))]
Vec6 = Annotated[list[float], BeforeValidator(numbers_list(6))]
Positive = Annotated[float, BeforeValidator(positive)]
NonNegative = Annotated[float, BeforeValidator(non_negative)]
PositiveOrInfinite = Annotated[float, BeforeValidator(positive_or_infinite)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class TensionSpec(_Strict):
    """``cable.tension`` or a cable's own ``tension`` [N]."""

    min: NonNegative | None = None
    max: Positive | None = None


class CableDefaults(_Strict):
    """``cable``: what every cable has unless it gives its own."""

    linear_density: Positive
    axial_stiffness: Positive | None = None
    tension: TensionSpec
    max_sag_ratio: PositiveOrInfinite = DEFAULT_MAX_SAG_RATIO


class CableSpec(_Strict):
    """One item of ``cables``."""

    anchor: Vec3
    attachment: Vec3 | None = None
    name: str | None = None
    linear_density: Positive | None = None
    axial_stiffness: Positive | None = None
    tension: TensionSpec | None = None


class PayloadSpec(_Strict):
    """``platform.payload`` [kg]."""

    min: NonNegative = 0.0
    max: NonNegative = 0.0

    @model_validator(mode="after")
    def _ordered(self) -> PayloadSpec:
        problem = order_problem(self.min, self.max, "kg")
        if problem:
            raise ValueError(problem)
        return self


class PlatformSpec(_Strict):
    """``platform``."""

    mass: Positive
    center_of_mass: Vec3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])
    payload: PayloadSpec = Field(default_factory=PayloadSpec)


class CylinderSpec(_Strict):
    """``workspace.cylinder`` [m]."""

    center: Vec3
    radius: Positive
    height: NonNegative


class RangeSpec(_Strict):
    """An axis-aligned range of 3-vectors: a box [m], or a force [N] or moment [N m] range."""

    min: Vec3
    max: Vec3

    @model_validator(mode="after")
    def _ordered(self) -> RangeSpec:
        problem = axes_problem(self.min, self.max)
        if problem:
            raise ValueError(problem)
        return self


class WorkspaceSpec(_Strict):
    """``workspace``: one region."""

    cylinder: CylinderSpec | None = None
    box: RangeSpec | None = None

    @model_validator(mode="after")
    def _one_region(self) -> WorkspaceSpec:
        if (self.cylinder is None) == (self.box is None):
            raise ValueError("give exactly one region: 'cylinder' or 'box'")
        return self


class DisturbanceSpec(_Strict):
    """``required.disturbance``: force [N] and moment [N m] ranges."""

    force: RangeSpec | None = None
    moment: RangeSpec | None = None


class RequiredSpec(_Strict):
    """``required``."""

    disturbance: DisturbanceSpec | None = None
    wrenches: list[Vec6] = Field(default_factory=list)


class RobotSpec(_Strict):
    """The top level of a robot file."""

    name: str
    description: str | None = None
    motion: Literal["spatial", "point", "planar"] = "spatial"
    gravity: Positive = 9.81
    platform: PlatformSpec
    cable: CableDefaults
    cables: list[CableSpec] | None = None
    anchors: list[Vec3] | None = None
    attachments: list[Vec3] | None = None
    workspace: WorkspaceSpec | None = None
    required: RequiredSpec | None = None



def validate_spec(data: Mapping[str, Any], source: str) -> RobotSpec:
    """``data`` checked against the schema.

    Raises
    ------
    ConfigError
        With one ``(key_path, message)`` per key that is missing, unknown, or
        of a value its rule refuses.
    """
    try:
        return RobotSpec.model_validate(dict(data))
    except ValidationError as exc:
        raise_problems(source, [_describe(e) for e in exc.errors()])
        raise  # pragma: no cover - a ValidationError lists at least one error
    except RecursionError:  # a structure that holds itself, given as Python objects
        raise ConfigError(source, [("", "the mapping holds itself (a recursive structure)")]) from None


def _describe(err: Mapping[str, Any]) -> tuple[str, str]:
    loc = tuple(err["loc"])
    kind = err["type"]
    if kind == "missing":
        return key_path(loc), "missing key"
    if kind == "extra_forbidden":
        return key_path(loc), "unknown key"
    msg = shorten(err["msg"], 120)
    if kind == "value_error":
        msg = msg.removeprefix("Value error, ")
    elif kind in ("model_type", "dict_type"):
        msg = f"expected a mapping of keys, got {type(err['input']).__name__}"
    elif kind == "list_type":
        msg = f"expected a list, got {type(err['input']).__name__}"
    elif kind == "string_type":
        msg = f"expected a string, got {short_repr(err['input'])}"
    elif kind == "literal_error":
        msg = motion_message(err["input"])
    return key_path(loc), msg

