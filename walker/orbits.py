"""Periodic orbits of the stride map S on T(H): Newton solves and continuation in gamma.

Coordinates: a point of T(H) is ``(theta1, theta1')`` (rad, rad per sqrt(l/g)); step times are in
units of sqrt(l/g); ``gamma`` is the slope (rad).

**Jacobians** of ``S^p`` come from central differences with one Richardson extrapolation::

    D(h) = (S^p(z + h e_j) - S^p(z - h e_j)) / (2 h),     J = (4 D(h/2) - D(h)) / 3

whose truncation error is O(h^4), with a large constant (S is strongly nonlinear: at the gamma =
0.009 gait, halving h from 4e-4 down to 6e-6 changes J by 1.4e-6, 8.8e-8, 5.5e-9, 3.4e-10, 3.8e-11,
6.5e-12, i.e. by 16x per halving until rounding shows). Rounding in S is far below its 1e-13 accuracy
bound (the error is smooth in z), so the default ``h = 1e-5`` gives J to about 1e-11; the tests
compare it with ``h = 2e-5`` and ``5e-6`` and with the same scheme applied to an independent
DOP853 map. The ``8`` perturbed points of one Jacobian go through S in one vectorized call per step.

**Default seeds.** The long-period gait (stable for small gamma) is found by natural-parameter
continuation from ``gamma = 0.002``, where Garcia et al.'s asymptotic solution
``theta* = 0.970 gamma^(1/3)``, ``theta1' = -theta*`` is within Newton's reach; the continuation
moves up (or down) in gamma steps of at most 1e-3 with a secant predictor. The short-period gait is
continued the same way from Garcia's approximate point at gamma = 0.009,
``(0.1939, -0.2039)``. Orbits of period ``p > 1`` without a guess are seeded from the attractor:
``S`` is iterated from the (slightly perturbed) period-1 gait at the same gamma and the last point
after the transient is Newton's start.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._checks import integer as _check_int
from .stride import _check_gamma, stride


def _check_positive(name, value):
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return v


__all__ = [
    "PeriodicOrbit",
    "OrbitBranch",
    "iterate_map",
    "map_jacobian",
    "periodic_orbit",
    "short_period_orbit",
    "continue_orbits",
]

FD_STEP = 1e-5
_LONG_GAIT_GAMMA0 = 0.002
_LONG_GAIT_COEF = 0.970
_SHORT_GAIT_GAMMA0 = 0.009
_SHORT_GAIT_GUESS = (0.1939, -0.2039)
_CONT_STEP_LONG = 1e-3
_CONT_STEP_SHORT = 5e-4
_SEED_TRANSIENT = 4000


@dataclass(frozen=True)
class PeriodicOrbit:
    """A period-``period`` orbit of S at slope ``gamma``.

    ``points``: ``(period, 2)`` array of ``(theta1, theta1')`` on T(H), in the order S visits them;
    ``step_times``: ``(period,)`` durations of the steps starting at those points (sqrt(l/g));
    ``jacobian``: 2x2 Jacobian of ``S^period`` at ``points[0]``; ``multipliers``: its complex
    eigenvalues (sorted by decreasing modulus); ``stable``: all ``|multipliers| < 1``;
    ``residual``: ``max |S^period(points[0]) - points[0]|`` at the solution (rad).
    """

    gamma: float
    period: int
    points: np.ndarray
    step_times: np.ndarray
    multipliers: np.ndarray
    jacobian: np.ndarray
    stable: bool
    residual: float


@dataclass(frozen=True)
class OrbitBranch:
    """A periodic orbit continued over ``gammas`` (length n).

    ``points`` ``(n, period, 2)``, ``step_times`` ``(n, period)``, ``multipliers`` ``(n, 2)``
    complex, ``stable`` ``(n,)`` bool, ``residual`` ``(n,)``, ``converged`` ``(n,)`` bool (NaN rows
    where Newton failed; the continuation then goes on from the last converged orbit).
    """

    gammas: np.ndarray
    period: int
    points: np.ndarray
    step_times: np.ndarray
    multipliers: np.ndarray
    stable: np.ndarray
    residual: np.ndarray
    converged: np.ndarray


def iterate_map(points, gamma, n, *, settings=None):
    """Apply S ``n`` times to many points at once.

    **Arguments**: ``points``: ``(m, 2)`` array of ``(theta1, theta1')``; ``n >= 0``.
    **Returns** ``(end, step_times, fell)``: ``end`` ``(m, 2)`` (NaN where the walker fell),
    ``step_times`` ``(m, n)`` (NaN after a fall), ``fell`` ``(m,)`` bool.
    """
    n = _check_int("n", n, 0)
    _check_gamma(gamma)
    z = np.array(points, dtype=float).reshape(-1, 2)
    if not np.all(np.isfinite(z)):
        raise ValueError("theta1 and dtheta1 must be finite (NaN or inf given)")
    times = np.full((z.shape[0], n), np.nan)
    fell = np.zeros(z.shape[0], dtype=bool)
    for k in range(n):
        alive = ~fell
        if not alive.any():
            break
        a, b, t, f = stride(z[alive, 0], z[alive, 1], gamma, settings=settings)
        idx = np.flatnonzero(alive)
        times[idx, k] = t
        z[idx, 0] = a
        z[idx, 1] = b
        fell[idx[f != 0]] = True
    z[fell] = np.nan
    return z, times, fell


def map_jacobian(z, gamma, period=1, *, h=FD_STEP, settings=None):
    """Jacobian of ``S^period`` at the point ``z = (theta1, theta1')`` (2x2, dimensionless).

    Richardson-extrapolated central differences with steps ``h`` and ``h/2`` (module docstring).
    Returns NaN entries when a perturbed point falls within ``period`` steps.
    """
    _check_gamma(gamma)
    period = _check_int("period", period, 1)
    h = _check_positive("h", h)
    z = np.asarray(z, dtype=float)
    eye = np.eye(2)
    offsets = np.concatenate([s * hh * eye for hh in (h, 0.5 * h) for s in (1.0, -1.0)])
    end, _, _ = iterate_map(z + offsets, gamma, period, settings=settings)
    d_h = (end[0:2] - end[2:4]).T / (2.0 * h)
    d_h2 = (end[4:6] - end[6:8]).T / h
    return (4.0 * d_h2 - d_h) / 3.0


def _multipliers(jac):
    mult = np.linalg.eigvals(jac).astype(complex)
    return mult[np.argsort(-np.abs(mult), kind="stable")]


def _newton(z0, gamma, period, tol, settings, max_iter=40):
    """Newton on ``F(z) = S^p(z) - z``; returns ``(z, residual)`` or raises ValueError."""
    z = np.asarray(z0, dtype=float).copy()
    res = math.inf
    for _ in range(max_iter):
        fz, _, fell = iterate_map(z, gamma, period, settings=settings)
        if fell[0]:
            raise ValueError(f"Newton for a period-{period} orbit at gamma={gamma}: iterate fell at {z}")
        F = fz[0] - z
        res = float(np.max(np.abs(F)))
        if res <= tol:
            return z, res
        jac = map_jacobian(z, gamma, period, settings=settings)
        if not np.all(np.isfinite(jac)):
            raise ValueError(f"Newton at gamma={gamma}: finite-difference point fell near {z}")
        dz = np.linalg.solve(jac - np.eye(2), -F)
        # Damping: halve the step until the new point still takes `period` steps.
        for _ in range(30):
            if not iterate_map(z + dz, gamma, period, settings=settings)[2][0]:
                break
            dz *= 0.5
        if np.max(np.abs(dz)) <= 1e-15 * max(1.0, float(np.max(np.abs(z)))) and res <= 1e3 * tol:
            # At the rounding floor of S: accept a residual slightly above tol.
            return z, res
        z = z + dz
    raise ValueError(
        f"Newton for a period-{period} orbit at gamma={gamma} did not converge: "
        f"residual {res:.3e} > {tol:.1e}"
    )


def _solve(guess, gamma, period, tol, settings):
    z, res = _newton(guess, gamma, period, tol, settings)
    pts, times, _ = _orbit_points(z, gamma, period, settings)
    jac = map_jacobian(z, gamma, period, settings=settings)
    mult = _multipliers(jac)
    return PeriodicOrbit(
        gamma=float(gamma),
        period=int(period),
        points=pts,
        step_times=times,
        multipliers=mult,
        jacobian=jac,
        stable=bool(np.all(np.abs(mult) < 1.0)),
        residual=res,
    )


def _orbit_points(z, gamma, period, settings):
    pts = np.empty((period, 2))
    times = np.empty(period)
    cur = np.asarray(z, dtype=float)
    for k in range(period):
        pts[k] = cur
        a, b, t, _ = stride(cur[0], cur[1], gamma, settings=settings)
        times[k] = t
        cur = np.array([a, b])
    return pts, times, cur


def _continue_point(z0, g0, g1, period, dg_max, tol, settings):
    """Continue a fixed point of ``S^period`` from ``g0`` to ``g1`` in steps <= dg_max (secant predictor)."""
    n = max(1, int(math.ceil(abs(g1 - g0) / dg_max)))
    gs = np.linspace(g0, g1, n + 1)
    z_prev, z = None, _newton(z0, g0, period, tol, settings)[0]
    for k in range(1, n + 1):
        guess = z if z_prev is None else 2.0 * z - z_prev
        z_prev, z = z, _newton(guess, gs[k], period, tol, settings)[0]
    return z


def _long_gait_point(gamma, tol, settings):
    th = _LONG_GAIT_COEF * _LONG_GAIT_GAMMA0 ** (1.0 / 3.0)
    return _continue_point(np.array([th, -th]), _LONG_GAIT_GAMMA0, gamma, 1, _CONT_STEP_LONG, tol, settings)


def _attractor_seed(gamma, period, tol, settings):
    base = periodic_orbit(gamma, 1, settings=settings, tol=tol)
    z = base.points[0] + 1e-6
    end, _, fell = iterate_map(z, gamma, _SEED_TRANSIENT - _SEED_TRANSIENT % period, settings=settings)
    if fell[0]:
        raise ValueError(f"no attractor near the period-1 gait at gamma={gamma} to seed period {period}")
    return end[0]


def periodic_orbit(gamma, period=1, guess=None, *, settings=None, tol=1e-13):
    """Periodic orbit of S by Newton's method on ``S^period(z) - z``.

    **Arguments**: ``gamma``: slope (rad); ``period``: number of steps; ``guess``: a point
    ``(theta1, theta1')`` of the orbit (or a ``(period, 2)`` array, whose first row is used); when
    None: the long-period gait by continuation (period 1), or the last point of a transient on the
    attractor (period > 1), see the module docstring. ``tol``: residual bound (rad).

    **Returns** a :class:`PeriodicOrbit`. Raises ``ValueError`` when Newton fails (a fall, or no
    convergence within 40 iterations).
    """
    _check_gamma(gamma)
    period = _check_int("period", period, 1)
    _check_positive("tol", tol)
    if guess is None:
        if period == 1:
            z0 = _long_gait_point(gamma, tol, settings)
        else:
            z0 = _attractor_seed(gamma, period, tol, settings)
    else:
        z0 = np.asarray(guess, dtype=float).reshape(-1, 2)[0]
    return _solve(z0, gamma, period, tol, settings)


def short_period_orbit(gamma, guess=None, *, settings=None, tol=1e-13):
    """The unstable short-period gait (period 1) at slope ``gamma``.

    Without ``guess``: continuation from Garcia et al.'s approximate point ``(0.1939, -0.2039)`` at
    gamma = 0.009 in steps of at most 5e-4. **Returns** a :class:`PeriodicOrbit`.
    """
    if guess is None:
        z0 = _continue_point(
            np.array(_SHORT_GAIT_GUESS), _SHORT_GAIT_GAMMA0, gamma, 1, _CONT_STEP_SHORT, tol, settings
        )
    else:
        z0 = np.asarray(guess, dtype=float).reshape(-1, 2)[0]
    return _solve(z0, gamma, 1, tol, settings)


def _seed_point(start, gamma, period, tol, settings):
    if start is None:
        return periodic_orbit(gamma, period, settings=settings, tol=tol).points[0]
    if isinstance(start, PeriodicOrbit):
        return start.points[0]
    return np.asarray(start, dtype=float).reshape(-1, 2)[0]


def continue_orbits(gammas, period=1, start=None, *, settings=None, tol=1e-13):
    """Natural-parameter continuation of a period-``period`` orbit over ``gammas`` (in order).

    ``start``: a :class:`PeriodicOrbit`, a point / ``(period, 2)`` array near the orbit at
    ``gammas[0]``, or None (:func:`periodic_orbit` defaults). Each solve is seeded by a secant
    extrapolation of the last two converged solutions. **Returns** an :class:`OrbitBranch`.
    """
    gammas = np.asarray(gammas, dtype=float).ravel()
    if gammas.size == 0:
        raise ValueError("gammas must hold at least one slope")
    for g in gammas:
        _check_gamma(g)
    period = _check_int("period", period, 1)
    n = gammas.size
    pts = np.full((n, period, 2), np.nan)
    times = np.full((n, period), np.nan)
    mult = np.full((n, 2), np.nan + 0j)
    stable = np.zeros(n, dtype=bool)
    resid = np.full(n, np.nan)
    ok = np.zeros(n, dtype=bool)
    hist = []  # (gamma, point) of converged solves
    z0 = _seed_point(start, gammas[0], period, tol, settings)
    for i, g in enumerate(gammas):
        guess = z0 if not hist else hist[-1][1]
        if len(hist) >= 2:
            (ga, za), (gb, zb) = hist[-2], hist[-1]
            guess = zb + (zb - za) * (g - gb) / (gb - ga)
        try:
            orb = _solve(guess, g, period, tol, settings)
        except ValueError:
            continue
        pts[i], times[i], mult[i] = orb.points, orb.step_times, orb.multipliers
        stable[i], resid[i], ok[i] = orb.stable, orb.residual, True
        hist.append((g, orb.points[0]))
    return OrbitBranch(gammas, int(period), pts, times, mult, stable, resid, ok)
