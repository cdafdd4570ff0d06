"""walker.terrain's Markov chain: exact answers on maps with known exit times, then the walker.

References: the symmetric random walk on ``N`` sites with absorbing ends (gambler's ruin: mean
exit time ``i (N + 1 - i)``, ``lambda2 = cos(pi / (N + 1))``, quasi-stationary law ``sin(pi i /
(N + 1))``); an AR(1) ``x' = a x + s xi`` leaving ``(-1, 1)``, whose exit-time integral equation
``t(x) = 1 + int K(x, y) t(y) dy`` is solved by Gauss-Legendre Nystrom on 200 nodes (the kernel is
analytic: 100 and 200 nodes agree to 1e-12); and for the walker, the Monte Carlo.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse as sp
from scipy import stats as sp_stats

import walker
from walker import terrain
from walker.terrain import cells
from walker.terrain.chain import LIFT_BINS

GAMMA = 0.011


def _line_grid(lo, hi, n):
    return terrain.CellGrid(np.zeros(1), np.eye(1), np.array([lo]), np.array([hi]), (n,))


def _row_sums(chain):
    return np.asarray(chain.Q.sum(axis=1)).ravel() + chain.p_fall + chain.p_escape


# -- gambler's ruin: exact ----------------------------------------------------------------------


@pytest.mark.parametrize("direct_max", [cells.DIRECT_MAX, 0], ids=["lu", "gmres"])
def test_random_walk_exit_time_is_exact(direct_max):
    n = 40

    def step(x, g):
        y = x + g
        return y, (y[:, 0] <= 0) | (y[:, 0] >= n)

    ch = terrain.build_cell_chain(step, _line_grid(0.0, n, n), [[20.5]], [[-1.0, 1.0]], [0.5, 0.5], 1)
    sol = terrain.solve_chain(ch, direct_max=direct_max)
    assert isinstance(ch.Q, sp.csr_matrix) and ch.Q.shape == (n, n)
    i = np.floor(ch.grid.samples(ch.keys, 1)[:, 0]) + 1  # site 1..N of each state
    # mean successful strides = mean exit time minus the fatal stride
    np.testing.assert_allclose(sol.mean_steps, i * (n + 1 - i) - 1, rtol=1e-10)
    assert sol.lambda2 == pytest.approx(math.cos(math.pi / (n + 1)), abs=1e-12)
    qsd = np.sin(math.pi * i / (n + 1))
    np.testing.assert_allclose(sol.qsd, qsd / qsd.sum(), atol=1e-10)
    assert np.all(sol.p_escaped == 0) and sol.qsd_escape == 0.0
    np.testing.assert_allclose(_row_sums(ch), 1.0, atol=1e-15)


# -- AR(1) against Nystrom -----------------------------------------------------------------------

A, S = 0.5, 0.4


def _nystrom(x, n=200):
    y, w = np.polynomial.legendre.leggauss(n)

    def kernel(u, v):
        return np.exp(-0.5 * ((v[None, :] - A * u[:, None]) / S) ** 2) / (S * math.sqrt(2 * math.pi))

    k = kernel(y, y) * w[None, :]
    t = np.linalg.solve(np.eye(n) - k, np.ones(n))
    t_x = 1.0 + (kernel(np.atleast_1d(x), y) * w[None, :]) @ t
    return t_x - 1.0, float(np.max(np.linalg.eigvals(k).real))


def _ar1(x, g):
    y = A * x + g
    return y, np.abs(y[:, 0]) >= 1.0


def test_ar1_exit_time_matches_nystrom():
    ref, lam_ref = _nystrom(np.array([0.0, 0.5]))
    assert ref[0] == pytest.approx(_nystrom(0.0, 100)[0][0], rel=1e-12)
    nodes, w = terrain.normal_quadrature(0.0, S, 128, 3)
    ch = terrain.build_cell_chain(_ar1, _line_grid(-1.0, 1.0, 400), [[0.0]], nodes, w, 3)
    sol = terrain.solve_chain(ch)
    at = ch.states(np.array([[0.0], [0.5]]))
    np.testing.assert_allclose(sol.mean_steps[at], ref, rtol=3e-3)
    # a rule of 4 node sets, taken together as one finer rule (as terrain_chain's first stride)
    point, off = terrain.mean_steps_at(
        ch, sol, [[0.0], [0.5]], _ar1, *terrain.normal_quadrature(0.0, S, 256, 4)
    )
    np.testing.assert_allclose(point, ref, rtol=3e-3)
    assert np.all(off == 0)
    assert sol.lambda2 == pytest.approx(lam_ref, abs=5e-5)
    # from the quasi-stationary law the lifetime is geometric: pi m = lambda2 / (1 - lambda2)
    assert sol.qsd @ sol.mean_steps == pytest.approx(sol.lambda2 / (1 - sol.lambda2), rel=1e-9)
    assert np.all(sol.qsd >= 0) and sol.qsd.sum() == pytest.approx(1.0)


def test_ar1_converges_as_cells_shrink():
    ref = _nystrom(0.0)[0][0]
    errs = []
    for n, nq in ((25, 8), (50, 16), (200, 64)):
        ch = terrain.build_cell_chain(
            _ar1, _line_grid(-1.0, 1.0, n), [[0.0]], *terrain.normal_quadrature(0.0, S, nq, 3), 3
        )
        errs.append(
            abs(
                terrain.mean_steps_at(
                    ch, terrain.solve_chain(ch), [[0.0]], _ar1, *terrain.normal_quadrature(0.0, S, 1024)
                )[0][0]
                - ref
            )
        )
    assert errs[0] > errs[1] > errs[2] and errs[2] / ref < 1e-3


def _nystrom_box(x, half=0.5, n=200):
    """The AR(1) followed only while in ``(-half, half)`` (fall at ``|y| >= 1``, escape between):
    at ``x``, the mean strides counting the escaping one and the escape probability, and the
    quasi-stationary law's escape fraction, by Gauss-Legendre Nystrom on the box."""
    y, w = np.polynomial.legendre.leggauss(n)
    y, w = half * y, half * w

    def kernel(u, v):
        return np.exp(-0.5 * ((v[None, :] - A * u[:, None]) / S) ** 2) / (S * math.sqrt(2 * math.pi))

    def p_out(u, edge):  # P(|A u + S xi| >= edge)
        return sp_stats.norm.sf((edge - A * u) / S) + sp_stats.norm.cdf((-edge - A * u) / S)

    k = kernel(y, y) * w[None, :]
    p_fall, p_esc = p_out(y, 1.0), p_out(y, half) - p_out(y, 1.0)
    m = np.linalg.solve(np.eye(n) - k, 1.0 - p_fall)
    e = np.linalg.solve(np.eye(n) - k, p_esc)
    x = np.atleast_1d(x)
    kx = kernel(x, y) * w[None, :]
    lam, vec = np.linalg.eig(k.T)
    q = np.abs(vec[:, int(np.argmax(lam.real))].real)  # masses of the QSD at the nodes
    return (
        1.0 - p_out(x, 1.0) + kx @ m,
        p_out(x, half) - p_out(x, 1.0) + kx @ e,
        q @ p_esc / (q @ (p_esc + p_fall)),
    )


