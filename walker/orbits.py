"""Periodic orbits of the stride map S on T(H): Newton solves and continuation in gamma.

Coordinates: a point of T(H) is ``(theta1, theta1')`` (rad, rad per sqrt(l/g)); step times are in
units of sqrt(l/g); ``gamma`` is the slope (rad).

**Jacobians** of ``S^p`` are products of the Jacobians of S along the orbit, each from the
variational equations integrated with the stride (:mod:`walker.variational`: the Taylor recurrence
carried to the tangent flow, with the heelstrike-time and jump corrections): exact up to the
integrator's own truncation, so the multipliers of every period agree with a DOP853 variational
integration to 1e-10 (tests/test_orbits.py, periods 1, 2 and 4). ``method="differences"`` keeps the
former central differences with one Richardson extrapolation::

    D(h) = (S^p(z + h e_j) - S^p(z - h e_j)) / (2 h),     J = (4 D(h/2) - D(h)) / 3

(truncation O(h^4) with a constant that grows with p: about 1e-11 at period 1 for the default
``h = 1e-5``, but 2.7e-7 at the period-4 orbit of gamma = 0.0178).

**Default seeds.** The long-period gait (stable for small gamma) is found by natural-parameter
continuation from ``gamma = 0.002``, where Garcia et al.'s asymptotic solution
``theta* = 0.970 gamma^(1/3)``, ``theta1' = -theta*`` is within Newton's reach; the continuation
moves up (or down) in gamma steps of at most 1e-3 with a secant predictor. The short-period gait is
continued the same way from Garcia's approximate point at gamma = 0.009,
``(0.1939, -0.2039)``. Orbits of period ``p > 1`` without a guess are seeded from the attractor:
``S`` is iterated from the (slightly perturbed) period-1 gait at the same gamma and the last point
after the transient is Newton's start.

**Models** (``model=``, a :class:`walker.models.Model`; None: the paper's model). A model whose
parameters are all zero is the paper's and is seeded as above (the same numbers bit for bit). The
period-1 gait of any other model is seeded with the gait of the model without its feedback (the
feedback keeps that fixed point): :func:`walker.feedback.find_gait`'s multistart, else (where no
start of its grid walks 300 steps: a narrow basin) a continuation from the paper's long gait at
``g0 = clip(gamma, 0.002, 0.015)`` along ``s -> (g0 + s (gamma - g0), s * parameters)``, ``s`` from
0 to 1; Newton then iterates the model itself. The short-period gait of such a model needs a guess.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _checks
from ._checks import integer as _check_int
from .models import check_model
from .stride import _check_gamma, stride
from .stride import check_settings as _check_settings
from .variational import stride_jacobian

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
JACOBIAN_METHODS = ("variational", "differences")
#: The largest residual bound (rad) a periodic-orbit solve accepts: a looser "orbit" is no fixed
#: point of S^p worth the name (its multipliers would not be those of an orbit).
TOL_MAX = 1e-8
#: Points of an orbit this close (max norm, rad) after fewer steps than its period make its minimal
#: period smaller: S^d returns within it (the same rule as the attractor's period detection).
PERIOD_TOL = 1e-9
_LONG_GAIT_GAMMA0 = 0.002
_LONG_GAIT_COEF = 0.970
_SHORT_GAIT_GAMMA0 = 0.009
_SHORT_GAIT_GUESS = (0.1939, -0.2039)
_CONT_STEP_LONG = 1e-3
_CONT_STEP_SHORT = 5e-4
_SEED_TRANSIENT = 4000
_HOMOTOPY_GAMMA_MAX = 0.015
_HOMOTOPY_STEP = 1.0 / 16.0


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
    model: object = None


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
    model: object = None


def iterate_map(points, gamma, n, *, settings=None, model=None):
    """Apply S ``n`` times to many points at once.

    **Arguments**: ``points``: ``(m, 2)`` array of ``(theta1, theta1')``; ``n >= 0``.
    **Returns** ``(end, step_times, fell)``: ``end`` ``(m, 2)`` (NaN where the walker fell),
    ``step_times`` ``(m, n)`` (NaN after a fall), ``fell`` ``(m,)`` bool. ``model``: a
    :class:`walker.models.Model` (None: the paper's model).
    """
    n = _check_int("n", n, 0)
    _check_gamma(gamma, model)
    _check_settings(settings)
    z = _checks.points("points", points)
    times = np.full((z.shape[0], n), np.nan)
    fell = np.zeros(z.shape[0], dtype=bool)
    for k in range(n):
        alive = ~fell
        if not alive.any():
            break
        a, b, t, f = stride(z[alive, 0], z[alive, 1], gamma, settings=settings, model=model)
        idx = np.flatnonzero(alive)
        times[idx, k] = t
        z[idx, 0] = a
        z[idx, 1] = b
        fell[idx[f != 0]] = True
    z[fell] = np.nan
    return z, times, fell


def map_jacobian(z, gamma, period=1, *, method="variational", h=FD_STEP, settings=None, model=None):
    """Jacobian of ``S^period`` at the point ``z = (theta1, theta1')`` (2x2, dimensionless).

    ``method="variational"`` (default): the product of S's Jacobians from the variational equations
    along the ``period`` steps from ``z`` (module docstring), NaN when the walker falls within them;
    ``"differences"``: Richardson-extrapolated central differences with steps ``h`` and ``h/2``
    (rad), NaN when a perturbed point falls. ``model``: a :class:`walker.models.Model` (None: the
    paper's model).
    """
    _check_gamma(gamma, model)
    period = _check_int("period", period, 1)
    if method not in JACOBIAN_METHODS:
        raise ValueError(f"method must be one of {JACOBIAN_METHODS}, got {method!r}")
    h = _checks.positive("h", h)
    _check_settings(settings)
    z = _checks.point("z", z)
    if method == "variational":
        return _variational_jacobian(z, gamma, period, settings, model)
    eye = np.eye(2)
    offsets = np.concatenate([s * hh * eye for hh in (h, 0.5 * h) for s in (1.0, -1.0)])
    end, _, _ = iterate_map(z + offsets, gamma, period, settings=settings, model=model)
    d_h = (end[0:2] - end[2:4]).T / (2.0 * h)
    d_h2 = (end[4:6] - end[6:8]).T / h
    return (4.0 * d_h2 - d_h) / 3.0


def _variational_jacobian(z, gamma, period, settings, model=None):
    jac = np.eye(2)
    a, b = float(z[0]), float(z[1])
    for _ in range(period):
        a, b, _, fall, j = stride_jacobian(a, b, gamma, settings=settings, model=model)
        if fall:
            return np.full((2, 2), np.nan)
        jac = j @ jac
    return jac


def _multipliers(jac):
    mult = np.linalg.eigvals(jac).astype(complex)
    return mult[np.argsort(-np.abs(mult), kind="stable")]


def _newton(z0, gamma, period, tol, settings, model=None, max_iter=40):
    """Newton on ``F(z) = S^p(z) - z``; returns ``(z, residual)`` or raises ValueError."""
    z = np.asarray(z0, dtype=float).copy()
    res = math.inf
    for _ in range(max_iter):
        fz, _, fell = iterate_map(z, gamma, period, settings=settings, model=model)
        if fell[0]:
            raise ValueError(f"Newton for a period-{period} orbit at gamma={gamma}: iterate fell at {z}")
        F = fz[0] - z
        res = float(np.max(np.abs(F)))
        if res <= tol:
            return z, res
        jac = map_jacobian(z, gamma, period, settings=settings, model=model)
        if not np.all(np.isfinite(jac)):
            raise ValueError(
                f"Newton at gamma={gamma}: the orbit from {z} fell (no finite Jacobian of S^{period})"
            )
        dz = np.linalg.solve(jac - np.eye(2), -F)
        # Damping: halve the step until the new point still takes `period` steps.
        for _ in range(30):
            if not iterate_map(z + dz, gamma, period, settings=settings, model=model)[2][0]:
                break
            dz *= 0.5
        if np.max(np.abs(dz)) <= 1e-15 * max(1.0, float(np.max(np.abs(z)))) and res <= min(
            1e3 * tol, TOL_MAX
        ):
            # At the rounding floor of S: accept a residual slightly above tol.
            return z, res
        z = z + dz
    raise ValueError(
        f"Newton for a period-{period} orbit at gamma={gamma} did not converge: "
        f"residual {res:.3e} > {tol:.1e}"
    )


def _minimal_period(pts, end):
    """The smallest ``d`` dividing the period with ``S^d`` back at the first point within PERIOD_TOL
    (``pts``: the period's points in order, ``end``: S^period of the first)."""
    p = pts.shape[0]
    every = np.vstack([pts, end[None, :]])
    for d in range(1, p):
        if p % d == 0 and np.max(np.abs(every[d] - every[0])) <= PERIOD_TOL:
            return d
    return p


def _solve(guess, gamma, period, tol, settings, model=None):
    z, res = _newton(guess, gamma, period, tol, settings, model)
    pts, times, end = _orbit_points(z, gamma, period, settings, model)
    d = _minimal_period(pts, end)
    if d < period:
        raise ValueError(
            f"period={period}: the orbit found at gamma={gamma} has minimal period {d} "
            f"(S^{d} returns to its point within {PERIOD_TOL:g} rad); ask for period={d}"
        )
    jac = map_jacobian(z, gamma, period, settings=settings, model=model)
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
        model=model,
    )


def _orbit_points(z, gamma, period, settings, model=None):
    pts = np.empty((period, 2))
    times = np.empty(period)
    cur = np.asarray(z, dtype=float)
    for k in range(period):
        pts[k] = cur
        a, b, t, _ = stride(cur[0], cur[1], gamma, settings=settings, model=model)
        times[k] = t
        cur = np.array([a, b])
    return pts, times, cur


def _continue_point(z0, g0, g1, period, dg_max, tol, settings, model=None):
    """Continue a fixed point of ``S^period`` from ``g0`` to ``g1`` in steps <= dg_max (secant predictor)."""
    n = max(1, int(math.ceil(abs(g1 - g0) / dg_max)))
    gs = np.linspace(g0, g1, n + 1)
    z_prev, z = None, _newton(z0, g0, period, tol, settings, model)[0]
    for k in range(1, n + 1):
        guess = z if z_prev is None else 2.0 * z - z_prev
        z_prev, z = z, _newton(guess, gs[k], period, tol, settings, model)[0]
    return z


def _long_gait_point(gamma, tol, settings, model=None):
    th = _LONG_GAIT_COEF * _LONG_GAIT_GAMMA0 ** (1.0 / 3.0)
    return _continue_point(
        np.array([th, -th]), _LONG_GAIT_GAMMA0, gamma, 1, _CONT_STEP_LONG, tol, settings, model
    )


def _model_gait_point(gamma, tol, settings, model):
    """Newton's start for the period-1 gait of a model that is not the paper's: the gait of the model
    without its feedback (the same fixed point), by :func:`walker.feedback.find_gait`'s multistart,
    else by continuation from the paper's long gait (module docstring)."""
    from .feedback import find_gait
    from .integrate import DEFAULT_SETTINGS

    base = model.without_feedback()
    cfg = (DEFAULT_SETTINGS if settings is None else settings).args()
    z = find_gait(float(gamma), base.kernel_params(), cfg, model.gait_box)
    if z is not None:
        return np.asarray(z, dtype=float)
    try:
        return _homotopy_point(gamma, tol, settings, base)
    except ValueError:
        raise ValueError(
            f"no period-1 gait of {base.label()} at gamma={gamma:g}: none found by the multistart over "
            f"{model.describe_box()}, nor by continuation from the paper's long gait; pass a guess"
        ) from None


def _homotopy_point(gamma, tol, settings, base):
    """The fixed point of ``base`` (no feedback) at ``gamma``, continued from the paper's long gait at
    ``g0 = clip(gamma, 0.002, 0.015)`` along ``s -> (g0 + s (gamma - g0), s params)``, ``s`` from 0
    to 1 in steps of at most 1/16 (halved up to 6 times where Newton fails), secant predictor."""
    g0 = min(max(float(gamma), _LONG_GAIT_GAMMA0), _HOMOTOPY_GAMMA_MAX)
    z = _long_gait_point(g0, tol, settings)
    params = base.params
    s, ds, hist = 0.0, _HOMOTOPY_STEP, [(0.0, z)]
    while s < 1.0:
        s1 = min(1.0, s + ds)
        guess = hist[-1][1]
        if len(hist) >= 2:
            (sa, za), (sb, zb) = hist[-2], hist[-1]
            guess = zb + (zb - za) * (s1 - sb) / (sb - sa)
        m1 = base.replace(**{k: s1 * v for k, v in params.items()})
        try:
            z1 = _newton(guess, g0 + s1 * (gamma - g0), 1, tol, settings, m1)[0]
        except (ValueError, np.linalg.LinAlgError):
            if ds < _HOMOTOPY_STEP / 2**6:
                raise ValueError("the continuation to the model failed") from None
            ds *= 0.5
            continue
        s = s1
        hist.append((s, z1))
    return hist[-1][1]


def _attractor_seed(gamma, period, tol, settings, model=None):
    base = periodic_orbit(gamma, 1, settings=settings, tol=tol, model=model)
    z = base.points[0] + 1e-6
    end, _, fell = iterate_map(
        z, gamma, _SEED_TRANSIENT - _SEED_TRANSIENT % period, settings=settings, model=model
    )
    if fell[0]:
        raise ValueError(f"no attractor near the period-1 gait at gamma={gamma} to seed period {period}")
    return end[0]


def periodic_orbit(gamma, period=1, guess=None, *, settings=None, tol=1e-13, model=None):
    """Periodic orbit of S by Newton's method on ``S^period(z) - z``.

    **Arguments**: ``gamma``: slope (rad); ``period``: number of steps; ``guess``: a point
    ``(theta1, theta1')`` of the orbit (or a ``(period, 2)`` array, whose first row is used); when
    None: the long-period gait by continuation (period 1), or the last point of a transient on the
    attractor (period > 1), see the module docstring. ``tol``: residual bound (rad, in
    ``(0, TOL_MAX = 1e-8]``). ``model``: a :class:`walker.models.Model` (None: the paper's model);
    the default period-1 seed of a model with any parameter nonzero is the gait of the model without
    feedback found by :func:`walker.feedback.find_gait` (the feedback keeps that fixed point), then
    Newton iterates the model itself.

    **Returns** a :class:`PeriodicOrbit` (its ``model`` the one passed). Raises ``ValueError`` when
    Newton fails (a fall, or no convergence within 40 iterations), when the orbit it finds has a
    smaller minimal period than ``period`` (e.g. the period-1 gait, found again as a period-2 orbit),
    and when a non-passive model has no gait for the multistart to find.
    """
    _check_gamma(gamma, model)
    period = _check_int("period", period, 1)
    tol = _checks.positive("tol", tol, TOL_MAX)
    _check_settings(settings)
    m = check_model(model)
    if guess is None:
        if period > 1:
            z0 = _attractor_seed(gamma, period, tol, settings, model)
        elif m.is_passive:
            z0 = _long_gait_point(gamma, tol, settings, model)
        else:
            z0 = _model_gait_point(gamma, tol, settings, m)
    else:
        z0 = _checks.point("guess", guess, rows=True)
    return _solve(z0, gamma, period, tol, settings, model)


def short_period_orbit(gamma, guess=None, *, settings=None, tol=1e-13, model=None):
    """The unstable short-period gait (period 1) at slope ``gamma``.

    Without ``guess``: continuation from Garcia et al.'s approximate point ``(0.1939, -0.2039)`` at
    gamma = 0.009 in steps of at most 5e-4. ``model``: a :class:`walker.models.Model` (None: the
    paper's model); a model with any parameter nonzero needs a ``guess`` (Garcia's point is the
    paper's; ValueError without one). **Returns** a :class:`PeriodicOrbit`.
    """
    _check_gamma(gamma, model)
    tol = _checks.positive("tol", tol, TOL_MAX)
    _check_settings(settings)
    m = check_model(model)
    if guess is None:
        if not m.is_passive:
            raise ValueError(
                f"short_period_orbit of {m.label()} needs a guess: the default seed (Garcia et al.'s "
                "short-period gait) is the paper's model's"
            )
        z0 = _continue_point(
            np.array(_SHORT_GAIT_GUESS), _SHORT_GAIT_GAMMA0, gamma, 1, _CONT_STEP_SHORT, tol, settings, model
        )
    else:
        z0 = _checks.point("guess", guess, rows=True)
    return _solve(z0, gamma, 1, tol, settings, model)


def _seed_point(start, gamma, period, tol, settings, model=None):
    if start is None:
        return periodic_orbit(gamma, period, settings=settings, tol=tol, model=model).points[0]
    if isinstance(start, PeriodicOrbit):
        return start.points[0]
    return _checks.point("start", start, rows=True)


def _slopes(name, gammas, model=None):
    """``gammas`` as a non-empty 1-D float array of slopes, each in the model's range ((0, 0.1) for
    the paper's)."""
    lo = "(" if check_model(model).slope_open_below else "["
    try:
        g = np.asarray(gammas, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be slopes (rad) in {lo}0, 0.1), got {gammas!r}") from None
    if g.size == 0:
        raise ValueError(f"{name} must hold at least one slope")
    for x in g:
        _check_gamma(x, model)
    return g


def continue_orbits(gammas, period=1, start=None, *, settings=None, tol=1e-13, model=None):
    """Natural-parameter continuation of a period-``period`` orbit over ``gammas`` (in order).

    ``start``: a :class:`PeriodicOrbit`, a point / ``(period, 2)`` array near the orbit at
    ``gammas[0]``, or None (:func:`periodic_orbit` defaults). Each solve is seeded by a secant
    extrapolation of the last two converged solutions. ``model``: a :class:`walker.models.Model`
    (None: the paper's model). **Returns** an :class:`OrbitBranch`.
    """
    gammas = _slopes("gammas", gammas, model)
    period = _check_int("period", period, 1)
    tol = _checks.positive("tol", tol, TOL_MAX)
    _check_settings(settings)
    n = gammas.size
    pts = np.full((n, period, 2), np.nan)
    times = np.full((n, period), np.nan)
    mult = np.full((n, 2), np.nan + 0j)
    stable = np.zeros(n, dtype=bool)
    resid = np.full(n, np.nan)
    ok = np.zeros(n, dtype=bool)
    hist = []  # (gamma, point) of converged solves
    z0 = _seed_point(start, gammas[0], period, tol, settings, model)
    for i, g in enumerate(gammas):
        guess = z0 if not hist else hist[-1][1]
        if len(hist) >= 2:
            (ga, za), (gb, zb) = hist[-2], hist[-1]
            guess = zb + (zb - za) * (g - gb) / (gb - ga)
        try:
            orb = _solve(guess, g, period, tol, settings, model)
        except ValueError:
            continue
        pts[i], times[i], mult[i] = orb.points, orb.step_times, orb.multipliers
        stable[i], resid[i], ok[i] = orb.stable, orb.residual, True
        hist.append((g, orb.points[0]))
    return OrbitBranch(gammas, int(period), pts, times, mult, stable, resid, ok, model)
