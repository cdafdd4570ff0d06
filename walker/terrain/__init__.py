"""The walker on rough terrain: every step on its own random slope (metastability, Byl & Tedrake 2009).

Step ``k`` is taken on a slope ``gamma_k`` drawn independently from ``N(gamma, sigma^2)`` truncated
to (0, 0.1); the post-impact state is carried unchanged, ``x_{k+1} = S(x_k; gamma_k)``; a fall of any
cause ends the walk; ``sigma = 0`` is the deterministic map. Points of T(H) are ``(theta1, theta1')``
(rad, rad per sqrt(l/g)), slopes in rad, ``steps`` the number of successful strides before the fall.

- :mod:`~walker.terrain.slopes`: the slope law and its stratified quadrature;
- :mod:`~walker.terrain.montecarlo`: Monte Carlo with :func:`walker.noisy_count_steps` -- from the
  attractor (:func:`attractor_lifetime`) and over arrays of starts (:func:`lifetime_map`);
- :mod:`~walker.terrain.cells`: a stochastic map on cells (generic), absorbing states, sparse solves;
- :mod:`~walker.terrain.chain`: the walker's chain (:func:`terrain_chain`) and its error estimate;
- :mod:`~walker.terrain.study`: convergence of the chain and its comparison with the Monte Carlo.
"""

from .cells import CellChain, CellGrid, ChainSolution, build_cell_chain, mean_steps_at, solve_chain
from .chain import (
    CELLS_MAX,
    CELLS_MIN,
    Level,
    TerrainChain,
    attractor_starts,
    chain_levels,
    chain_region,
    check_cells,
    converged,
    level_error,
    terrain_chain,
    walker_map,
)
from .montecarlo import (
    N_MAX,
    AttractorLifetime,
    LifetimeMap,
    Survival,
    attractor_lifetime,
    lifetime_map,
    round_seed,
    survival_summary,
    walk,
)
from .slopes import check_sigma, draw_slopes, normal_quadrature, slope_quadrature
from .study import ChainConvergence, Comparison, chain_convergence, compare, decay_rate

__all__ = [
    "N_MAX",
    "AttractorLifetime",
    "LifetimeMap",
    "Survival",
    "attractor_lifetime",
    "lifetime_map",
    "round_seed",
    "survival_summary",
    "walk",
    "CellChain",
    "CellGrid",
    "ChainSolution",
    "build_cell_chain",
    "mean_steps_at",
    "solve_chain",
    "CELLS_MIN",
    "CELLS_MAX",
    "Level",
    "TerrainChain",
    "attractor_starts",
    "chain_levels",
    "check_cells",
    "converged",
    "level_error",
    "chain_region",
    "terrain_chain",
    "walker_map",
    "check_sigma",
    "draw_slopes",
    "normal_quadrature",
    "slope_quadrature",
    "ChainConvergence",
    "Comparison",
    "chain_convergence",
    "compare",
    "decay_rate",
]
