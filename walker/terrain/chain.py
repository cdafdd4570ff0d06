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
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np

from .. import _checks
from ..attractor import attractor as _attractor
from ..orbits import _check_int
from ..stride import _check_gamma, stride
from .cells import CellGrid, build_cell_chain, mean_steps_at, solve_chain
from .slopes import check_sigma, slope_quadrature

__all__ = [
    "PILOT_BINS",
    "LIFT_BINS",
    "TerrainChain",
    "chain_region",
    "attractor_starts",
    "walker_map",
    "terrain_chain",
]

PILOT_BINS = 64
LIFT_BINS = 512  # slope bins of the first stride from the attractor point (times m^2 node sets)


class TerrainChain(NamedTuple):
    """The chain at one ``(gamma, sigma)`` and its solution at the attractor.

    ``chain``: the :class:`walker.terrain.cells.CellChain` (``chain.Q`` CSR); ``solution``: its
    :class:`walker.terrain.cells.ChainSolution` (per-cell mean strides, ``lambda2``, QSD);
    ``starts`` ``(p, 2)``: the attractor points; ``mean_cell``, ``mean_point`` ``(p,)``: mean
    successful strides before the fall from each (module docstring); ``p_escape`` ``(p,)``:
    probability the walk from each ends by leaving the box; ``lambda2``, ``relaxation``
    (``1 / (1 - lambda2)``, steps), ``qsd_escape``: as in the solution; ``n_states``: cells kept;
    ``strides``: strides spent (pilot, cells, first step); ``seconds``: wall time.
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


def walker_map(gamma_settings=None):
    """The stride map as the chain's ``step(points, slope) -> (images, fell)`` on ``(n, 2)``."""

    def step(x, g):
        a, b, _, f = stride(x[:, 0], x[:, 1], g, settings=gamma_settings)
        return np.stack([a, b], axis=-1), f != 0

    return step


def attractor_starts(gamma, attractor=None, *, settings=None, n_samples=64):
    """Start points on the attractor: the points of its periodic orbit, else ``n_samples`` samples.

    ``attractor``: a :class:`walker.Attractor` (default: ``walker.attractor(gamma, 2000, 2000,
    seed=0)``). **Returns** ``(p, 2)``. ``ValueError`` where the walker fell (no attractor).
    """
    a = _attractor(gamma, 2000, 2000, 0, settings=settings) if attractor is None else attractor
    if a.fell:
        raise ValueError(f"no attractor at gamma={gamma}: the deterministic walker falls")
    if a.orbit is not None:
        return np.asarray(a.orbit.points, dtype=float).reshape(-1, 2)
    idx = np.linspace(0, a.points.shape[0] - 1, min(n_samples, a.points.shape[0])).round().astype(int)
    return np.asarray(a.points, dtype=float)[idx]


def _pilot(gamma, sigma, starts, n_walkers, n_steps, seed, settings):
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
            a, b, _, f = stride(x[sel, 0], x[sel, 1], float(nodes[0, jj]), settings=settings)
            nxt[sel, 0], nxt[sel, 1], ok[sel] = a, b, f == 0
        strides += x.shape[0]
        x = nxt[ok]
        if x.shape[0] == 0:
            break
        cloud.append(x)
    return np.concatenate(cloud), strides


def chain_region(
    gamma, sigma, starts, cells, *, pad=0.25, pilot_walkers=256, pilot_steps=2000, seed=0, settings=None
):
    """The box of cells around the reachable cloud of noisy orbits from ``starts`` (module docstring).

    **Arguments**: ``cells``: cells per principal axis, an int or ``(n_major, n_minor)``; ``pad``:
    margin on each side as a fraction of the cloud's extent; the pilot: ``pilot_walkers`` orbits of
    at most ``pilot_steps`` strides, slopes from ``numpy.random.default_rng(seed)``.
    **Returns** ``(grid, pilot_strides)``: a :class:`walker.terrain.cells.CellGrid` in the frame
    ``z = axes (x - origin)`` (rad), and the strides the pilot took.
    """
    shape = (int(cells), int(cells)) if np.ndim(cells) == 0 else tuple(int(c) for c in cells)
    if len(shape) != 2 or min(shape) < 1:
        raise ValueError(f"cells must be an integer >= 1 or a pair of them, got {cells!r}")
    if _checks.real("pad", pad) < 0:
        raise ValueError(f"pad must be a finite number >= 0, got {pad!r}")
    cloud, strides = _pilot(gamma, sigma, starts, pilot_walkers, pilot_steps, seed, settings)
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


def terrain_chain(
    gamma,
    sigma,
    cells=128,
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
):
    """Markov chain of the walker on rough terrain and its estimates at the attractor.

    **Arguments**: ``gamma``: mean slope (rad); ``sigma``: its standard deviation (rad, >= 0);
    ``cells``: cells per principal axis of the box (int or pair); ``m``: sample points per cell edge;
    ``n_slopes``: bins of the slope rule (each of the ``m^2`` sample points gets its own node set);
    ``attractor``: a :class:`walker.Attractor` (default computed, :func:`attractor_starts`);
    ``pad``, ``pilot_walkers``, ``pilot_steps``, ``seed``: the region (:func:`chain_region`);
    ``workers``: threads over slope nodes; ``max_states``: refuse larger chains.

    **Returns** a :class:`TerrainChain`. ``ValueError`` for a slope outside (0, 0.1), ``sigma <= 0``
    or non-finite, ``m``, ``n_slopes``, ``pilot_walkers`` or ``workers < 1``.
    """
    t0 = time.perf_counter()
    gamma, sigma = _check_gamma(gamma), check_sigma(sigma)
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
    starts = attractor_starts(gamma, attractor, settings=settings)
    grid, strides = chain_region(
        gamma,
        sigma,
        starts,
        cells,
        pad=pad,
        pilot_walkers=pilot_walkers,
        pilot_steps=pilot_steps,
        seed=seed,
        settings=settings,
    )
    step = walker_map(settings)
    nodes, weights = slope_quadrature(gamma, sigma, n_slopes, m * m)
    chain = build_cell_chain(step, grid, starts, nodes, weights, m, workers=workers, max_states=max_states)
    sol = solve_chain(chain)
    st = chain.states(starts)
    lift_nodes, lift_weights = slope_quadrature(gamma, sigma, LIFT_BINS, m * m)
    mean_point, _ = mean_steps_at(chain, sol, starts, step, lift_nodes, lift_weights)
    strides += chain.n_evaluations + starts.shape[0] * lift_nodes.size
    return TerrainChain(
        chain,
        sol,
        starts,
        sol.mean_steps[st],
        mean_point,
        sol.p_escaped[st],
        sol.lambda2,
        sol.relaxation,
        sol.qsd_escape,
        int(chain.keys.size),
        int(strides),
        time.perf_counter() - t0,
    )
