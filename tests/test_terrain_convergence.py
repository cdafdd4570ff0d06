"""The terrain chain's refusal of unresolvable cells and its error estimate (issues 33, 34).

The estimate (walker.terrain.chain.level_error / converged) is checked on sequences with a known
limit: a pure power law in the cell size, where the order, the Richardson value and the cells
needed are exact, and the stalling and swinging sequences the walker's coarse chains produce. The
walker chain's flag is checked against the Monte Carlo: where the chain is off it must say so.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.config import ConfigError
from pipeline.results import compose
from walker import terrain
from walker.terrain import chain as tchain

GAMMA = 0.011


@pytest.mark.parametrize("cells", [1, 4, 7, 2049, 8.0, True, (8, 8, 8), (8, 4), "64"])
def test_cells_the_chain_cannot_resolve_are_refused(cells):
    with pytest.raises(ValueError, match=r"^cells must be an integer in \[8, 2048\]") as err:
        terrain.terrain_chain(GAMMA, 0.003, cells)
    assert "\n" not in str(err.value)


def test_the_pipeline_bound_is_the_chain_bound():
    """One source: terrain.chain_cells accepts exactly what walker.terrain_chain does."""
    lo, hi = terrain.CELLS_MIN, terrain.CELLS_MAX
    for ok in (lo, hi):
        assert compose(["task=terrain", f"terrain.chain_cells={ok}"])["terrain"]["chain_cells"] == ok
    for bad in (lo - 1, hi + 1):
        with pytest.raises(ConfigError, match=rf"terrain.chain_cells.*\[{lo}, {hi}\]"):
            compose(["task=terrain", f"terrain.chain_cells={bad}"])


@pytest.mark.parametrize(
    "kwargs",
    [dict(max_cells=32), dict(max_cells=4096), dict(max_cells=100.0), dict(tol=0.0), dict(tol=1.0)],
)
def test_bad_convergence_arguments_are_refused(kwargs):
    with pytest.raises(ValueError, match=f"^{next(iter(kwargs))} must be"):
        terrain.terrain_chain(GAMMA, 0.003, 64, **kwargs)


def test_error_estimate_on_a_power_law_is_exact():
    """M(c) = 10 + 3 c^-2: order 2, Richardson exact, the error bounds the remaining one, and the
    predicted cells are where the estimate reaches the tolerance."""
    cells = np.array([16, 32, 64, 128])
    means = 10.0 + 3.0 / cells.astype(float) ** 2
    error, order, extra = tchain.level_error(cells, means)
    assert order == pytest.approx(2.0, rel=1e-9)
    assert extra == pytest.approx(10.0, rel=1e-12)
    assert error == pytest.approx(means[-2] - means[-1], rel=1e-12)
    assert error >= means[-1] - 10.0
    tol = 1e-6
    assert not tchain.converged(cells, means, tol)
    need = tchain._cells_needed(cells[-1], error, order, tol * means[-1])
    assert need == math.ceil(128 * math.sqrt(error / (tol * means[-1])))
    # the same law's estimate at the predicted cells (and not at half of them) meets tol
    c = 4 * math.ceil(need / 4)
    at = np.array([c // 4, c // 2, c])
    m_at = 10.0 + 3.0 / at.astype(float) ** 2
    assert tchain.level_error(at, m_at)[0] <= tol * m_at[-1] * (1 + 1e-6)
    assert tchain.converged(at, m_at, tol)
    assert not tchain.converged(at // 2, 10.0 + 3.0 / (at // 2).astype(float) ** 2, tol)


def test_stalled_or_swinging_levels_are_not_converged():
    """The walker's coarse levels (gamma 0.011, sigma 0.003, 16 slope bins; Monte Carlo 7.40):
    12 / 24 / 48 cells stall near 7.1, 16 / 32 / 64 swing; neither may pass for converged."""
    assert not tchain.converged([12, 24, 48], [4.4377, 7.1320, 7.0448], 0.02)
    assert tchain.level_error([12, 24, 48], [4.4377, 7.1320, 7.0448])[0] > 0.02 * 7.0448
    assert not tchain.converged([16, 32, 64], [7.4275, 6.7679, 7.1119], 0.02)
    # too few levels say nothing
    assert not tchain.converged([32, 64], [7.0, 7.0], 0.02)
    assert math.isnan(tchain.level_error([64], [7.0])[0])
    # a sequence that no longer changes is converged
    assert tchain.converged([32, 64, 128], [7.4, 7.4, 7.4], 0.02)


def test_coarse_chain_that_is_off_says_so():
    """At 32 cells the chain is several % below the Monte Carlo: it must not claim convergence,
    and its levels are the quarter, half and full cells of one box."""
    mc = terrain.attractor_lifetime(GAMMA, 0.003, 20000, seed=3)
    ch = terrain.terrain_chain(GAMMA, 0.003, 32, n_slopes=16)
    assert ch.cells.tolist() == [[8, 8], [16, 16], [32, 32]]
    assert ch.level_mean[-1] == pytest.approx(np.mean(ch.mean_point), rel=1e-15)
    assert abs(ch.level_mean[-1] - mc.mean) > 0.02 * mc.mean + 2 * mc.sem  # the chain is off here
    assert not ch.converged
    assert ch.cells_needed > 32
    assert ch.error == tchain.level_error(ch.cells[:, 0], ch.level_mean)[0]


@pytest.mark.slow
def test_adaptive_chain_converges_onto_the_monte_carlo():
    """Doubling from 64 cells until converged: the chain stops where it says it is within 2 %, and
    it is, against 20 000 walkers (two standard errors beside)."""
    mc = terrain.attractor_lifetime(GAMMA, 0.003, 20000, seed=3)
    ch = terrain.terrain_chain(GAMMA, 0.003, 64, n_slopes=32, max_cells=512, workers=2)
    assert ch.converged and ch.cells[-1, 0] <= 512
    assert abs(ch.level_mean[-1] - mc.mean) <= ch.tol * mc.mean + 2 * mc.sem
    assert abs(ch.level_mean[-1] - mc.mean) <= ch.error + 2 * mc.sem
