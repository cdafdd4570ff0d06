"""Monte Carlo of the walker on rough terrain: steps to fall from the attractor and over a grid.

Coordinates: points of T(H) as ``(theta1, theta1')`` (rad, rad per sqrt(l/g)); slopes in rad.

**What is counted**: ``steps`` is the number of successful strides before the fall -- the
``steps`` of :func:`walker.count_steps` -- so the stride that fails is not counted, a walker that
falls on its first stride has 0 steps, and ``P(steps >= n)`` is the probability of still being on
T(H) after ``n`` strides. The Markov chain counts the same way (:mod:`walker.terrain.cells`).

**Streams**: each walker has a stream index (its slopes are the Philox stream keyed by
``(seed, index)`` of :func:`walker.noisy_count_steps`): walker ``w`` of the attractor run has index
``w``; walker ``k`` of grid point ``p`` (a global point index, e.g. the flat index in the whole
grid) has index ``p K + k``. A point's result therefore depends on nothing but its point index, the
seed and its start -- not on the tile, the chunk, the thread count or the order of computation.

**Walkers at the cap** (right-censoring): the counter's counts are int16, so a call stops at
``n_max <= 32767``. A walker still walking then is continued from its end state, for up to
``max_rounds`` calls in all, round ``r >= 1`` keyed by an independent seed (:func:`round_seed`): the
continued slopes are new independent draws, so the total is distributed as one long walk (not
the same realisation as one call with a larger cap would give). Walkers still walking after
``n_cap = n_max max_rounds`` strides are *censored*: they are counted, never dropped. The grid map
then reports the restricted mean ``E[min(steps, n_cap)]`` with the censored count per point (a lower
bound where it is not 0; at ``sigma = 0`` it is exactly the deterministic counts); the attractor run
adds a geometric tail fitted to the survival curve (:func:`survival_summary`), and says so.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np

from .. import _checks
from .._checks import N_MAX
from ..noise import noisy_count_steps
from ..orbits import _check_int
from ..stride import _check_gamma
from .chain import attractor_starts
from .slopes import check_sigma

__all__ = [
    "N_MAX",
    "Survival",
    "AttractorLifetime",
    "LifetimeMap",
    "round_seed",
    "walk",
    "survival_summary",
    "attractor_lifetime",
    "lifetime_map",
]

_CHUNK = 1 << 18  # walkers per call of the counter: bounds the temporaries (about 30 MB)
_Z95 = 1.959963984540054


class Survival(NamedTuple):
    """Survival curve ``P(steps >= n)`` for ``n = 0 .. len - 1`` (steps: successful strides).

    ``p``: the fraction of walkers with ``steps >= n`` (exact where ``n <= n_cap``: censoring
    happens only there); ``lower``, ``upper``: pointwise 95 % Wilson score interval (binomial:
    every walker is observed up to ``n_cap``); ``n_walkers``.
    """

    n: np.ndarray
    p: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    n_walkers: int


class AttractorLifetime(NamedTuple):
    """Steps to fall from the attractor (module docstring: what is counted).

    ``mean``, ``sem``: mean successful strides before the fall over all walkers and its standard
    error (sample standard deviation / sqrt(N)); ``starts`` ``(p, 2)``: the start points (those of
    the periodic orbit, or attractor samples), walker ``w`` starting at ``starts[w % p]``;
    ``start_mean``, ``start_sem`` ``(p,)``: the same per start; ``survival``: :class:`Survival`;
    ``n_censored``: walkers still walking at ``n_cap``; ``tail``: the mean includes the geometric
    tail fitted for them (``n_censored > 0``); ``steps`` ``(N,)`` int64: every walker's count
    (censored ones at ``n_cap``); ``gamma``, ``sigma`` (rad), ``n_walkers``, ``seed``, ``n_cap``;
    ``strides``: strides simulated; ``seconds``: wall time.
    """

    mean: float
    sem: float
    starts: np.ndarray
    start_mean: np.ndarray
    start_sem: np.ndarray
    survival: Survival
    n_censored: int
    tail: bool
    steps: np.ndarray
    gamma: float
    sigma: float
    n_walkers: int
    seed: int
    n_cap: int
    strides: int
    seconds: float


class LifetimeMap(NamedTuple):
    """Steps to fall over points of T(H), ``n_walkers`` walkers per point (arrays: the points' shape).

    ``mean_steps`` (float64): mean of ``min(steps, n_cap)`` over the walkers; ``sem_steps``
    (float64): its standard error (NaN for one walker); ``p_survive`` (float64): fraction of walkers
    with ``steps >= n_survive``; ``n_censored`` (int32): walkers still walking at ``n_cap`` (where
    > 0, ``mean_steps`` is a lower bound). Scalars: ``gamma``, ``sigma`` (rad), ``n_walkers``,
    ``n_survive``, ``n_cap``, ``seed``, ``strides`` (simulated).
    """

    mean_steps: np.ndarray
    sem_steps: np.ndarray
    p_survive: np.ndarray
    n_censored: np.ndarray
    gamma: float
    sigma: float
    n_walkers: int
    n_survive: int
    n_cap: int
    seed: int
    strides: int


def _check_seed(seed):
    return int(_checks.seed(seed))


def round_seed(seed, r):
    """The Philox key of continuation round ``r`` (``r = 0``: ``seed`` itself): an independent
    stream for each round (``numpy.random.SeedSequence([seed, r])``), so a continued walker's
    further slopes are fresh draws, not a replay of its first ones."""
    if r == 0:
        return int(seed)
    return int(np.random.SeedSequence([int(seed), int(r)]).generate_state(1, dtype=np.uint64)[0])


def walk(
    theta1,
    dtheta1,
    gamma,
    sigma,
    index,
    *,
    seed=0,
    n_max=N_MAX,
    max_rounds=64,
    settings=None,
    parallel=True,
    counter=None,
    model=None,
):
    """Successful strides before the fall of walkers from flat arrays of starts (module docstring).

    **Arguments**: ``theta1``, ``dtheta1`` ``(n,)``: starts on T(H) (rad, rad per sqrt(l/g));
    ``gamma``, ``sigma``: the slope law (rad); ``index`` ``(n,)``: stream indices (integers >= 0);
    ``n_max``: cap of one counter call (1..32767); ``max_rounds``: calls at most; ``counter``: a
    function with the signature of :func:`walker.noisy_count_steps` (default; tests pass
    stand-ins); ``parallel``: passed to it; ``model``: a :class:`walker.models.Model` (None: the
    paper's model), passed to the counter as ``model=`` when not None.

    **Returns** ``(steps, censored, strides)``: int64 ``(n,)`` totals (censored walkers at
    ``n_max max_rounds``), bool ``(n,)``, and the number of strides simulated.
    """
    count = noisy_count_steps if counter is None else counter
    extra = {} if model is None else {"model": model}
    n_max = _checks.n_max(n_max)
    max_rounds = _check_int("max_rounds", max_rounds, 1)
    seed = _check_seed(seed)
    th = np.array(theta1, dtype=float).ravel()
    dth = np.array(dtheta1, dtype=float).ravel()
    raw = np.asarray(index)
    if (
        raw.dtype.kind not in "iu"
        or raw.size != th.size
        or dth.size != th.size
        or (raw.size and raw.min() < 0)
    ):
        raise ValueError("theta1, dtheta1 and index must be flat arrays of one length, index integers >= 0")
    idx = raw.astype(np.uint64).ravel()
    total = np.zeros(th.size, dtype=np.int64)
    alive = np.arange(th.size)
    strides = 0
    for r in range(max_rounds):
        if alive.size == 0:
            break
        s, a, b, f = count(
            th[alive],
            dth[alive],
            gamma,
            sigma,
            n_max,
            seed=round_seed(seed, r),
            settings=settings,
            start_index=idx[alive],
            parallel=parallel,
            **extra,
        )
        s = np.asarray(s, dtype=np.int64)
        total[alive] += s
        # a stride that failed was simulated too
        strides += int(s.sum()) + int(np.count_nonzero(np.asarray(f) != 0))
        walking = np.asarray(f) == 0
        th[alive], dth[alive] = a, b
        alive = alive[walking]
    censored = np.zeros(th.size, dtype=bool)
    censored[alive] = True
    return total, censored, strides


def _wilson(k, n):
    p = k / n
    den = 1.0 + _Z95**2 / n
    mid = (p + _Z95**2 / (2 * n)) / den
    half = _Z95 * np.sqrt(p * (1 - p) / n + _Z95**2 / (4 * n * n)) / den
    return np.clip(mid - half, 0.0, 1.0), np.clip(mid + half, 0.0, 1.0)


def survival_summary(steps, censored, n_cap):
    """Mean, standard error and survival curve of the strides before the fall.

    **Arguments**: ``steps`` ``(N,)`` int: each walker's count (censored walkers at ``n_cap``);
    ``censored`` ``(N,)`` bool: still walking at ``n_cap``.

    **Returns** ``(mean, sem, survival, tail)``. Without censoring: the sample mean and
    ``std(ddof=1) / sqrt(N)``. With censoring (``tail = True``): after its transient the survival
    curve decays geometrically, ``P(steps >= n) ~ c q^n`` (``q = lambda2`` of the chain); ``q`` is
    fitted by maximum likelihood over the second half of ``[0, n_cap]`` (falls per stride taken
    there, the failing strides included) and each censored walker is credited
    ``n_cap + q / (1 - q)`` (the geometric law's mean further strides); ``sem`` is then that of
    the completed sample and does not include the fit's uncertainty. ``ValueError`` for no walkers.
    """
    steps = np.asarray(steps, dtype=np.int64).ravel()
    censored = np.asarray(censored, dtype=bool).ravel()
    n = steps.size
    if n == 0:
        raise ValueError("no walkers")
    top = int(steps.max())
    # counts[j] = walkers with steps == j; P(steps >= n) is the reversed cumulative sum
    at_least = np.cumsum(np.bincount(steps, minlength=top + 1)[::-1])[::-1]
    p = at_least / n
    lo, hi = _wilson(at_least, n)
    surv = Survival(np.arange(top + 1), p, lo, hi, n)
    vals = steps.astype(float)
    tail = bool(censored.any())
    if tail:
        start = n_cap // 2
        # strides at risk in [start, n_cap) and falls there, from the walkers that reached start
        reached = steps >= start
        at_risk = float(np.sum(np.minimum(steps[reached], n_cap) - start))
        falls = int(np.sum(reached & ~censored))
        q = 1.0 - falls / (at_risk + falls) if falls > 0 else 1.0
        vals[censored] = n_cap + (q / (1.0 - q) if q < 1.0 else math.inf)
    mean = float(vals.mean())
    sem = float(vals.std(ddof=1) / math.sqrt(n)) if n > 1 else math.nan
    return mean, sem, surv, tail


def _check_walk_args(gamma, sigma, n_walkers, n_max, max_rounds, seed, model=None):
    gamma, sigma = _check_gamma(gamma, model), check_sigma(sigma)
    n_walkers = _check_int("n_walkers", n_walkers, 1)
    n_max = _checks.n_max(n_max)
    max_rounds = _check_int("max_rounds", max_rounds, 1)
    return gamma, sigma, n_walkers, n_max, max_rounds, _check_seed(seed)


def attractor_lifetime(
    gamma,
    sigma,
    n_walkers,
    *,
    attractor=None,
    seed=0,
    n_max=N_MAX,
    max_rounds=16,
    settings=None,
    parallel=True,
    counter=None,
    model=None,
):
    """Monte Carlo of the steps to fall from the attractor on rough terrain.

    **Arguments**: ``gamma``: mean slope (rad, in (0, 0.1)); ``sigma``: its standard deviation
    (rad, >= 0); ``n_walkers``: walkers (>= 1; reported numbers use >= 1000), spread evenly over
    the start points (:func:`walker.terrain.chain.attractor_starts`: the periodic orbit's points,
    or attractor samples when chaotic; ``attractor``: a :class:`walker.Attractor` to take them from);
    ``seed``: Philox key; ``n_max``, ``max_rounds``, ``counter``, ``parallel``, ``model``: as in
    :func:`walk` (the default attractor is the model's).

    **Returns** an :class:`AttractorLifetime`. ``ValueError`` for a slope outside (0, 0.1),
    ``sigma`` negative or non-finite, ``n_walkers < 1``, ``n_max`` outside 1..32767,
    ``max_rounds < 1`` or a seed outside [0, 2^64).
    """
    t0 = time.perf_counter()
    gamma, sigma, n_walkers, n_max, max_rounds, seed = _check_walk_args(
        gamma, sigma, n_walkers, n_max, max_rounds, seed, model
    )
    starts = attractor_starts(gamma, attractor, settings=settings, model=model)
    which = np.arange(n_walkers) % starts.shape[0]
    steps, cens, strides = walk(
        starts[which, 0],
        starts[which, 1],
        gamma,
        sigma,
        np.arange(n_walkers),
        seed=seed,
        n_max=n_max,
        max_rounds=max_rounds,
        settings=settings,
        parallel=parallel,
        counter=counter,
        model=model,
    )
    n_cap = n_max * max_rounds
    mean, sem, surv, tail = survival_summary(steps, cens, n_cap)
    per = [
        survival_summary(steps[which == j], cens[which == j], n_cap)
        for j in range(starts.shape[0])
        if np.any(which == j)
    ]
    start_mean = np.array([r[0] for r in per])
    start_sem = np.array([r[1] for r in per])
    return AttractorLifetime(
        mean,
        sem,
        starts[: start_mean.size],
        start_mean,
        start_sem,
        surv,
        int(cens.sum()),
        tail,
        steps,
        gamma,
        sigma,
        n_walkers,
        seed,
        n_cap,
        strides,
        time.perf_counter() - t0,
    )


def lifetime_map(
    theta1,
    dtheta1,
    gamma,
    sigma,
    n_walkers,
    n_survive,
    *,
    point_index=None,
    seed=0,
    n_max=N_MAX,
    max_rounds=1,
    settings=None,
    parallel=True,
    chunk=_CHUNK,
    counter=None,
    model=None,
):
    """Mean steps to fall and survival probability at every point of an array of starts.

    **Arguments**: ``theta1``, ``dtheta1``: starts on T(H) (rad, rad per sqrt(l/g)), broadcast
    together; ``gamma``, ``sigma``: the slope law (rad); ``n_walkers``: walkers per point (K);
    ``n_survive``: the strides whose survival probability is wanted (0 .. n_cap); ``point_index``:
    integer array of the points' shape, each point's global index (default: the flat C-order
    index): walker ``k`` of point ``p`` uses stream ``p K + k`` (module docstring), so a tile given
    its grid indices gets the whole grid's values; ``chunk``: walkers per counter call, which bounds
    memory at about 110 bytes a walker of a chunk (30 MB at the default 2^18) plus 28 bytes a point
    for the results, and does not change them; ``max_rounds``: 1 by default, so ``n_cap = n_max``
    and a point of the deterministic basin costs ``n_max`` strides per walker, not more (raise it
    where lifetimes near the cap matter); ``seed``, ``n_max``, ``settings``, ``parallel``,
    ``counter``, ``model``: as in :func:`walk`.

    **Returns** a :class:`LifetimeMap`. ``ValueError`` as :func:`attractor_lifetime`, and for
    ``n_survive`` outside ``0 .. n_cap``, non-integer or negative point indices, a ``point_index``
    of another shape, or stream indices that would pass 2^64.
    """
    gamma, sigma, n_walkers, n_max, max_rounds, seed = _check_walk_args(
        gamma, sigma, n_walkers, n_max, max_rounds, seed, model
    )
    n_cap = n_max * max_rounds
    n_survive = _check_int("n_survive", n_survive, 0)
    if n_survive > n_cap:
        raise ValueError(f"n_survive must be at most n_max * max_rounds = {n_cap}, got {n_survive}")
    chunk = _check_int("chunk", chunk, 1)
    th, dth = np.broadcast_arrays(np.asarray(theta1, dtype=float), np.asarray(dtheta1, dtype=float))
    if not (np.all(np.isfinite(th)) and np.all(np.isfinite(dth))):
        raise ValueError("theta1 and dtheta1 must be finite (NaN or inf given)")
    shape = th.shape
    if point_index is None:
        pidx = np.arange(th.size, dtype=np.uint64)
    else:
        arr = np.asarray(point_index)
        if arr.dtype.kind not in "iu" or arr.shape != shape:
            raise ValueError(f"point_index must be integers of the points' shape {shape}")
        if arr.size and (int(arr.min()) < 0 or (int(arr.max()) + 1) * n_walkers > 2**64):
            raise ValueError("point_index must be >= 0 and point_index * n_walkers below 2^64")
        pidx = arr.astype(np.uint64).ravel()
    fth, fdth = th.ravel(), dth.ravel()
    n_pts = fth.size
    out_mean, out_sem = np.empty(n_pts), np.empty(n_pts)
    out_p, out_c = np.empty(n_pts), np.empty(n_pts, dtype=np.int32)
    k = np.arange(n_walkers, dtype=np.uint64)
    per_call = max(1, chunk // n_walkers)
    strides = 0
    for lo in range(0, n_pts, per_call):
        sl = slice(lo, min(lo + per_call, n_pts))
        rep = np.repeat(np.arange(sl.stop - sl.start), n_walkers)
        idx = (pidx[sl][:, None] * np.uint64(n_walkers) + k[None, :]).ravel()
        steps, cens, st = walk(
            fth[sl][rep],
            fdth[sl][rep],
            gamma,
            sigma,
            idx,
            seed=seed,
            n_max=n_max,
            max_rounds=max_rounds,
            settings=settings,
            parallel=parallel,
            counter=counter,
            model=model,
        )
        strides += st
        s = steps.reshape(-1, n_walkers).astype(float)
        out_mean[sl] = s.mean(axis=1)
        out_sem[sl] = s.std(axis=1, ddof=1) / math.sqrt(n_walkers) if n_walkers > 1 else math.nan
        out_p[sl] = np.mean(steps.reshape(-1, n_walkers) >= n_survive, axis=1)
        out_c[sl] = cens.reshape(-1, n_walkers).sum(axis=1)
    return LifetimeMap(
        out_mean.reshape(shape),
        out_sem.reshape(shape),
        out_p.reshape(shape),
        out_c.reshape(shape),
        gamma,
        sigma,
        n_walkers,
        n_survive,
        n_cap,
        seed,
        strides,
    )