def test_box_smaller_than_the_interval_reports_the_escape():
    """Cells on (-0.5, 0.5) only: what leaves them is reported as escape, against Nystrom on the box
    (the mean counts the escaping stride and stops there, a lower bound of the full lifetime)."""
    m_ref, e_ref, qe_ref = _nystrom_box(0.0)
    # the box's edge cuts through the noise: a fine slope rule (64 bins are 1 % off here, measured)
    nodes, w = terrain.normal_quadrature(0.0, S, 1024)
    ch = terrain.build_cell_chain(_ar1, _line_grid(-0.5, 0.5, 400), [[0.0]], nodes, w, 1)
    sol = terrain.solve_chain(ch)
    at = ch.states(np.array([[0.0]]))[0]
    np.testing.assert_allclose(_row_sums(ch), 1.0, atol=1e-13)
    assert sol.p_escaped[at] == pytest.approx(e_ref[0], rel=1e-3)
    assert sol.mean_steps[at] == pytest.approx(m_ref[0], rel=3e-3)
    assert sol.qsd_escape == pytest.approx(qe_ref, rel=1e-3)
    assert 0.5 < sol.p_escaped[at] < 1.0 and 1.0 < sol.mean_steps[at] < _nystrom(0.0)[0][0]


# -- the walker ------------------------------------------------------------------------------------


def test_chain_at_sigma_zero_is_the_stride_map():
    z = walker.periodic_orbit(GAMMA, 1).points[0]
    grid = terrain.CellGrid(z - 0.01, np.eye(2), np.zeros(2), np.full(2, 0.02), (12, 12))
    nodes, w = terrain.slope_quadrature(GAMMA, 0.0, 8)
    every = grid.samples(np.arange(144), 1)  # seed the closure with every cell, reachable or not
    ch = terrain.build_cell_chain(terrain.walker_map(), grid, every, nodes, w, 1, max_states=144)
    centres = grid.samples(ch.keys, 1)
    a, b, _, f = walker.stride(centres[:, 0], centres[:, 1], GAMMA)
    dest = ch.states(np.stack([a, b], axis=-1))
    q = ch.Q.toarray()
    for i in range(ch.keys.size):
        if f[i] != 0:
            assert ch.p_fall[i] == 1.0 and q[i].sum() == 0
        elif dest[i] >= 0:
            assert q[i, dest[i]] == 1.0 and q[i].sum() == 1.0
        else:
            assert ch.p_escape[i] == 1.0
    assert np.count_nonzero(f) > 0 and np.count_nonzero(f == 0) > 0


@pytest.fixture(scope="module")
def walker_chain():
    """The walker's chain at gamma 0.011, sigma 0.003 with 2 x 2 sample points a cell (so the slope
    rule has 4 node sets) and a 20000-walker Monte Carlo from the same attractor."""
    res = terrain.terrain_chain(GAMMA, 0.003, 48, 2, n_slopes=16)
    return res, terrain.attractor_lifetime(GAMMA, 0.003, 20000, seed=11)


