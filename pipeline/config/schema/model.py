"""The sections of the walker model (``model``: which model, its parameters) and of the design
search over a controlled model's parameters (``design``, read by ``task=design``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional

from walker.models import MODELS
from walker.models.controlled import PARAMETERS as CONTROLLED

from ..checks import Check, Choice, Integer, Number, fail, number
from .fields import meta

__all__ = ["ModelConf", "DesignConf", "ModelParameter", "DesignAxis"]


def _owners(param: str) -> list[str]:
    return [name for name, ctor in MODELS.items() if any(p.name == param for p in ctor().parameters)]


def _parameter(model: str, param: str):
    ctor = MODELS.get(model)
    return next((p for p in ctor().parameters if p.name == param), None) if ctor else None


@dataclass(frozen=True)
class ModelParameter(Check):
    """A parameter of the selected model: a number in its range; ``null`` where the model has no such
    parameter (or for its default)."""

    param: str = ""

    @property
    def text(self) -> str:
        ranges = "; ".join(f"model={m}: {_parameter(m, self.param).interval()}" for m in _owners(self.param))
        return f"null, or a number in the model's range ({ranges})"

    def __call__(self, key, value, cfg):
        model = cfg["model"]["name"]
        if model not in MODELS:  # the name's own check says so
            return
        p = _parameter(model, self.param)
        if p is None:
            if value is not None:
                fail(
                    key, f"null: model {model} has no parameter {self.param} (select model=controlled)", value
                )
            return
        if value is None:
            return
        allowed = f"a number in {p.interval()} for model {model}"
        number(key, value, allowed)
        try:
            p.check(model, value)
        except ValueError:
            fail(key, allowed, value)


@dataclass
class ModelConf:
    """The walker model (``conf/model/``): the paper's passive walker, or the controlled one."""

    name: str = field(
        default="simplest", metadata=meta("the walker model (set by model=NAME)", Choice(tuple(MODELS)))
    )
    hip_stiffness: Optional[float] = field(  # noqa: UP045 - OmegaConf reads typing.Optional
        default=None,
        metadata=meta("hip spring stiffness k (model=controlled)", ModelParameter("hip_stiffness")),
    )
    push_off: Optional[float] = field(  # noqa: UP045
        default=None, metadata=meta("push-off impulse P (model=controlled)", ModelParameter("push_off"))
    )
    push_off_gain: Optional[float] = field(  # noqa: UP045
        default=None,
        metadata=meta("push-off feedback gain kappa (model=controlled)", ModelParameter("push_off_gain")),
    )

    @staticmethod
    def relations(m: dict, cfg: dict) -> None:
        from ..model import model_of

        model_of(cfg)  # anything the field checks let through is refused here, in one line


@dataclass(frozen=True)
class DesignAxis(Check):
    """A parameter of ``walker.models.controlled`` for the design search: a number (pinned) or
    ``[lo, hi]`` with lo <= hi (searched), inside the parameter's range."""

    param: str = ""

    @property
    def text(self) -> str:
        p = next(p for p in CONTROLLED if p.name == self.param)
        return f"a number (pinned) or [lo, hi] with lo <= hi (searched), in {p.interval()}"

    def __call__(self, key, value, cfg):
        p = next(p for p in CONTROLLED if p.name == self.param)
        ends = list(value) if isinstance(value, (list, tuple)) else [value]
        if len(ends) not in (1, 2):
            fail(key, self.text, value)
        for v in ends:
            number(key, v, self.text)
            if not p.lo <= float(v) <= p.hi:
                fail(key, self.text, value)
        if len(ends) == 2 and not float(ends[0]) <= float(ends[1]):
            fail(key, self.text, value)


OBJECTIVES = ("basin_share", "lifetime")


@dataclass
class DesignConf:
    """The design search over the controlled model's parameters (``task=design``): each parameter
    pinned (a number) or searched over ``[lo, hi]``; a coarse lattice then refinement iterations."""

    hip_stiffness: Any = field(
        default_factory=lambda: [0.0, 2.0],
        metadata=meta("hip stiffness k: pinned or [lo, hi]", DesignAxis("hip_stiffness")),
    )
    push_off: Any = field(
        default=0.0, metadata=meta("push-off P: pinned or [lo, hi]", DesignAxis("push_off"))
    )
    push_off_gain: Any = field(
        default=0.0, metadata=meta("feedback gain kappa: pinned or [lo, hi]", DesignAxis("push_off_gain"))
    )
    objective: str = field(
        default="basin_share", metadata=meta("what the search maximizes", Choice(OBJECTIVES))
    )
    coarse: int = field(
        default=5, metadata=meta("points of the coarse lattice per searched parameter", Integer(2, 1000))
    )
    refine: int = field(default=8, metadata=meta("refinement iterations", Integer(0, 1000)))
    sigma: float = field(
        default=0.002,
        metadata=meta("slope spread (rad) of the lifetime objective", Number(0.0, 1.0, lo_open=True)),
    )
