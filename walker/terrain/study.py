"""How the Markov chain converges as its cells shrink, and how it compares with the Monte Carlo.

Units: steps (successful strides before the fall, as in :mod:`walker.terrain.montecarlo`); slopes
in rad.

**Convergence** (:func:`chain_convergence`): the chain at ``cells = c_1 < c_2 < ...`` (each a
refinement of the same box: the pilot's seed is fixed) gives ``M_1, M_2, ...``, the mean strides
from the attractor (``mean_point``, averaged over its start points as the Monte Carlo spreads its
walkers). The *discretisation error* of the finest is taken as ``|M_L - M_{L-1}|``: with cells
halved per level and convergence of order ``p >= 1`` (measured: ``p = log2(|M_{L-1} - M_{L-2}| /
|M_L - M_{L-1}|)``, reported), the remaining error ``|M_L - M_inf| ~ |M_L - M_{L-1}| / (2^p - 1)``
is at most that. The Richardson value ``M_L + (M_L - M_{L-1}) / (2^p - 1)`` is reported beside it,
not used for the comparison.

**Agreement** (:func:`compare`): ``|M_L - mean_MC| <= 2 sem_MC + error`` (two standard errors: a
check at about 95 % confidence for the Monte Carlo's part, the whole discretisation error).
The Monte Carlo also measures the geometric decay of its survival curve,
``q = 1 - falls / strides`` counted over the walkers past the 80th percentile of the lifetimes
(:func:`decay_rate`), the chain's ``lambda2`` seen from the other side.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np

from .chain import chain_levels, level_error
from .montecarlo import attractor_lifetime

__all__ = ["ChainConvergence", "Comparison", "chain_convergence", "decay_rate", "compare"]


class ChainConvergence(NamedTuple):
    """The chain at several resolutions (module docstring); arrays over the levels.

    ``cells``: cells per principal axis of each level; ``mean`` ``(L,)``: mean strides from the
    attractor (over its start points); ``mean_start`` ``(L, p)``: per start point; ``lambda2``,
    ``relaxation`` ``(L,)``; ``p_escape`` ``(L,)``: probability of leaving the box from the
    attractor (mean over its points); ``n_states``, ``strides`` ``(L,)``; ``seconds`` ``(L,)``;
    ``error``: discretisation error of the finest mean; ``order``: observed order (NaN with fewer
    than 3 levels or no change); ``extrapolated``: the Richardson value; ``lambda2_error``,
    ``relaxation_error``: ``|finest - previous|`` of those.
    """

    cells: tuple
    mean: np.ndarray
    mean_start: np.ndarray
    lambda2: np.ndarray
    relaxation: np.ndarray
    p_escape: np.ndarray
    n_states: np.ndarray
    strides: np.ndarray
    seconds: np.ndarray
    error: float
    order: float
    extrapolated: float
    lambda2_error: float
    relaxation_error: float


class Comparison(NamedTuple):
    """Monte Carlo beside the chain at one ``(gamma, sigma)``.

    ``mc_mean``, ``mc_sem`` (steps), ``mc_walkers``, ``mc_decay``, ``mc_decay_sem`` (per stride,
    :func:`decay_rate`), ``mc_seconds``; ``chain``: the :class:`ChainConvergence`; ``difference``:
    finest chain mean minus the Monte Carlo's; ``agrees``: ``|difference| <= 2 mc_sem +
    chain.error``.
    """

    gamma: float
    sigma: float
    mc_mean: float
    mc_sem: float
    mc_walkers: int
    mc_decay: float
    mc_decay_sem: float
    mc_seconds: float
    chain: ChainConvergence
    difference: float
    agrees: bool


def chain_convergence(gamma, sigma, cells=(64, 128, 256, 512), m=1, n_slopes=64, *, workers=1, **kwargs):
    """The chain at each of ``cells`` (increasing) on one box (:func:`walker.terrain.chain.chain_levels`);
    the other arguments are passed on (``model=``: a :class:`walker.models.Model`, None: the paper's
    model, among them). **Returns** a :class:`ChainConvergence`."""
    cells = tuple(cells)
    if len(cells) < 2:
        raise ValueError("the convergence study needs at least two resolutions")
    starts, _, runs = chain_levels(gamma, sigma, cells, m, n_slopes, workers=workers, **kwargs)
    mean_start = np.array([r.mean_point for r in runs])
    mean = mean_start.mean(axis=1)
    lam = np.array([r.solution.lambda2 for r in runs])
    relax = np.array([r.solution.relaxation for r in runs])
    d1, order, extra = level_error(cells, mean)
    return ChainConvergence(
        cells,
        mean,
        mean_start,
        lam,
        relax,
        np.array([r.solution.p_escaped[r.chain.states(starts)].mean() for r in runs]),
        np.array([r.chain.keys.size for r in runs]),
        np.array([r.strides for r in runs]),
        np.array([r.seconds for r in runs]),
        float(d1),
        float(order),
        extra,
        float(abs(lam[-1] - lam[-2])),
        float(abs(relax[-1] - relax[-2])),
    )


def decay_rate(steps, censored=None, quantile=0.8):
    """Per-stride survival ``q`` of the longest-lived walkers, and its standard error.

    Maximum likelihood for a geometric tail: ``q = 1 - F / (F + S)``, ``F`` the falls among the
    walkers whose count is at least ``n1`` (the ``quantile`` of the counts; ``censored`` walkers,
    still walking, are at risk but did not fall) and ``S`` the successful strides they took past
    ``n1``; ``sem = sqrt(q (1 - q) / (F + S))`` (binomial per stride at risk). ``quantile = 0.8``
    keeps the longest-lived fifth: past the median the transient still shows (gamma = 0.016,
    sigma = 0.002: 0.8499 there, 0.8488 past the 80th percentile, ``lambda2 = 0.8487``).
    **Returns** ``(q, sem)``; NaN without such walkers.
    """
    s = np.asarray(steps, dtype=np.int64).ravel()
    cens = np.zeros(s.size, dtype=bool) if censored is None else np.asarray(censored, dtype=bool).ravel()
    n1 = int(np.quantile(s, quantile))
    past = s >= n1
    falls = int(np.sum(past & ~cens))
    taken = float(np.sum(s[past] - n1)) + falls
    if falls == 0:
        return math.nan, math.nan
    q = 1.0 - falls / taken
    return q, math.sqrt(q * (1.0 - q) / taken)


def compare(
    gamma,
    sigma,
    n_walkers=20000,
    cells=(64, 128, 256, 512),
    m=1,
    n_slopes=64,
    *,
    seed=0,
    workers=1,
    counter=None,
    model=None,
    **kwargs,
):
    """Monte Carlo from the attractor and the chain's convergence study at one ``(gamma, sigma)``.

    ``n_walkers``, ``seed``, ``counter``: the Monte Carlo's; ``cells``, ``m``, ``n_slopes``,
    ``workers`` and further keywords: the chain's (:func:`chain_convergence`); ``model``: a
    :class:`walker.models.Model` (None: the paper's model), for both. **Returns** a
    :class:`Comparison`. The Monte Carlo runs only the walkers and needs no chain; the chain's
    stream (its pilot) is seeded apart, so the two are independent estimates.
    """
    t0 = time.perf_counter()
    mc = attractor_lifetime(gamma, sigma, n_walkers, seed=seed, counter=counter, model=model)
    t_mc = time.perf_counter() - t0
    q, q_sem = decay_rate(mc.steps, mc.steps >= mc.n_cap if mc.n_censored else None)
    conv = chain_convergence(gamma, sigma, cells, m, n_slopes, workers=workers, model=model, **kwargs)
    diff = float(conv.mean[-1] - mc.mean)
    return Comparison(
        float(gamma),
        float(sigma),
        mc.mean,
        mc.sem,
        int(n_walkers),
        q,
        q_sem,
        t_mc,
        conv,
        diff,
        bool(abs(diff) <= 2.0 * mc.sem + conv.error),
    )
