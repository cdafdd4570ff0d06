"""Flip (period-doubling) bifurcations of the stride map's periodic orbits, and the cascade 1 -> 2 -> 4 ...

Coordinates and Jacobians as in :mod:`walker.orbits` (points ``(theta1, theta1')`` in rad and rad
per sqrt(l/g); slopes in rad). A flip is where a multiplier of ``S^p`` crosses -1: the root of
:func:`flip_function` along the continued orbit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _checks
from ._checks import integer as _check_int
from .orbits import (
    _CONT_STEP_SHORT,
    TOL_MAX,
    PeriodicOrbit,
    _continue_point,
    _seed_point,
    _solve,
    iterate_map,
    periodic_orbit,
)
from .stride import _check_gamma
from .stride import check_settings as _check_settings

__all__ = [
    "PeriodDoubling",
    "Cascade",
    "flip_function",
    "period_doubling",
    "period_doubling_cascade",
]


@dataclass(frozen=True)
class PeriodDoubling:
    """A flip bifurcation: at ``gamma`` a multiplier of the period-``period`` orbit equals -1.

    ``orbit``: the orbit at ``gamma``; ``flip_vector``: unit eigenvector of the multiplier nearest
    -1 (in ``(theta1, theta1')``); ``bracket``: the gamma interval given to the root finder.
    """

    gamma: float
    period: int
    orbit: PeriodicOrbit
    flip_vector: np.ndarray
    bracket: tuple


@dataclass(frozen=True)
class Cascade:
    """The first ``n`` flips of the period-doubling cascade 1 -> 2 -> ... -> 2^n.

    ``gammas``: flip slopes (rad); ``bifurcations``: the :class:`PeriodDoubling` records;
    ``ratios``: Feigenbaum ratios ``(gamma_k - gamma_{k-1}) / (gamma_{k+1} - gamma_k)``.
    """

    gammas: np.ndarray
    bifurcations: tuple
    ratios: np.ndarray


def flip_function(orbit):
    """``1 + tr J + det J`` = characteristic polynomial of the 2x2 Jacobian at -1.

    Zero exactly when a multiplier equals -1; smooth in gamma (no eigenvalue sorting involved);
    positive for a complex pair and for two real multipliers on the same side of -1.
    """
    if not isinstance(orbit, PeriodicOrbit):
        raise ValueError(f"orbit must be a walker.PeriodicOrbit, got {type(orbit).__name__}")
    jac = orbit.jacobian
    return float(1.0 + np.trace(jac) + np.linalg.det(jac))


class _Follower:
    """Orbit as a function of gamma, each solve seeded from the nearest gamma already solved."""

    def __init__(self, orbit, tol, settings, model=None):
        self.solved = {orbit.gamma: orbit}
        self.period = orbit.period
        self.tol = tol
        self.settings = settings
        self.model = model

    def __call__(self, gamma):
        g0 = min(self.solved, key=lambda g: abs(g - gamma))
        near = self.solved[g0]
        if abs(gamma - g0) > _CONT_STEP_SHORT:
            z = _continue_point(
                near.points[0], g0, gamma, self.period, _CONT_STEP_SHORT, self.tol, self.settings, self.model
            )
        else:
            z = near.points[0]
        orb = _solve(z, gamma, self.period, self.tol, self.settings, self.model)
        self.solved[float(gamma)] = orb
        return orb


def period_doubling(
    gamma_lo, gamma_hi, period=1, start=None, *, settings=None, tol=1e-13, xtol=1e-12, model=None
):
    """Slope where a multiplier of the period-``period`` orbit crosses -1, by brentq on
    :func:`flip_function` along the continued orbit.

    ``start``: the orbit (or a guess of a point of it) at ``gamma_lo``; None: :func:`periodic_orbit`
    defaults. Raises ``ValueError`` unless the flip function changes sign on the bracket.
    **Returns** a :class:`PeriodDoubling`.
    """
    lo_, hi_ = _check_gamma(gamma_lo, model), _check_gamma(gamma_hi, model)
    if not lo_ < hi_:
        raise ValueError(f"need gamma_lo < gamma_hi, got [{gamma_lo!r}, {gamma_hi!r}]")
    period = _check_int("period", period, 1)
    tol = _checks.positive("tol", tol, TOL_MAX)
    xtol = _checks.positive("xtol", xtol)
    _check_settings(settings)
    if isinstance(start, PeriodicOrbit) and start.gamma == gamma_lo and start.period == period:
        orb = start
    else:
        orb = periodic_orbit(
            gamma_lo,
            period,
            None if start is None else _seed_point(start, gamma_lo, period, tol, settings, model),
            settings=settings,
            tol=tol,
            model=model,
        )
    follow = _Follower(orb, tol, settings, model)
    f_lo, f_hi = flip_function(orb), flip_function(follow(gamma_hi))
    if not f_lo * f_hi < 0.0:
        raise ValueError(
            f"no multiplier crossing -1 for period {period} on [{gamma_lo}, {gamma_hi}]: "
            f"1 + tr + det = {f_lo:.3e}, {f_hi:.3e}"
        )
    from scipy.optimize import brentq  # imported when needed: see walker.terrain.slopes

    g = brentq(lambda x: flip_function(follow(x)), gamma_lo, gamma_hi, xtol=xtol, rtol=1e-15)
    at = follow(g)
    vals, vecs = np.linalg.eig(at.jacobian)
    vec = np.real(vecs[:, int(np.argmin(np.abs(vals + 1.0)))])
    return PeriodDoubling(
        float(g), int(period), at, vec / np.linalg.norm(vec), (float(gamma_lo), float(gamma_hi))
    )


def _scan_flip(orbit, dg, g_max, tol, settings, model=None):
    """Step gamma up from ``orbit.gamma`` by ``dg`` until the flip function changes sign.
    Returns ``(lo_orbit, gamma_hi)``."""
    follow = _Follower(orbit, tol, settings, model)
    lo = orbit
    f_lo = flip_function(lo)
    g = orbit.gamma
    while g + dg <= g_max:
        g += dg
        cur = follow(g)
        if flip_function(cur) * f_lo < 0.0:
            return lo, g
        lo = cur
    raise ValueError(f"no flip of the period-{orbit.period} orbit in [{orbit.gamma}, {g_max}]")


def _doubled_orbit(flip, gamma, tol, settings, model=None, eps=1e-4, n_iter=2000):
    """The period-2p orbit born at ``flip``, at a slope ``gamma`` just past it: iterate S^p from the
    old orbit perturbed by ``eps`` along the flip eigenvector (it is attracting there), then Newton."""
    p = flip.period
    old = periodic_orbit(gamma, p, flip.orbit.points[0], settings=settings, tol=tol, model=model)
    z = old.points[0] + eps * flip.flip_vector
    end, _, fell = iterate_map(z, gamma, p * n_iter, settings=settings, model=model)
    if fell[0]:
        raise ValueError(f"orbit seeded near the flip at gamma={flip.gamma} fell")
    new = periodic_orbit(gamma, 2 * p, end[0], settings=settings, tol=tol, model=model)
    split = float(np.max(np.abs(new.points[0] - new.points[p])))
    if split < 1e-7:
        raise ValueError(f"the period-{2 * p} solve at gamma={gamma} collapsed onto the period-{p} orbit")
    return new


def period_doubling_cascade(
    n=3, *, gamma_start=0.0145, settings=None, tol=1e-13, first_scan_step=1e-4, model=None
):
    """The first ``n`` flips of the cascade 1 -> 2 -> 4 -> ... of the long-period gait.

    From ``gamma_start`` gamma is stepped up (``first_scan_step``; later 2% of the last flip
    interval) until the flip function of the current orbit changes sign, then the flip is located by
    :func:`period_doubling`. The new period-2p orbit is continued from a slope 5% of the last flip
    interval past the flip (1e-4 past the first), seeded by :func:`_doubled_orbit`.
    **Returns** a :class:`Cascade`.
    """
    n = _check_int("n", n, 0)
    _check_gamma(gamma_start, model)
    _checks.positive("first_scan_step", first_scan_step)
    tol = _checks.positive("tol", tol, TOL_MAX)
    _check_settings(settings)
    orbit = periodic_orbit(gamma_start, 1, settings=settings, tol=tol, model=model)
    flips = []
    dg = first_scan_step
    interval = None
    for _ in range(n):
        lo, hi = _scan_flip(orbit, dg, 0.0195, tol, settings, model)
        flip = period_doubling(lo.gamma, hi, orbit.period, lo, settings=settings, tol=tol, model=model)
        if flips:
            interval = flip.gamma - flips[-1].gamma
        flips.append(flip)
        offset = 1e-4 if interval is None else 0.05 * interval
        orbit = _doubled_orbit(flip, flip.gamma + offset, tol, settings, model)
        dg = first_scan_step if interval is None else 0.02 * interval
    gam = np.array([f.gamma for f in flips])
    d = np.diff(gam)
    return Cascade(gam, tuple(flips), d[:-1] / d[1:])
