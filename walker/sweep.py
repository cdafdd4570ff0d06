"""The crisis sweep in one call: attractors over gamma, the period-doubling cascade, the boundary
crisis gamma_c, transient lifetimes beyond it and their power law.

Coordinates: points of T(H) as ``(theta1, theta1')`` (rad, rad per sqrt(l/g)); slopes in rad;
lifetimes in steps. The pieces are :func:`walker.follow_attractor`,
:func:`walker.period_doubling_cascade`, :func:`walker.bisect_crisis` on
:func:`walker.attractor_survives` and :func:`walker.transient_lifetimes` (their docstrings define
the criterion and what each number means); this module only chains them as the paper's Figs. 14-15
need, and says what failed instead of raising.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .attractor import attractor, perturbed_starts
from .bifurcation import (
    AttractorSweep,
    LifetimeFit,
    attractor_survives,
    bisect_crisis,
    fit_lifetime_exponent,
    follow_attractor,
    transient_lifetimes,
)
from .doubling import Cascade, period_doubling_cascade

__all__ = ["CrisisSweep", "crisis_sweep"]

LIFETIME_NOISE = 1e-9  # rad: the perturbation of the attractor samples the transients start from


class CrisisSweep(NamedTuple):
    """What :func:`crisis_sweep` found.

    ``sweep``: the :class:`~walker.bifurcation.AttractorSweep` over the sweep's slopes;
    ``cascade``: the :class:`~walker.doubling.Cascade` of period doublings (None when none were
    asked for); ``gamma_c_lo``, ``gamma_c_hi``: the crisis bracket (rad; NaN when it could not be
    found) and ``gamma_c`` its midpoint; ``crisis_error``: why it could not ("" when it was found);
    ``gamma_above``: the slopes ``gamma_c + offset`` of the lifetimes, ``lifetime``, ``lifetime_err``:
    their mean and its standard error (steps; NaN without gamma_c); ``fit``: the power law
    ``lifetime = C (gamma - gamma_c)^-alpha`` (:class:`~walker.bifurcation.LifetimeFit`; None with
    fewer than two usable lifetimes); ``criterion``: the crisis criterion in words.
    """

    sweep: AttractorSweep
    cascade: Cascade | None
    gamma_c: float
    gamma_c_lo: float
    gamma_c_hi: float
    crisis_error: str
    gamma_above: np.ndarray
    lifetime: np.ndarray
    lifetime_err: np.ndarray
    fit: LifetimeFit | None
    criterion: str


def crisis_sweep(
    gammas,
    *,
    n_transient: int,
    n_samples: int,
    n_doublings: int,
    gamma_ref: float,
    crisis_bracket,
    crisis_tol: float,
    crisis_steps: int,
    crisis_seeds: int,
    lifetime_offsets,
    n_lifetimes: int,
    lifetime_n_max: int,
    settings=None,
    model=None,
) -> CrisisSweep:
    """Attractors over ``gammas``, ``n_doublings`` period doublings, gamma_c bisected to
    ``crisis_tol`` inside ``crisis_bracket`` with the criterion (``crisis_seeds`` perturbed samples of
    the attractor at ``gamma_ref`` all take ``crisis_steps`` steps), and the mean lifetimes of
    ``n_lifetimes`` transients (capped at ``lifetime_n_max`` steps) at ``gamma_c + lifetime_offsets``.

    **Returns** :class:`CrisisSweep`. A bracket that does not hold, or no attractor at
    ``gamma_ref``, gives NaN for gamma_c and the lifetimes, with the reason in ``crisis_error``.
    ``model``: a ``walker.models.Model`` (None: the paper's); the sweep along one of its parameters
    instead of the slope is :func:`walker.parameter_sweep`.
    """
    gam = np.asarray(gammas, dtype=float)
    sweep = follow_attractor(gam, n_transient, n_samples, seed=0, settings=settings, model=model)
    cascade = period_doubling_cascade(n_doublings, settings=settings, model=model) if n_doublings else None
    ref = attractor(gamma_ref, n_transient, n_samples, 0, settings=settings, model=model)
    lo = hi = float("nan")
    error = "no attractor"
    if not ref.fell:

        def survives(g):
            return attractor_survives(
                g, ref.points, crisis_steps, crisis_seeds, settings=settings, model=model
            )

        try:
            lo, hi = bisect_crisis(survives, crisis_bracket[0], crisis_bracket[1], crisis_tol)
            error = ""
        except ValueError as exc:  # the bracket does not hold at these settings: said, not raised
            error = str(exc)
    gamma_c = 0.5 * (lo + hi)
    above = gamma_c + np.asarray(lifetime_offsets, dtype=float)
    life, life_err = np.full(above.size, np.nan), np.full(above.size, np.nan)
    if np.isfinite(gamma_c):
        starts = perturbed_starts(ref.points, n_lifetimes, LIFETIME_NOISE, 0)
        for k, g in enumerate(above):
            t = transient_lifetimes(g, starts, lifetime_n_max, settings=settings, model=model).astype(float)
            life[k], life_err[k] = t.mean(), t.std(ddof=1) / np.sqrt(t.size) if t.size > 1 else np.nan
    ok = np.isfinite(life) & (life > 0) & (life < lifetime_n_max)
    fit = fit_lifetime_exponent(above[ok], life[ok], gamma_c) if ok.sum() >= 2 else None
    criterion = (
        f"{crisis_seeds} perturbed attractor samples at gamma_ref={gamma_ref} all take {crisis_steps} steps"
    )
    return CrisisSweep(
        sweep, cascade, float(gamma_c), float(lo), float(hi), error, above, life, life_err, fit, criterion
    )
