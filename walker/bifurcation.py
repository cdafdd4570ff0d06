"""The route to the boundary crisis: attractors followed in gamma, the crisis slope, transient chaos.

Coordinates: points of T(H) as ``(theta1, theta1')`` (rad, rad per sqrt(l/g)); slopes in rad;
lifetimes in steps.

The generic pieces take a *map*: a callable ``step(points) -> (next_points, escaped)`` on an
``(m, d)`` array, where ``escaped[i]`` means the step from ``points[i]`` left the domain (for the
walker: a fall). They are checked on the logistic map ``x -> r x (1 - x)``, whose boundary crisis is
at ``r = 4`` (above it orbits leave [0, 1], with mean escape time ``~ pi (r - 4)^(-1/2)``). The walker
wrappers plug in :func:`walker.stride` (through the compiled :func:`walker.count_steps_serial`).

**Crisis criterion** (:func:`attractor_survives`): ``n_seeds`` points taken evenly along samples of
the attractor at a slightly smaller slope ``gamma_ref`` and perturbed by Gaussian noise (1e-9 rad,
seeded) all take ``n_steps`` steps at ``gamma``. Below the crisis the attractor attracts them and
they walk forever; above it their mean lifetime ``tau(gamma)`` is finite, and the criterion fails with
probability about ``1 - exp(-n_seeds n_steps / tau)``. The bracket of :func:`bisect_crisis` therefore
locates the slope where ``tau ~ n_seeds n_steps``: an upper estimate of gamma_c, above it by about
``(C / (n_seeds n_steps))^(1/alpha)`` (``tau = C (gamma - gamma_c)^(-alpha)``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _checks
from ._checks import integer as _check_int
from ._checks import positive as _check_positive
from .attractor import attractor, perturbed_starts
from .orbits import _slopes
from .stride import ORBIT_N_MAX, _check_gamma, count_steps_serial, orbit, stride
from .stride import check_settings as _check_settings

__all__ = [
    "AttractorSweep",
    "Crisis",
    "LifetimeFit",
    "follow_attractor",
    "follow_attractors",
    "escape_times",
    "survives_all",
    "bisect_crisis",
    "logistic_step",
    "walker_step",
    "attractor_survives",
    "locate_crisis",
    "transient_lifetimes",
    "EscapePaths",
    "escape_paths",
    "fit_lifetime_exponent",
]


@dataclass(frozen=True)
class AttractorSweep:
    """Attractors over ``gammas`` (length G), each seeded with the last sample of the previous one.

    ``points`` ``(G, n_samples, 2)`` and ``step_times`` ``(G, n_samples)`` (NaN-padded where the
    walker fell), ``period`` ``(G,)`` (0: not periodic), ``lyapunov`` ``(G,)`` per step,
    ``multipliers`` ``(G, 2)`` complex (of S^period; NaN when not periodic), ``fell`` ``(G,)``.
    """

    gammas: np.ndarray
    points: np.ndarray
    step_times: np.ndarray
    period: np.ndarray
    lyapunov: np.ndarray
    multipliers: np.ndarray
    fell: np.ndarray


@dataclass(frozen=True)
class Crisis:
    """Bracket ``(lo, hi)`` of the boundary crisis (rad): the criterion holds at lo, fails at hi.

    ``gamma_ref``: slope of the attractor the starts were taken from; ``n_steps``, ``n_seeds``,
    ``noise``: the criterion's settings; ``criterion``: it in words.
    """

    lo: float
    hi: float
    gamma_ref: float
    n_steps: int
    n_seeds: int
    noise: float
    criterion: str


@dataclass(frozen=True)
class LifetimeFit:
    """Least-squares fit ``log tau = log C - alpha log(gamma - gamma_c)``.

    ``alpha`` and its standard error ``alpha_err``; ``log_prefactor`` (log C) and its error;
    ``rms``: residual RMS in log tau; ``n``: number of points.
    """

    alpha: float
    alpha_err: float
    log_prefactor: float
    log_prefactor_err: float
    rms: float
    n: int


def follow_attractor(
    gammas, n_transient, n_samples, *, seed=None, start=None, max_period=64, settings=None, model=None
):
    """Sweep the attractor over ``gammas`` (in the given order).

    Each attractor starts from the last sample of the previous gamma's (``start``, or the default of
    :func:`walker.attractor.attractor`, for the first one and after a fall); if that start falls, the
    default start is tried once more. A slope where both fall, or where no start exists (no period-1
    gait to start from), is recorded as fallen. **Returns** :class:`AttractorSweep`.
    """
    gammas = _slopes("gammas", gammas, model)
    # Checked here, not left to attractor(): its ValueErrors are caught below as "fell".
    n_transient = _check_int("n_transient", n_transient, 0, ORBIT_N_MAX)
    n_samples = _check_int("n_samples", n_samples, 1, ORBIT_N_MAX)
    max_period = _check_int("max_period", max_period, 1)
    _check_settings(settings)
    start = None if start is None else _checks.point("start", start)
    pts, times, period, lyap, mult, fell = follow_attractors(
        [(g, model) for g in gammas], n_transient, n_samples, seed, start, max_period, settings
    )
    return AttractorSweep(gammas, pts, times, period, lyap, mult, fell)


def follow_attractors(pairs, n_transient, n_samples, seed, start, max_period, settings):
    """The attractor at each ``(gamma, model)`` of ``pairs`` (in order), each seeded with the last
    sample of the previous one (``start``, or the default start, for the first and after a fall; a
    fall from the previous sample retries the default start once; a ValueError -- no gait to start
    from -- counts as a fall). Returns ``(points, step_times, period, lyapunov, multipliers, fell)``
    with the shapes of :class:`AttractorSweep`: the one loop of :func:`follow_attractor` and
    :func:`walker.follow_parameter`."""
    g_n = len(pairs)
    pts = np.full((g_n, n_samples, 2), np.nan)
    times = np.full((g_n, n_samples), np.nan)
    period = np.zeros(g_n, dtype=int)
    lyap = np.full(g_n, np.nan)
    mult = np.full((g_n, 2), np.nan + 0j)
    fell = np.zeros(g_n, dtype=bool)
    z = start
    for i, (g, model) in enumerate(pairs):
        try:
            a = attractor(
                g,
                n_transient,
                n_samples,
                seed,
                start=z,
                max_period=max_period,
                settings=settings,
                model=model,
            )
            if a.fell and z is not None:
                # The previous attractor can lie outside this slope's basin (coarse sweeps): retry
                # from the default start near the period-1 gait.
                a = attractor(
                    g, n_transient, n_samples, seed, max_period=max_period, settings=settings, model=model
                )
        except ValueError:
            fell[i], z = True, None
            continue
        fell[i], period[i], lyap[i] = a.fell, a.period, a.lyapunov
        if a.fell:
            z = None
            continue
        pts[i], times[i] = a.points, a.step_times
        if a.orbit is not None:
            mult[i] = a.orbit.multipliers
        z = a.points[-1]
    return pts, times, period, lyap, mult, fell


def escape_times(step, starts, n_max):
    """Number of steps each start takes before escaping, capped at ``n_max``.

    ``step``: map callable (module docstring); ``starts``: ``(m, d)`` or ``(m,)``. Returns int64
    ``(m,)``; a value of ``n_max`` means the orbit had not escaped (censored).
    """
    n_max = _check_int("n_max", n_max, 0)
    z = np.array(starts, dtype=float)
    if z.ndim == 1:
        z = z[:, None]
    counts = np.full(z.shape[0], n_max, dtype=np.int64)
    alive = np.arange(z.shape[0])
    for k in range(n_max):
        if alive.size == 0:
            break
        nxt, esc = step(z[alive])
        counts[alive[esc]] = k
        z[alive] = nxt
        alive = alive[~esc]
    return counts


def survives_all(step, starts, n_steps):
    """True when every start takes ``n_steps`` steps of ``step`` without escaping."""
    return bool(np.all(escape_times(step, starts, n_steps) >= n_steps))


def bisect_crisis(survives, lo, hi, tol):
    """Bisection of a predicate that holds below a crisis and fails above it.

    Checks ``survives(lo)`` and ``not survives(hi)`` (``ValueError`` otherwise), then halves the
    bracket until ``hi - lo <= tol`` (or until it cannot shrink in floating point). **Returns**
    ``(lo, hi)``; ``ValueError`` for non-finite ends, ``lo >= hi`` or ``tol`` not positive finite.
    """
    lo, hi = float(lo), float(hi)
    tol = _check_positive("tol", tol)
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise ValueError(f"need lo < hi, got [{lo}, {hi}]")
    if not survives(lo):
        raise ValueError(f"the predicate fails at the lower end {lo}: not below the crisis")
    if survives(hi):
        raise ValueError(f"the predicate holds at the upper end {hi}: not above the crisis")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if not lo < mid < hi:  # tol below the float spacing at the crisis: the bracket cannot shrink
            break
        if survives(mid):
            lo = mid
        else:
            hi = mid
    return lo, hi


def logistic_step(r):
    """The logistic map ``x -> r x (1 - x)`` as a map callable; escaped: the image leaves [0, 1]."""

    def step(x):
        with np.errstate(over="ignore"):  # far outside [0, 1] the image overflows: escaped anyway
            y = r * x * (1.0 - x)
        return y, ((y < 0.0) | (y > 1.0))[:, 0]

    return step


def walker_step(gamma, *, settings=None, model=None):
    """The stride map S at ``gamma`` as a map callable on ``(m, 2)`` points; escaped: a fall."""

    def step(z):
        a, b, _, f = stride(z[:, 0], z[:, 1], gamma, settings=settings, model=model)
        return np.stack([a, b], axis=-1), f != 0

    return step


_COUNT_CAP = 32767  # the largest cap count_steps accepts (int16 counts)


def transient_lifetimes(gamma, starts, n_max, *, settings=None, model=None):
    """Steps taken before falling at ``gamma`` from each of ``starts`` ``(m, 2)``, capped at
    ``n_max`` (a value of n_max is censored). Returns int64 ``(m,)``.

    Runs the compiled step counter in chunks of at most 32767 steps, restarting the survivors from
    where they stopped, so ``n_max`` is not limited by its int16 counts."""
    _check_gamma(gamma, model)
    left = _check_int("n_max", n_max, 0)
    _check_settings(settings)
    z = _checks.points("starts", starts)
    total = np.zeros(z.shape[0], dtype=np.int64)
    alive = np.arange(z.shape[0])
    while left > 0 and alive.size:
        cap = min(left, _COUNT_CAP)
        steps, th, dth, _ = count_steps_serial(
            z[alive, 0], z[alive, 1], gamma, cap, settings=settings, model=model
        )
        total[alive] += steps
        walking = steps >= cap
        z[alive, 0], z[alive, 1] = th, dth
        alive = alive[walking]
        left -= cap
    return total


@dataclass(frozen=True)
class EscapePaths:
    """How orbits leave: ``last_points`` ``(m, n_back, 2)``: the last ``n_back`` points of T(H)
    reached (the final row is where the failing step started; NaN-padded for short orbits),
    ``causes`` ``(m,)``: fall cause codes (``walker.FALL_CAUSES``; 0: still walking at n_max),
    ``lifetimes`` ``(m,)``: steps taken."""

    last_points: np.ndarray
    causes: np.ndarray
    lifetimes: np.ndarray


def escape_paths(gamma, starts, n_max, n_back=3, *, settings=None, model=None):
    """Replay the orbits from ``starts`` ``(m, 2)`` at ``gamma`` (up to ``n_max`` steps) and keep the
    last ``n_back`` points before each fall. **Returns** :class:`EscapePaths`."""
    _check_gamma(gamma, model)
    n_max = _check_int("n_max", n_max, 0, ORBIT_N_MAX)
    n_back = _check_int("n_back", n_back, 1)
    _check_settings(settings)
    z = _checks.points("starts", starts)
    last = np.full((z.shape[0], n_back, 2), np.nan)
    causes = np.zeros(z.shape[0], dtype=int)
    life = np.zeros(z.shape[0], dtype=np.int64)
    for i, (a, b) in enumerate(z):
        pts, _, cause = orbit(a, b, gamma, int(n_max), settings=settings, model=model)
        tail = pts[-n_back:]
        last[i, n_back - tail.shape[0] :] = tail
        causes[i], life[i] = cause, pts.shape[0] - 1
    return EscapePaths(last, causes, life)


def attractor_survives(gamma, start, n_steps, n_seeds, *, noise=1e-9, seed=0, settings=None, model=None):
    """The crisis criterion (module docstring): ``n_seeds`` points evenly along ``start``
    (``(m, 2)`` attractor samples of a slightly smaller slope), perturbed by ``noise`` rad
    (``default_rng(seed)``), all take ``n_steps`` steps at ``gamma``. Returns bool."""
    n_steps = _check_int("n_steps", n_steps, 0)
    n_seeds = _check_int("n_seeds", n_seeds, 1)
    z = perturbed_starts(start, n_seeds, noise, seed)
    return bool(np.all(transient_lifetimes(gamma, z, n_steps, settings=settings, model=model) >= n_steps))


def locate_crisis(
    gamma_ref,
    lo,
    hi,
    *,
    tol=1e-7,
    n_steps=10000,
    n_seeds=20,
    n_transient=2000,
    n_samples=2000,
    noise=1e-9,
    seed=0,
    settings=None,
    model=None,
):
    """Boundary crisis of the walker by :func:`bisect_crisis` on :func:`attractor_survives`.

    The starts are samples of the attractor at ``gamma_ref`` (below the crisis). **Returns** a
    :class:`Crisis` with ``hi - lo <= tol``. Raises ``ValueError`` if the attractor at gamma_ref fell.
    """
    ref = attractor(gamma_ref, n_transient, n_samples, seed, settings=settings, model=model)
    if ref.fell:
        raise ValueError(f"no attractor at gamma_ref={gamma_ref}")

    def survives(g):
        return attractor_survives(
            g, ref.points, n_steps, n_seeds, noise=noise, seed=seed, settings=settings, model=model
        )

    a, b = bisect_crisis(survives, lo, hi, tol)
    text = (
        f"{n_seeds} starts evenly along {n_samples} attractor samples at gamma={gamma_ref}, "
        f"perturbed by N(0, {noise:g}) rad, all take {n_steps} steps"
    )
    return Crisis(a, b, float(gamma_ref), int(n_steps), int(n_seeds), float(noise), text)


def fit_lifetime_exponent(gammas, mean_lifetimes, gamma_c):
    """Fit ``mean lifetime ~ C (gamma - gamma_c)^(-alpha)`` by least squares in log-log.

    All ``gammas`` must exceed ``gamma_c``. Standard errors from the residual variance
    (``n - 2`` degrees of freedom; 0 for exactly two points). **Returns** :class:`LifetimeFit`.
    """
    g = np.asarray(gammas, dtype=float).ravel()
    tau = np.asarray(mean_lifetimes, dtype=float).ravel()
    if g.size != tau.size or g.size < 2:
        raise ValueError("need at least two (gamma, lifetime) pairs of equal length")
    gamma_c = _checks.real("gamma_c", gamma_c)
    if not (np.all(np.isfinite(g)) and np.all(np.isfinite(tau))):
        raise ValueError("gammas, lifetimes and gamma_c must be finite")
    if np.any(g <= gamma_c) or np.any(tau <= 0):
        raise ValueError("gammas must exceed gamma_c and lifetimes must be positive")
    x = np.log(g - gamma_c)
    y = np.log(tau)
    design = np.stack([np.ones_like(x), -x], axis=1)
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    resid = y - design @ coef
    dof = g.size - 2
    s2 = float(resid @ resid) / dof if dof > 0 else 0.0
    # an exact or nearly degenerate fit can leave a rounding-negative variance: it is 0
    var = np.maximum(np.diag(s2 * np.linalg.inv(design.T @ design)), 0.0)
    return LifetimeFit(
        alpha=float(coef[1]),
        alpha_err=float(np.sqrt(var[1])),
        log_prefactor=float(coef[0]),
        log_prefactor_err=float(np.sqrt(var[0])),
        rms=float(np.sqrt(np.mean(resid**2))),
        n=int(g.size),
    )
