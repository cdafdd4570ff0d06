"""What a walker model is, as data: its parameters (names, units, ranges, defaults) and one built model.

A :class:`Model` is a frozen value: the model's name, its parameter values in the order of its
:class:`Parameter` table, and the slopes it is defined for. The kernels never see it: they take
:meth:`Model.kernel_params`, a tuple of floats laid out as :data:`KERNEL_PARAMS` names them (the one
record every kernel of the point-mass-hip family reads, see :mod:`walker.models.equations`). Nothing
here imports numba: the config layer checks a model's parameters with the same code.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

__all__ = ["Parameter", "Model", "KERNEL_PARAMS", "SECTION", "GAIT_BOX"]

# The layout of the kernels' parameter tuple (walker.models.equations reads it by these positions):
# the hip spring's stiffness, the push-off impulse, the push-off feedback gain and the feedback's
# target energy (resolved from the slope: walker.feedback).
KERNEL_PARAMS = ("hip_stiffness", "push_off", "push_off_gain", "energy_target")

# The section T(H) of the point-mass-hip walkers: a post-impact state is fixed by the stance leg's
# angle and rate (theta2 = 2 theta1, theta2' = (1 - cos 2 theta1) theta1'), and the box of it where
# every gait of the controlled walker in its documented ranges lies.
SECTION = (("theta1", "rad"), ("dtheta1", "rad / sqrt(l/g)"))
GAIT_BOX = ((0.02, 0.6), (-1.2, -0.02))


@dataclass(frozen=True)
class Parameter:
    """One parameter of a model: ``name`` (a Python identifier, the config key), ``unit``, the closed
    range ``[lo, hi]`` it is defined on (``hi`` may be ``inf``), its ``default`` and what it is."""

    name: str
    unit: str
    lo: float
    hi: float
    default: float
    doc: str

    def check(self, model: str, value) -> float:
        """``value`` as a float in ``[lo, hi]``; ValueError (one line, naming the model and the
        parameter) otherwise."""
        where = f"{model}.{self.name}"
        if isinstance(value, bool) or not isinstance(value, (int, float)) and not _is_numpy_real(value):
            raise ValueError(f"{where} must be a real number in {self.interval()}, got {value!r}")
        v = float(value)
        if not math.isfinite(v):
            raise ValueError(f"{where} must be finite, in {self.interval()}, got {value!r}")
        if not self.lo <= v <= self.hi:
            raise ValueError(f"{where} must be in {self.interval()} ({self.unit}), got {value!r}")
        return v

    def interval(self) -> str:
        return f"[{self.lo:g}, {'inf' if math.isinf(self.hi) else f'{self.hi:g}'}]"


def _is_numpy_real(value) -> bool:
    try:
        import numpy as np
    except ImportError:  # pragma: no cover - numpy is a dependency
        return False
    return isinstance(value, (np.integer, np.floating)) and not isinstance(value, np.bool_)


@dataclass(frozen=True)
class Model:
    """A walker model with its parameter values.

    ``name``: the model's name (``"simplest"``, ``"controlled"``); ``values``: the parameter values
    (floats, in the order of ``parameters``); ``parameters``: the model's :class:`Parameter` table;
    ``slope_open_below``: whether ``gamma = 0`` is excluded (the passive walker cannot walk on level
    ground); slopes are in rad, below ``SLOPE_MAX = 0.1``. ``section``: the coordinates of a point of
    the section T(H) as ``(name, unit)`` pairs (the stride map acts on these); ``gait_box``: the box
    of the section (one ``(lo, hi)`` per coordinate) where the model's default guesses of its
    period-1 gait are sought (``walker.feedback.find_gait``).
    """

    name: str
    values: tuple[float, ...]
    parameters: tuple[Parameter, ...] = field(repr=False)
    slope_open_below: bool = field(default=True, repr=False)
    section: tuple[tuple[str, str], ...] = field(default=SECTION, repr=False)
    gait_box: tuple[tuple[float, float], ...] = field(default=GAIT_BOX, repr=False)

    def __post_init__(self):
        if len(self.values) != len(self.parameters):
            raise ValueError(f"model {self.name} takes {len(self.parameters)} parameters")

    @property
    def params(self) -> dict[str, float]:
        """The parameter values by name."""
        return {p.name: v for p, v in zip(self.parameters, self.values, strict=True)}

    def __getattr__(self, name):
        # model.hip_stiffness etc.; dataclass fields are found before this is called
        for p, v in zip(
            object.__getattribute__(self, "parameters"), object.__getattribute__(self, "values"), strict=True
        ):
            if p.name == name:
                return v
        raise AttributeError(f"model {self.name!r} has no parameter {name!r}")

    @property
    def feedback(self) -> bool:
        """True when the model's kernels need the feedback's target energy (a gain > 0)."""
        return self.params.get("push_off_gain", 0.0) > 0.0

    @property
    def is_passive(self) -> bool:
        """True when every parameter is zero: the paper's model, whatever the name."""
        return all(v == 0.0 for v in self.values)

    def label(self) -> str:
        """A short label for titles and logs: ``simplest`` or ``controlled(k=0.5, P=0.02, kappa=0)``."""
        if not self.parameters:
            return self.name
        short = {"hip_stiffness": "k", "push_off": "P", "push_off_gain": "kappa"}
        body = ", ".join(
            f"{short.get(p.name, p.name)}={v:g}" for p, v in zip(self.parameters, self.values, strict=True)
        )
        return f"{self.name}({body})"

    def key(self) -> dict:
        """The model as a JSON-able record (name and parameters): what store keys and provenance hold."""
        return {"name": self.name, **self.params}

    def check_gamma(self, value) -> float:
        """The slope ``value`` (rad) as a float in the model's range: ``(0, 0.1)`` for a passive walker,
        ``[0, 0.1)`` for one that can walk on level ground; ValueError (one line) otherwise."""
        from .._checks import SLOPE_MAX

        lo = "(" if self.slope_open_below else "["
        what = f"gamma must be a finite slope in {lo}0, {SLOPE_MAX:g}) for model {self.name}"
        if isinstance(value, bool) or not (isinstance(value, (int, float)) or _is_numpy_real(value)):
            raise ValueError(f"{what}, got {value!r}")
        g = float(value)
        ok_lo = g > 0.0 if self.slope_open_below else g >= 0.0
        if not (math.isfinite(g) and ok_lo and g < SLOPE_MAX):
            raise ValueError(f"{what}, got {value!r}")
        return g

    def kernel_params(self, energy_target: float = 0.0) -> tuple[float, ...]:
        """The kernels' parameter tuple (floats, laid out as :data:`KERNEL_PARAMS`); parameters the
        model does not have are 0, which is their passive value."""
        p = self.params
        vals = [p.get(name, 0.0) for name in KERNEL_PARAMS[:-1]]
        return (*(float(v) for v in vals), float(energy_target))

    def describe_box(self) -> str:
        """The gait box in words, by the model's section coordinates: ``theta1 in [lo, hi], ...``."""
        return ", ".join(
            f"{n} in [{lo:g}, {hi:g}]" for (n, _), (lo, hi) in zip(self.section, self.gait_box, strict=True)
        )

    def replace(self, **values) -> Model:
        """The same model with some parameter values changed (checked, one-line ValueError)."""
        names = {p.name for p in self.parameters}
        extra = sorted(set(values) - names)
        if extra:
            allowed = ", ".join(sorted(names)) or "none"
            raise ValueError(f"model {self.name} has no parameter {extra[0]!r} (its parameters: {allowed})")
        new = self.params | values
        vals = tuple(p.check(self.name, new[p.name]) for p in self.parameters)
        return Model(self.name, vals, self.parameters, self.slope_open_below, self.section, self.gait_box)

    def without_feedback(self) -> Model:
        """The model with its feedback gain (if any) set to 0: the model whose period-1 gait the
        feedback holds."""
        return self.replace(push_off_gain=0.0) if "push_off_gain" in self.params else self
