"""The crisis sweep along any parameter: the slope or a model parameter (a hip stiffness, a push-off,
a feedback gain), at fixed values of the others.

Coordinates: points of T(H) as ``(theta1, theta1')`` (rad, rad per sqrt(l/g)); the swept parameter in
its own unit (``walker.models`` lists them; rad for ``gamma``). The pieces are those of the slope
sweep (:mod:`walker.bifurcation`, :mod:`walker.doubling`), with the parameter in place of gamma:

- the attractor followed over the values, each seeded with the last sample of the previous one
  (:func:`follow_parameter`);
- every period doubling (or halving: a reverse cascade, as a hip spring turns chaos back into a
  stable gait) between consecutive values whose detected periods differ by a factor 2, located by
  brentq on :func:`walker.doubling.flip_function` of the lower-period orbit, solved by Newton at each
  trial value (:func:`parameter_flips`);
- the boundary crisis by :func:`walker.bisect_crisis` on :func:`walker.attractor_survives` with the
  parameter as the bracket's axis (:func:`parameter_crisis`); the side on which the attractor survives
  is found, not assumed (a spring can create an attractor where the slope destroyed it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _checks
from .attractor import attractor
from .bifurcation import attractor_survives, bisect_crisis, follow_attractors
from .doubling import flip_function
from .models import Model, check_model
from .orbits import periodic_orbit

__all__ = [
    "ParameterSweep",
    "ParameterFlip",
    "ParameterCrisis",
    "model_at",
    "follow_parameter",
    "parameter_flips",
    "parameter_crisis",
    "parameter_sweep",
]


def model_at(model, parameter: str, value, gamma):
    """``(gamma, model)`` with ``parameter`` set to ``value``: the slope when ``parameter`` is
    ``"gamma"``, else the model's parameter of that name (checked: one-line ValueError)."""
    model = check_model(model)
    if parameter == "gamma":
        return model.check_gamma(value), model
    if parameter not in model.params:
        names = ", ".join(["gamma", *model.params]) or "gamma"
        raise ValueError(f"model {model.name} has no parameter {parameter!r} to sweep (it has: {names})")
    return model.check_gamma(gamma), model.replace(**{parameter: value})


@dataclass(frozen=True)
class ParameterFlip:
    """A flip along the parameter: at ``value`` a multiplier of the period-``period`` orbit is -1.
    ``bracket``: the two sweep values around it; ``stable_side``: ``"below"`` or ``"above"``, where
    the period-``period`` orbit is the attractor; ``orbit``: the orbit at ``value``."""

    value: float
    period: int
    bracket: tuple[float, float]
    stable_side: str
    orbit: object


@dataclass(frozen=True)
class ParameterCrisis:
    """The boundary crisis bracket ``(lo, hi)`` along the parameter (NaN when not found, ``error``
    says why); ``survives``: ``"below"`` or ``"above"``, the side where the attractor survives."""

    lo: float
    hi: float
    survives: str
    error: str


@dataclass(frozen=True)
class ParameterSweep:
    """What :func:`parameter_sweep` found: the sweep's ``parameter``, ``values`` (V,), the fixed
    ``gamma`` and ``model`` (its other parameters); per value the attractor's ``points``
    (V, n_samples, 2), ``period`` (V,; 0: not periodic), ``lyapunov`` (V,; per step), ``fell`` (V,);
    the ``flips`` between values, the ``crisis`` and the criterion in words."""

    parameter: str
    values: np.ndarray
    gamma: float
    model: Model
    points: np.ndarray
    period: np.ndarray
    lyapunov: np.ndarray
    fell: np.ndarray
    flips: tuple[ParameterFlip, ...]
    crisis: ParameterCrisis
    criterion: str


