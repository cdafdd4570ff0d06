"""The attractor of S at one slope: samples, period, largest Lyapunov exponent.

Coordinates: points of T(H) as ``(theta1, theta1')`` (rad, rad per sqrt(l/g)); step times in
sqrt(l/g); Lyapunov exponents per step (natural log).

**Period detection**: the smallest ``p <= max_period`` with ``|z_{k+p} - z_k|_inf <= period_tol``
(default 1e-9 rad) for every ``k`` among the last ``max(2 p, 32)`` samples (``n_samples`` must leave
room for that). A detected orbit is then refined by Newton on ``S^p``.

**Lyapunov exponent**: tangent-map method. At every sample ``z_k`` the Jacobian ``J_k`` of S comes
from central differences with step ``LYAP_FD_STEP`` (1e-6; the error, ~1e-10, is far below what a
finite average resolves); a tangent vector is pushed through ``J_k`` and renormalized every step, and
the exponent is the mean of ``log |J_k v_k|``. All ``4 n_samples`` perturbed points go through S in
one vectorized call.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _checks
from ._checks import integer as _check_int
from .orbits import PERIOD_TOL, PeriodicOrbit, periodic_orbit
from .stride import _check_gamma, orbit, stride
from .stride import check_settings as _check_settings

__all__ = [
    "Attractor",
    "attractor",
    "detect_period",
    "lyapunov_exponent",
    "perturbed_starts",
    "LYAP_FD_STEP",
    "PERIOD_TOL",
]

LYAP_FD_STEP = 1e-6
_START_NOISE = 1e-6


@dataclass(frozen=True)
class Attractor:
    """Samples of the attractor of S at slope ``gamma``.

    ``points``: ``(n, 2)`` samples ``(theta1, theta1')`` after the transient (fewer rows, or the
    transient's points, when the walker fell); ``step_times``: ``(n,)`` duration of the step from each
    sample; ``period``: 0 when no period up to ``max_period`` was detected; ``lyapunov``: largest
    Lyapunov exponent per step (NaN if it fell); ``orbit``: the Newton-refined :class:`PeriodicOrbit`
    when ``period > 0``, else None; ``fell``: the walker fell during transient or sampling;
    ``model``: the :class:`walker.models.Model` passed (None: the paper's model).
    """

    gamma: float
    points: np.ndarray
    step_times: np.ndarray
    period: int
    lyapunov: float
    orbit: PeriodicOrbit | None
    fell: bool
    model: object = None


def detect_period(points, max_period=64, tol=PERIOD_TOL):
    """Smallest period ``p <= max_period`` of the tail of ``points`` ``(n, 2)``; 0 when none.

    Criterion: ``max |z_{k+p} - z_k| <= tol`` over the last ``max(2 p, 32)`` samples (module docstring).
    """
    z = _checks.points("points", points, finite=False)
    max_period = _check_int("max_period", max_period, 1)
    tol = _checks.positive("tol", tol)
    n = z.shape[0]
    for p in range(1, max_period + 1):
        w = max(2 * p, 32)
        if n < w + p:
            break
        tail = z[n - w - p :]
        if np.max(np.abs(tail[p:] - tail[:-p])) <= tol:
            return p
    return 0


def lyapunov_exponent(points, gamma, *, h=LYAP_FD_STEP, settings=None, model=None):
    """Largest Lyapunov exponent (per step) along the samples ``points`` ``(n, 2)`` of an orbit of S.

    Tangent-map method with renormalization (module docstring). Steps whose finite-difference points
    fell are skipped. Returns NaN for fewer than 2 usable steps. ``model``: a
    :class:`walker.models.Model` (None: the paper's model).
    """
    _check_gamma(gamma, model)
    h = _checks.positive("h", h)
    _check_settings(settings)
    z = _checks.points("points", points)
    n = z.shape[0]
    offsets = np.array([[h, 0.0], [-h, 0.0], [0.0, h], [0.0, -h]])
    pts = (z[:, None, :] + offsets[None, :, :]).reshape(-1, 2)
    a, b, _, _ = stride(pts[:, 0], pts[:, 1], gamma, settings=settings, model=model)
    img = np.stack([a, b], axis=-1).reshape(n, 4, 2)
    jac = np.stack([(img[:, 0] - img[:, 1]), (img[:, 2] - img[:, 3])], axis=-1) / (2.0 * h)
    v = np.array([1.0, 1.0]) / np.sqrt(2.0)
    logs = []
    for k in range(n):
        if not np.all(np.isfinite(jac[k])):
            continue
        w = jac[k] @ v
        norm = float(np.hypot(w[0], w[1]))
        if norm == 0.0:
            return -np.inf
        logs.append(np.log(norm))
        v = w / norm
    if len(logs) < 2:
        return float("nan")
    # Drop the first tenth: the tangent vector needs a few steps to align with the unstable direction.
    skip = len(logs) // 10
    return float(np.mean(logs[skip:]))


def _default_start(gamma, seed, settings, model=None):
    rng = np.random.default_rng(seed)
    base = periodic_orbit(gamma, 1, settings=settings, model=model).points[0]
    return base + _START_NOISE * rng.standard_normal(2)


def attractor(
    gamma,
    n_transient,
    n_samples,
    seed=None,
    *,
    start=None,
    max_period=64,
    settings=None,
    period_tol=PERIOD_TOL,
    model=None,
):
    """Attractor of S at ``gamma`` reached from ``start``.

    **Arguments**: ``n_transient`` steps are discarded, then ``n_samples`` points are kept.
    ``start``: ``(theta1, theta1')``; None: the period-1 long gait at ``gamma`` (by continuation,
    :func:`walker.orbits.periodic_orbit`) plus a perturbation of 1e-6 rad drawn from
    ``numpy.random.default_rng(seed)``. ``max_period``, ``period_tol``: period detection.
    ``model``: a :class:`walker.models.Model` (None: the paper's model).

    **Returns** an :class:`Attractor`. Raises ``ValueError`` for a slope outside the model's range, a
    non-integer or negative ``n_transient``, ``n_samples < 1``, ``max_period < 1`` or a non-finite
    ``start``.
    """
    _check_gamma(gamma, model)
    n_transient = _check_int("n_transient", n_transient, 0)
    n_samples = _check_int("n_samples", n_samples, 1)
    max_period = _check_int("max_period", max_period, 1)
    period_tol = _checks.positive("period_tol", period_tol)
    _check_settings(settings)
    if start is not None:
        start = _checks.point("start", start)
    z0 = _default_start(gamma, seed, settings, model) if start is None else start
    pts, _, fall = orbit(z0[0], z0[1], gamma, int(n_transient), settings=settings, model=model)
    if fall != 0:
        nan_times = np.full(pts.shape[0], np.nan)
        return Attractor(float(gamma), pts, nan_times, 0, float("nan"), None, True, model)
    pts, times, fall = orbit(pts[-1, 0], pts[-1, 1], gamma, int(n_samples), settings=settings, model=model)
    k = times.size
    samples, times = pts[:k], times[:k]
    if fall != 0:
        return Attractor(float(gamma), samples, times, 0, float("nan"), None, True, model)
    period = detect_period(samples, max_period, period_tol)
    orb = None
    if period > 0:
        orb = periodic_orbit(gamma, period, samples[-period], settings=settings, model=model)
    lyap = lyapunov_exponent(samples, gamma, settings=settings, model=model)
    return Attractor(float(gamma), samples, times, int(period), lyap, orb, False, model)


def perturbed_starts(points, n, noise, seed=None):
    """``n`` points taken evenly from ``points`` ``(m, 2)`` plus Gaussian noise of size ``noise`` (rad).

    Returns an ``(n, 2)`` array; the noise comes from ``numpy.random.default_rng(seed)``. Raises
    ``ValueError`` for no points or non-finite ones, ``n`` not an integer >= 0, or ``noise`` not a
    finite number >= 0.
    """
    z = _checks.points("points", points)
    n = _check_int("n", n, 0)
    if z.shape[0] == 0:
        raise ValueError("points must be a non-empty (m, 2) array of finite points")
    if _checks.real("noise", noise) < 0:
        raise ValueError(f"noise must be a finite number >= 0, got {noise!r}")
    idx = np.linspace(0, z.shape[0] - 1, n).round().astype(int)
    rng = np.random.default_rng(seed)
    return z[idx] + noise * rng.standard_normal((n, 2))
