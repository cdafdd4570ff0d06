"""The walker on rough terrain as a Markov chain on cells of T(H) (Byl & Tedrake 2009).

Coordinates: points of T(H) as ``(theta1, theta1')`` (rad, rad per sqrt(l/g)); slopes in rad;
steps counted as in :mod:`walker.terrain.montecarlo`: the successful strides before the fall.

**Region** (:func:`chain_region`): a pilot of ``pilot_walkers`` noisy orbits from the attractor
(slopes drawn from the law, rounded to the nodes of a ``PILOT_BINS``-bin rule so that one call of
:func:`walker.stride` serves all walkers on the same slope) records every point of T(H) it reaches,
the points from which a walker then fell included. The cells tile a box in the cloud's principal
axes (PCA frame: the cloud is long and thin, about 10:1 at gamma = 0.011), the cloud's extent
padded by ``pad`` of itself on every side. Only the cells reachable from the attractor's cells are
kept (:func:`walker.terrain.cells.build_cell_chain`); an image outside the box goes to the
absorbing *escaped* state, and the probability of ending that way is reported (``p_escape`` from
the attractor, ``qsd_escape``): a measured bound on what the box leaves out, not an assumption.

**Transitions**: every cell's ``m x m`` sample points (cell-centred) take one stride on each node
of the stratified slope rule (:func:`walker.terrain.slopes.slope_quadrature`, ``n_slopes`` bins and
one node set per sample point); a fall of any cause goes to the absorbing *fallen* state.

**Estimates** at the attractor: ``mean_cell``: the start cell's value of ``(I - Q) m = 1 - p_fall``;
``mean_point``: one exact stride from the attractor point itself on a fine rule, then the cells
(:func:`walker.terrain.cells.mean_steps_at`), which removes the start cell's averaging error.

**Convergence** (:func:`terrain_chain`): the chain is solved on the same box at ``cells / 4``,
``cells / 2`` and ``cells`` (and, with ``max_cells``, at twice as many again while it has not
converged). With levels ``M_1, ..., M_L`` (``mean_point`` averaged over the starts), changes
``d_L = |M_L - M_{L-1}|`` per halving and convergence of order ``p >= 1`` (observed 1.2-3.5 on the
walker at fine levels, docs/terrain.md), the remaining error ``~ d_L / (2^p - 1)`` is at most
``d_L``. The *error* reported is ``max(d_L, d_{L-1} / 4)`` (:func:`level_error`: an order above
:data:`ORDER_MAX` = 2 is not trusted, since coarse levels can stall or swing and two of them then
agree by chance), and ``converged`` (:func:`converged`) means that error is at most ``tol M_L``
with an observed order of at least 1. ``cells_needed`` is where the error would reach ``tol M_L``
if it fell as ``cells^-p`` (``p`` observed, within [1, 2]). Too few cells do not just lose
accuracy -- at 1 cell the attractor's cell averages its own basin away (0.004 steps where 8 cells
give 5.9) -- so cells below :data:`CELLS_MIN` are refused.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np

from .. import _checks
from ..attractor import attractor as _attractor
from ..limits import CELLS_MAX, CELLS_MIN
from ..orbits import _check_int
from ..stride import _check_gamma, stride
from .cells import CellGrid, build_cell_chain, mean_steps_at, solve_chain
from .slopes import check_sigma, slope_quadrature

__all__ = [
    "PILOT_BINS",
    "LIFT_BINS",
    "ORDER_MAX",
    "CELLS_MIN",
    "CELLS_MAX",
    "TOL",
    "TerrainChain",
    "check_cells",
    "level_error",
    "converged",
    "chain_region",
    "attractor_starts",
    "walker_map",
    "Level",
    "chain_levels",
    "terrain_chain",
]

PILOT_BINS = 64
LIFT_BINS = 512  # slope bins of the first stride from the attractor point (times m^2 node sets)
# Cells per principal axis the chain accepts (the pipeline's terrain.chain_cells reads these): below
# 8 the attractor's cell spans its basin's width; above 2048 a chain of the walker outgrows memory
# (states grow as about cells^1.6: 3.6e5 at 1024, docs/terrain.md).
TOL = 0.02  # default relative error at which the chain counts as converged


class TerrainChain(NamedTuple):
    """The chain at one ``(gamma, sigma)`` and its solution at the attractor.

    ``chain``: the :class:`walker.terrain.cells.CellChain` (``chain.Q`` CSR); ``solution``: its
    :class:`walker.terrain.cells.ChainSolution` (per-cell mean strides, ``lambda2``, QSD);
    ``starts`` ``(p, 2)``: the attractor points; ``mean_cell``, ``mean_point`` ``(p,)``: mean
    successful strides before the fall from each (module docstring); ``p_escape`` ``(p,)``:
    probability the walk from each ends by leaving the box; ``lambda2``, ``relaxation``
    (``1 / (1 - lambda2)``, steps), ``qsd_escape``: as in the solution; ``n_states``: cells kept;
    ``strides``: strides spent (pilot, cells, first step; all levels); ``seconds``: wall time. All of
    these are the finest level's. Convergence (module docstring): ``cells`` ``(L, 2)``: cells per
    axis of each level, coarse to fine; ``level_mean`` ``(L,)``: the mean of ``mean_point`` at each;
    ``error`` (steps), ``order``, ``extrapolated`` (steps): :func:`level_error` of them (NaN order
    and value where not observed); ``tol``; ``converged``: :func:`converged` (the error at most
    ``tol level_mean[-1]``, an observed order >= 1); ``cells_needed``: predicted cells per (major)
    axis for an error of ``tol level_mean[-1]``.
    """

    chain: object
    solution: object
    starts: np.ndarray
    mean_cell: np.ndarray
    mean_point: np.ndarray
    p_escape: np.ndarray
    lambda2: float
    relaxation: float
    qsd_escape: float
    n_states: int
    strides: int
    seconds: float
    cells: np.ndarray
    level_mean: np.ndarray
    error: float
    order: float
    extrapolated: float
    tol: float
    converged: bool
    cells_needed: int


def check_cells(cells):
    """``cells`` as a ``(n_major, n_minor)`` pair of ints in [:data:`CELLS_MIN`, :data:`CELLS_MAX`]
    (an int is both); ``ValueError`` otherwise."""
    raw = cells if np.ndim(cells) else (cells, cells)
    ok = np.ndim(cells) <= 1 and len(raw) == 2
    ok = ok and all(_checks._is_int(c) and CELLS_MIN <= c <= CELLS_MAX for c in raw)
    if not ok:
        raise ValueError(
            f"cells must be an integer in [{CELLS_MIN}, {CELLS_MAX}] or a pair of them, got {cells!r}"
        )
    return int(raw[0]), int(raw[1])


ORDER_MAX = 2.0  # the highest order per halving of the cells that an error estimate trusts


def level_error(cells, means):
    """Error estimate of the finest of a sequence of resolutions (module docstring).

    ``cells``: cells per axis of each level (increasing by a fixed ratio ``r``, 2 usually);
    ``means`` ``(L,)``: the estimate at each. **Returns** ``(error, order, extrapolated)``:
    ``error = max(|M_L - M_{L-1}|, |M_{L-1} - M_{L-2}| / r^ORDER_MAX)`` (the second term from three
    levels on: a last change smaller than an order-2 decay of the one before is a stall or a crossing
    of the limit -- 4.44 / 7.13 / 7.04 steps at 12 / 24 / 48 cells, Monte Carlo 7.40 -- not
    convergence); ``order = log(|M_{L-1} - M_{L-2}| / |M_L - M_{L-1}|) / log r`` (NaN below three
    levels or when neither changed, inf when only the last did not); ``extrapolated = M_L + (M_L -
    M_{L-1}) / (r^p - 1)`` (Richardson; NaN unless ``0 < p < inf``). NaNs below two levels.
    """
    c = np.asarray(cells, dtype=float)
    m = np.asarray(means, dtype=float)
    if m.size < 2:
        return math.nan, math.nan, math.nan
    d1 = abs(m[-1] - m[-2])
    error, order, extra = d1, math.nan, math.nan
    if m.size >= 3:
        ratio, d0 = c[-1] / c[-2], abs(m[-2] - m[-3])
        error = max(d1, d0 / ratio**ORDER_MAX)
        if d1 > 0 and d0 > 0:
            order = math.log(d0 / d1) / math.log(ratio)
            if order > 0:
                extra = float(m[-1] + (m[-1] - m[-2]) / (ratio**order - 1.0))
        elif d0 > 0:
            order = math.inf
    return float(error), float(order), extra


def converged(cells, means, tol):
    """Whether the finest of ``means`` (at ``cells``, as :func:`level_error` takes them) has
    converged to ``tol``: from three levels on, its error (:func:`level_error`) is at most ``tol``
    of it and the observed order is at least 1 (the regime where that error bounds the remaining
    one, module docstring; a sequence that stalls or swings is not converged)."""
    m = np.asarray(means, dtype=float)
    if m.size < 3:
        return False
    error, order, _ = level_error(cells, m)
    return bool(error <= tol * abs(m[-1]) and (order >= 1.0 or m[-1] == m[-2] == m[-3]))


def _cells_needed(cells, error, order, target):
    """Cells per axis at which ``error`` (at ``cells``) falls to ``target`` as ``cells^-p``, ``p``
    the observed order clipped to [1, ORDER_MAX] (1 where it is not observed)."""
    if not error > target:
        return int(cells)
    p = min(max(order, 1.0), ORDER_MAX) if math.isfinite(order) else 1.0
    return int(math.ceil(cells * (error / target) ** (1.0 / p)))


def walker_map(gamma_settings=None, model=None):
    """The stride map as the chain's ``step(points, slope) -> (images, fell)`` on ``(n, 2)``;
    ``model``: a :class:`walker.models.Model` (None: the paper's model)."""

    def step(x, g):
        a, b, _, f = stride(x[:, 0], x[:, 1], g, settings=gamma_settings, model=model)
        return np.stack([a, b], axis=-1), f != 0

    return step


def attractor_starts(gamma, attractor=None, *, settings=None, n_samples=64, model=None):
    """Start points on the attractor: the points of its periodic orbit, else ``n_samples`` samples.

    ``attractor``: a :class:`walker.Attractor` (default: ``walker.attractor(gamma, 2000, 2000,
    seed=0, model=model)``). ``model``: a :class:`walker.models.Model` (None: the paper's model).
    **Returns** ``(p, 2)``. ``ValueError`` where the walker fell (no attractor).
    """
    if attractor is None:
        a = _attractor(gamma, 2000, 2000, 0, settings=settings, model=model)
    else:
        a = attractor
    if a.fell:
        raise ValueError(f"no attractor at gamma={gamma}: the deterministic walker falls")
    if a.orbit is not None:
        return np.asarray(a.orbit.points, dtype=float).reshape(-1, 2)
    idx = np.linspace(0, a.points.shape[0] - 1, min(n_samples, a.points.shape[0])).round().astype(int)
    return np.asarray(a.points, dtype=float)[idx]


def _pilot(gamma, sigma, starts, n_walkers, n_steps, seed, settings, model=None):
    nodes, weights = slope_quadrature(gamma, sigma, PILOT_BINS)
    rng = np.random.default_rng(seed)
    x = starts[np.arange(n_walkers) % starts.shape[0]].copy()
    cloud = [x]
    strides = 0
    for _ in range(n_steps):
        j = rng.choice(weights.size, size=x.shape[0], p=weights)
        nxt = np.empty_like(x)
        ok = np.zeros(x.shape[0], dtype=bool)
        for jj in np.unique(j):
            sel = j == jj
            a, b, _, f = stride(x[sel, 0], x[sel, 1], float(nodes[0, jj]), settings=settings, model=model)
            nxt[sel, 0], nxt[sel, 1], ok[sel] = a, b, f == 0
        strides += x.shape[0]
        x = nxt[ok]
        if x.shape[0] == 0:
            break
        cloud.append(x)
    return np.concatenate(cloud), strides


def chain_region(
    gamma,
    sigma,
    starts,
    cells,
    *,
    pad=0.25,
    pilot_walkers=256,
    pilot_steps=2000,
    seed=0,
    settings=None,
    model=None,
):
    """The box of cells around the reachable cloud of noisy orbits from ``starts`` (module docstring).

    **Arguments**: ``cells``: cells per principal axis, an int or ``(n_major, n_minor)``; ``pad``:
    margin on each side as a fraction of the cloud's extent; the pilot: ``pilot_walkers`` orbits of
    at most ``pilot_steps`` strides, slopes from ``numpy.random.default_rng(seed)``; ``model``: a
    :class:`walker.models.Model` (None: the paper's model).
    **Returns** ``(grid, pilot_strides)``: a :class:`walker.terrain.cells.CellGrid` in the frame
    ``z = axes (x - origin)`` (rad), and the strides the pilot took.
    """
    shape = check_cells(cells)
    if _checks.real("pad", pad) < 0:
        raise ValueError(f"pad must be a finite number >= 0, got {pad!r}")
    cloud, strides = _pilot(gamma, sigma, starts, pilot_walkers, pilot_steps, seed, settings, model)
    origin = cloud.mean(axis=0)
    if cloud.shape[0] > 2:
        _, vec = np.linalg.eigh(np.cov(cloud.T))
        axes = vec[:, ::-1].T.copy()  # major axis first
    else:
        axes = np.eye(2)
    z = (cloud - origin) @ axes.T
    lo, hi = z.min(axis=0), z.max(axis=0)
    # sigma = 0 or a one-point cloud: a box of a fixed small size around the orbit
    ext = np.maximum(hi - lo, 1e-6)
    return CellGrid(origin, axes, lo - pad * ext, hi + pad * ext, shape), strides


class Level(NamedTuple):
    """One resolution of :func:`chain_levels`: ``shape`` (cells per axis), the ``chain`` and its
    ``solution``, ``mean_point`` ``(p,)`` (steps), the ``strides`` and ``seconds`` it took."""

    shape: tuple
    chain: object
    solution: object
    mean_point: np.ndarray
    strides: int
    seconds: float


def chain_levels(
    gamma,
    sigma,
    cells,
    m=1,
    n_slopes=64,
    *,
    attractor=None,
    pad=0.25,
    pilot_walkers=256,
    pilot_steps=2000,
    seed=0,
    settings=None,
    workers=1,
    max_states=2_000_000,
    model=None,
):
    """The chain at successive resolutions of one box (one pilot, :func:`chain_region`).

    ``cells``: the levels' cells per axis, a non-empty iterable of ints or pairs (each as
    :func:`check_cells` allows), or a callable ``next(levels) -> (n_major, n_minor) or None`` given
    the :class:`Level` list so far, for an adaptive sequence (its shapes are the caller's: a coarse
    level that only serves an error estimate may lie below :data:`CELLS_MIN`). Other arguments:
    :func:`terrain_chain`'s. **Returns** ``(starts, pilot_strides, levels)``: the attractor points
    ``(p, 2)``, the pilot's strides and the list of :class:`Level`. Arguments are checked before
    anything runs.
    """
    gamma, sigma = _check_gamma(gamma, model), check_sigma(sigma)
    if sigma == 0.0:
        # the attractor's cells map into themselves for ever: I - Q is singular
        raise ValueError(
            "sigma = 0: the deterministic walker never falls from its attractor (walker.count_steps)"
        )
    m = _check_int("m", m, 1)
    n_slopes = _check_int("n_slopes", n_slopes, 1)
    pilot_walkers = _check_int("pilot_walkers", pilot_walkers, 1)
    pilot_steps = _check_int("pilot_steps", pilot_steps, 0)
    workers = _check_int("workers", workers, 1)
    if callable(cells):
        pick = cells
    else:
        fixed = [check_cells(c) for c in cells]
        if not fixed:
            raise ValueError("cells must name at least one level")

        def pick(levels):
            return fixed[len(levels)] if len(levels) < len(fixed) else None

    first = pick([])
    starts = attractor_starts(gamma, attractor, settings=settings, model=model)
    box, strides = chain_region(
        gamma,
        sigma,
        starts,
        check_cells(CELLS_MIN),  # the box does not depend on the cells
        pad=pad,
        pilot_walkers=pilot_walkers,
        pilot_steps=pilot_steps,
        seed=seed,
        settings=settings,
        model=model,
    )
    step = walker_map(settings, model)
    nodes, weights = slope_quadrature(gamma, sigma, n_slopes, m * m)
    lift_nodes, lift_weights = slope_quadrature(gamma, sigma, LIFT_BINS, m * m)
    levels, shape = [], first
    while shape is not None:
        t0 = time.perf_counter()
        grid = box._replace(shape=tuple(shape))
        chain = build_cell_chain(
            step, grid, starts, nodes, weights, m, workers=workers, max_states=max_states
        )
        sol = solve_chain(chain)
        mean_point, _ = mean_steps_at(chain, sol, starts, step, lift_nodes, lift_weights)
        n = chain.n_evaluations + starts.shape[0] * lift_nodes.size
        levels.append(Level(tuple(shape), chain, sol, mean_point, int(n), time.perf_counter() - t0))
        shape = pick(levels)
    return starts, strides, levels


def terrain_chain(
    gamma,
    sigma,
    cells=128,
    m=1,
    n_slopes=64,
    *,
    tol=TOL,
    max_cells=None,
    **kwargs,
):
    """Markov chain of the walker on rough terrain, its estimates at the attractor and their error.

    **Arguments**: ``gamma``: mean slope (rad); ``sigma``: its standard deviation (rad, > 0);
    ``cells``: cells per principal axis of the box (int or pair, in [:data:`CELLS_MIN`,
    :data:`CELLS_MAX`]); ``m``: sample points per cell edge; ``n_slopes``: bins of the slope rule
    (each of the ``m^2`` sample points gets its own node set); ``tol``: relative error at which the
    chain counts as converged; ``max_cells``: None, solve at ``cells / 2`` and ``cells`` only; else
    keep doubling the cells while not converged and the major axis stays within ``max_cells``
    (module docstring). Keywords (:func:`chain_levels`): ``attractor``: a
    :class:`walker.Attractor` (default computed, :func:`attractor_starts`); ``pad``,
    ``pilot_walkers``, ``pilot_steps``, ``seed``: the region (:func:`chain_region`, one pilot for
    all levels); ``settings``; ``workers``: threads over slope nodes; ``max_states``: refuse larger
    chains; ``model``: a :class:`walker.models.Model` (None: the paper's model; the terrain's slopes
    stay in (0, 0.1) whatever the model).

    **Returns** a :class:`TerrainChain` (the finest level, with the convergence of all).
    ``ValueError`` for a slope outside (0, 0.1), ``sigma <= 0`` or non-finite, ``cells`` or
    ``max_cells`` outside [:data:`CELLS_MIN`, :data:`CELLS_MAX`] (``max_cells`` below ``cells``),
    ``tol`` not in (0, 1), ``m``, ``n_slopes``, ``pilot_walkers`` or ``workers < 1``.
    """
    t0 = time.perf_counter()
    shape = check_cells(cells)
    top = shape[0]
    if max_cells is not None:
        if not (_checks._is_int(max_cells) and shape[0] <= max_cells <= CELLS_MAX):
            raise ValueError(
                f"max_cells must be None or an integer in [cells, {CELLS_MAX}] = [{shape[0]}, {CELLS_MAX}], "
                f"got {max_cells!r}"
            )
        top = int(max_cells)
    tol = _checks.real("tol", tol)
    if not 0.0 < tol < 1.0:
        raise ValueError(f"tol must be a number in (0, 1), got {tol!r}")

    def estimate(levels):
        means = [float(np.mean(lv.mean_point)) for lv in levels]
        error, order, extra = level_error([lv.shape[0] for lv in levels], means)
        return error, order, extra, means, converged([lv.shape[0] for lv in levels], means, tol)

    # the two coarse levels only serve the error estimate: a quarter and a sixteenth of the cells
    initial = [(shape[0] // 4, shape[1] // 4), (shape[0] // 2, shape[1] // 2), shape]

    def pick(levels):
        if len(levels) < len(initial):
            return initial[len(levels)]
        last = levels[-1].shape
        if estimate(levels)[-1] or 2 * last[0] > top:
            return None
        return (2 * last[0], 2 * last[1])

    starts, strides, levels = chain_levels(gamma, sigma, pick, m, n_slopes, **kwargs)
    error, order, extra, means, ok = estimate(levels)
    fine = levels[-1]
    chain, sol = fine.chain, fine.solution
    st = chain.states(starts)
    return TerrainChain(
        chain,
        sol,
        starts,
        sol.mean_steps[st],
        fine.mean_point,
        sol.p_escaped[st],
        sol.lambda2,
        sol.relaxation,
        sol.qsd_escape,
        int(chain.keys.size),
        int(strides + sum(lv.strides for lv in levels)),
        time.perf_counter() - t0,
        np.array([lv.shape for lv in levels], dtype=np.int64),
        np.array(means),
        error,
        order,
        extra,
        tol,
        ok,
        _cells_needed(fine.shape[0], error, order, tol * means[-1]),
    )