def _values(values):
    try:
        v = np.asarray(values, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ValueError(f"values must be numbers, got {_checks.describe(values)}") from None
    if v.size == 0 or not np.all(np.isfinite(v)):
        raise ValueError("values must hold at least one finite number")
    return v


def follow_parameter(
    parameter, values, *, gamma, model=None, n_transient=2000, n_samples=500, max_period=64, settings=None
):
    """The attractor at each of ``values`` of ``parameter`` (in order), each seeded with the last
    sample of the previous one (the default start after a fall). Returns ``(points, period,
    lyapunov, fell)`` with the shapes of :class:`ParameterSweep`."""
    values = _values(values)
    pairs = [model_at(model, parameter, v, gamma) for v in values]  # every value checked first
    pts, _, period, lyap, _, fell = follow_attractors(
        pairs, n_transient, n_samples, 0, None, max_period, settings
    )
    return pts, period, lyap, fell


def _flip_at(parameter, v, gamma, model, q, guess, settings):
    g, m = model_at(model, parameter, v, gamma)
    return periodic_orbit(g, q, guess, settings=settings, model=m)


def parameter_flips(parameter, values, points, period, *, gamma, model=None, settings=None, xtol=1e-10):
    """The flips between consecutive ``values`` whose detected ``period`` differ by a factor 2
    (``points``, ``period``: :func:`follow_parameter`'s). For each, the lower period ``q``'s orbit is
    solved from the attractor on its stable side and followed across the bracket; the flip is the
    root of its flip function (brentq to ``xtol``). Pairs where that orbit cannot be solved are
    skipped. Returns a tuple of :class:`ParameterFlip`."""
    from scipy.optimize import brentq  # imported when needed: see walker.terrain.slopes

    values = _values(values)
    flips = []
    for i in range(values.size - 1):
        p0, p1 = int(period[i]), int(period[i + 1])
        if not (p0 and p1 and (p0 == 2 * p1 or p1 == 2 * p0)):
            continue
        q = min(p0, p1)
        stable = i if p0 == q else i + 1
        guess = points[stable, -1]
        seeds = {}

        def flip(v, q=q, guess=guess, seeds=seeds):
            near = min(seeds, key=lambda u: abs(u - v)) if seeds else None
            orb = _flip_at(parameter, v, gamma, model, q, guess if near is None else seeds[near], settings)
            seeds[v] = orb.points[0]
            return flip_function(orb)

        a, b = float(values[i]), float(values[i + 1])
        try:
            fa = flip(a) if stable == i else None
            fb = flip(b)
            fa = flip(a) if fa is None else fa
            if not fa * fb < 0.0:
                continue
            v = brentq(flip, a, b, xtol=xtol, rtol=1e-15)
            orb = _flip_at(
                parameter, v, gamma, model, q, seeds[min(seeds, key=lambda u: abs(u - v))], settings
            )
        except ValueError:
            continue
        side = "below" if stable == i else "above"
        flips.append(ParameterFlip(float(v), q, (a, b), side, orb))
    return tuple(flips)


def parameter_crisis(
    parameter,
    bracket,
    *,
    gamma,
    model=None,
    ref_value,
    tol,
    n_steps,
    n_seeds,
    n_transient=2000,
    n_samples=2000,
    settings=None,
):
    """The boundary crisis along ``parameter`` in ``bracket = (lo, hi)``: the starts are samples of
    the attractor at ``ref_value`` (None: at the end of the bracket where there is one), the criterion that of
    :func:`walker.attractor_survives`; bisection to ``tol`` (the parameter's unit) from the end where
    it holds to the end where it fails. Returns a :class:`ParameterCrisis` (NaN and the reason when
    the bracket does not hold)."""
    nan = float("nan")
    ref = None
    for v in (bracket[0], bracket[1]) if ref_value is None else (ref_value,):
        g_ref, m_ref = model_at(model, parameter, v, gamma)
        ref = attractor(g_ref, n_transient, n_samples, 0, settings=settings, model=m_ref)
        if not ref.fell:
            break
    if ref.fell:
        where = "either end of the bracket" if ref_value is None else f"{parameter}={ref_value:g}"
        return ParameterCrisis(nan, nan, "", f"no attractor at {where}")

    def survives(v):
        g, m = model_at(model, parameter, v, gamma)
        return attractor_survives(g, ref.points, n_steps, n_seeds, settings=settings, model=m)

    lo, hi = float(bracket[0]), float(bracket[1])
    try:
        if survives(lo):
            a, b = bisect_crisis(survives, lo, hi, tol)
            return ParameterCrisis(a, b, "below", "")
        if survives(hi):
            a, b = bisect_crisis(lambda u: survives(-u), -hi, -lo, tol)
            return ParameterCrisis(-b, -a, "above", "")
        return ParameterCrisis(nan, nan, "", f"the attractor survives at neither end of [{lo:g}, {hi:g}]")
    except ValueError as exc:
        return ParameterCrisis(nan, nan, "", str(exc))


def parameter_sweep(
    parameter,
    values,
    *,
    gamma,
    model=None,
    n_transient=2000,
    n_samples=500,
    crisis_bracket=None,
    crisis_ref=None,
    crisis_tol=1e-4,
    crisis_steps=2000,
    crisis_seeds=20,
    settings=None,
) -> ParameterSweep:
    """The attractors over ``values`` of ``parameter`` at slope ``gamma`` (the other parameters those
    of ``model``), the flips between them, and the crisis in ``crisis_bracket`` (None: not looked
    for) with the attractor at ``crisis_ref`` as the criterion's starts. Returns
    :class:`ParameterSweep`."""
    model = check_model(model)
    values = _values(values)
    pts, period, lyap, fell = follow_parameter(
        parameter,
        values,
        gamma=gamma,
        model=model,
        n_transient=n_transient,
        n_samples=n_samples,
        settings=settings,
    )
    flips = parameter_flips(parameter, values, pts, period, gamma=gamma, model=model, settings=settings)
    nan = float("nan")
    crisis = ParameterCrisis(nan, nan, "", "not asked for")
    if crisis_bracket is not None:
        crisis = parameter_crisis(
            parameter,
            crisis_bracket,
            gamma=gamma,
            model=model,
            ref_value=crisis_bracket[0] if crisis_ref is None else crisis_ref,
            tol=crisis_tol,
            n_steps=crisis_steps,
            n_seeds=crisis_seeds,
            n_transient=n_transient,
            settings=settings,
        )
    criterion = f"{crisis_seeds} perturbed attractor samples all take {crisis_steps} steps"
    return ParameterSweep(
        parameter, values, float(gamma), model, pts, period, lyap, fell, flips, crisis, criterion
    )
