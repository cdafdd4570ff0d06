"""walker's models: what a walker is (parameters, equations, heelstrike, jump, falls).

One module per model: :mod:`~walker.models.simplest` (the paper's passive walker) and
:mod:`~walker.models.controlled` (hip spring, push-off, push-off feedback). Each defines its
parameter table and a constructor that returns a :class:`~walker.models.base.Model`, the value every
public walker function takes as ``model=`` (None: the paper's model). The equations both models share
(the swing recurrence the scalar and the lane kernels use, the jump, the falls) are
:mod:`~walker.models.equations`, imported with the kernels (numba); this package alone imports none.
``docs/models.md`` lists the equations, ranges and units, and what adding a model takes.
"""

from __future__ import annotations

from .base import KERNEL_PARAMS, Model, Parameter
from .controlled import controlled
from .simplest import simplest

__all__ = ["Model", "Parameter", "KERNEL_PARAMS", "MODELS", "simplest", "controlled", "build", "check_model"]

# The models by name: the config group conf/model/ has one file for each.
MODELS = {"simplest": simplest, "controlled": controlled}


def build(name: str, **params) -> Model:
    """The model ``name`` with the given parameter values (the others at their defaults); ValueError
    (one line) for an unknown model or parameter, or a value out of range."""
    if name not in MODELS:
        raise ValueError(f"unknown model {name!r}; models: {', '.join(MODELS)}")
    ctor = MODELS[name]
    known = {p.name for p in ctor().parameters}
    extra = sorted(set(params) - known)
    if extra:
        allowed = ", ".join(sorted(known)) or "none"
        raise ValueError(f"model {name} has no parameter {extra[0]!r} (its parameters: {allowed})")
    return ctor(**params)


def check_model(value) -> Model:
    """``value``: None (the paper's model) or a :class:`Model`, returned; ValueError (one line)
    otherwise."""
    if value is None:
        return simplest()
    if not isinstance(value, Model):
        raise ValueError(
            "model must be a walker.models.Model (walker.models.simplest(), walker.models.controlled(...)) "
            f"or None, got {type(value).__name__}"
        )
    return value