def test_walker_chain_structure(walker_chain):
    """The solution against dense numpy linear algebra on the same Q (another algorithm than the
    sparse LU and ARPACK), the estimate from the attractor point against its definition (one exact
    stride on each node of the fine rule, then the cells) and both estimates against the Monte
    Carlo (the 48-cell chain is 5 % short of it: measured 7.08 and 7.00 against 7.41 +- 0.04)."""
    res, mc = walker_chain
    ch, sol = res.chain, res.solution
    n = res.n_states
    assert isinstance(ch.Q, sp.csr_matrix) and ch.Q.shape == (n, n) and ch.nodes.shape == (4, 16)
    np.testing.assert_allclose(_row_sums(ch), 1.0, atol=1e-13)
    a = np.eye(n) - ch.Q.toarray()
    np.testing.assert_allclose(sol.mean_steps, np.linalg.solve(a, 1.0 - ch.p_fall), rtol=1e-9)
    # every walk ends, by a fall or by leaving the box
    np.testing.assert_allclose(np.linalg.solve(a, ch.p_fall) + sol.p_escaped, 1.0, atol=1e-9)
    w, v = np.linalg.eig(ch.Q.toarray().T)
    k = int(np.argmax(w.real))
    assert res.lambda2 == pytest.approx(w[k].real, abs=1e-10)
    np.testing.assert_allclose(sol.qsd, np.abs(v[:, k].real) / np.abs(v[:, k].real).sum(), atol=1e-9)
    assert 0 < res.lambda2 < 1 and res.relaxation == pytest.approx(1 / (1 - res.lambda2))
    assert np.all(res.p_escape < 1e-3) and res.qsd_escape < 1e-3
    assert res.starts.shape == (1, 2) and res.mean_cell[0] == sol.mean_steps[ch.states(res.starts)[0]]
    # mean_point by its definition: the first stride exact, on all 4 x 512 nodes at once
    nodes, wts = terrain.slope_quadrature(GAMMA, 0.003, LIFT_BINS, 4)
    x = res.starts[0]
    total = 0.0
    for g, wt in zip(nodes.ravel(), np.broadcast_to(wts / 4, nodes.shape).ravel(), strict=True):
        th, dth, _, fall = walker.stride(x[0], x[1], float(g))
        if fall == 0:
            at = ch.states(np.array([[th, dth]]))[0]
            total += wt * (1.0 + (sol.mean_steps[at] if at >= 0 else 0.0))
    assert res.mean_point[0] == pytest.approx(total, rel=1e-12)
    for est in (res.mean_point[0], res.mean_cell[0]):
        assert abs(est - mc.mean) < 0.08 * mc.mean + 3 * mc.sem, (est, mc.mean)


def test_chain_agrees_with_monte_carlo_on_a_short_lived_case():
    """gamma 0.011, sigma 0.003: mean lifetime about 7 strides, so both are cheap."""
    mc = terrain.attractor_lifetime(GAMMA, 0.003, 20000, seed=11)
    conv = terrain.chain_convergence(GAMMA, 0.003, (64, 128), n_slopes=32, workers=2)
    assert conv.error < 0.05 * conv.mean[-1]
    assert abs(conv.mean[-1] - mc.mean) <= 2 * mc.sem + conv.error
    # the survival curve's geometric decay is the chain's lambda2
    q, q_sem = terrain.decay_rate(mc.steps)
    assert abs(q - conv.lambda2[-1]) <= 3 * q_sem + conv.lambda2_error


@pytest.mark.slow
def test_chain_agrees_with_monte_carlo_period_two():
    cmp = terrain.compare(0.016, 0.002, 20000, (64, 128, 256), n_slopes=64, workers=2)
    assert cmp.agrees, cmp


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(sigma=0.0),
        dict(sigma=-1e-3),
        dict(m=0),
        dict(n_slopes=0),
        dict(cells=0),
        dict(cells=(4, 4, 4)),
        dict(pad=-1.0),
        dict(workers=0),
        dict(gamma=0.0),
    ],
)
def test_terrain_chain_rejects_bad_arguments(kwargs):
    args = dict(gamma=GAMMA, sigma=0.003) | kwargs
    with pytest.raises(ValueError):
        terrain.terrain_chain(args.pop("gamma"), args.pop("sigma"), **args)


def test_cell_chain_rejects_bad_arguments():
    grid = _line_grid(-1.0, 1.0, 10)
    rule = terrain.normal_quadrature(0.0, S, 4)
    with pytest.raises(ValueError):
        terrain.build_cell_chain(_ar1, grid, [[2.0]], *rule, 1)  # start outside the box
    with pytest.raises(ValueError):
        terrain.build_cell_chain(_ar1, grid, [[0.0]], rule[0], rule[1] * 2, 1)
    with pytest.raises(ValueError):
        terrain.build_cell_chain(_ar1, grid, [[0.0]], np.zeros((2, 4)), rule[1], 3)  # 2 rows, 3 samples
    with pytest.raises(ValueError):
        terrain.build_cell_chain(_ar1, grid, [[0.0]], *rule, 1, max_states=3)
