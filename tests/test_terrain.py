"""walker.terrain: the slope law, the Monte Carlo from the attractor and the grid map.

The noisy counter is checked against a slow stand-in written here from the model's definition
(numpy's own Philox keyed by (seed, stream index), a redraw loop, one ``walker.stride`` per step):
its stream differs from the kernel's, so the two agree in distribution, not draw for draw.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from reference import ref_count_steps, ref_stride
from scipy import stats

import walker
from walker import terrain
from walker.terrain import montecarlo

GAMMA = 0.011


def standin_count(
    theta1, dtheta1, gamma, sigma, n_max, seed=0, settings=None, *, start_index=None, parallel=True
):
    """The model, stride by stride: ``(steps, theta1_end, dtheta1_end, fall)`` like the kernel."""
    th = np.asarray(theta1, dtype=float).ravel()
    dth = np.asarray(dtheta1, dtype=float).ravel()
    idx = np.arange(th.size) if start_index is None else np.asarray(start_index).ravel()
    steps = np.zeros(th.size, dtype=np.int16)
    end_th, end_dth = th.copy(), dth.copy()
    fall = np.zeros(th.size, dtype=np.int8)
    for i in range(th.size):
        rng = np.random.Generator(np.random.Philox(key=(int(seed) << 64) | int(idx[i])))
        a, b = th[i], dth[i]
        for _ in range(n_max):
            g = gamma
            if sigma > 0:
                g = -1.0
                while not 0.0 < g < 0.1:
                    g = gamma + sigma * rng.standard_normal()
            na, nb, _, f = walker.stride(a, b, g, settings=settings)
            if f != 0:
                fall[i] = f
                break
            a, b = na, nb
            steps[i] += 1
        end_th[i], end_dth[i] = a, b
    return steps, end_th, end_dth, fall


def geometric_counter(p_fall):
    """A counter whose walkers fall with probability ``p_fall`` at every stride, independently
    (steps ~ Geometric: mean ``(1 - p) / p``, variance ``(1 - p) / p^2``); reproducible per call."""

    def count(
        theta1, dtheta1, gamma, sigma, n_max, seed=0, settings=None, *, start_index=None, parallel=True
    ):
        idx = np.asarray(start_index, dtype=np.uint64).ravel()
        rng = np.random.default_rng([int(seed) % 2**63, int(idx[0]) if idx.size else 0, idx.size])
        t = rng.geometric(p_fall, idx.size) - 1
        steps = np.minimum(t, n_max)
        return steps.astype(np.int16), np.asarray(theta1), np.asarray(dtheta1), (t < n_max).astype(np.int8)

    return count


@pytest.fixture(scope="module")
def fixed_point():
    return walker.periodic_orbit(GAMMA, 1).points[0]


# -- the slope law -------------------------------------------------------------------------------


@pytest.mark.parametrize("gamma,sigma", [(0.011, 0.003), (0.004, 0.003), (0.098, 0.01)])
def test_quadrature_integrates_the_truncated_normal(gamma, sigma):
    nodes, w = terrain.slope_quadrature(gamma, sigma, 64, 9)
    assert nodes.shape == (9, 64) and np.all((nodes > 0) & (nodes < 0.1))
    assert np.all(np.diff(nodes, axis=1) > 0) and w.sum() == pytest.approx(1.0, abs=1e-14)
    law = stats.truncnorm(-gamma / sigma, (0.1 - gamma) / sigma, loc=gamma, scale=sigma)
    # every node set has the law's mean and variance exactly (moment matching), and its fourth
    # central moment nearly
    np.testing.assert_allclose(nodes @ w, law.mean(), rtol=1e-12)
    np.testing.assert_allclose(((nodes - law.mean()) ** 2) @ w, law.var(), rtol=1e-10)
    np.testing.assert_allclose(
        ((nodes - law.mean()) ** 4) @ w,
        law.moment(4)
        - 4 * law.mean() * law.moment(3)
        + 6 * law.mean() ** 2 * law.moment(2)
        - 3 * law.mean() ** 4,
        rtol=2e-3,
    )


def test_quadrature_at_sigma_zero_is_the_slope_itself():
    nodes, w = terrain.slope_quadrature(GAMMA, 0.0, 32, 4)
    assert nodes.shape == (4, 1) and np.all(nodes == GAMMA) and w.tolist() == [1.0]


def test_draw_slopes_is_the_truncated_law():
    rng = np.random.default_rng(5)
    g = terrain.draw_slopes(0.004, 0.004, 20000, rng)
    assert np.all((g > 0) & (g < 0.1))
    law = stats.truncnorm(-1.0, (0.1 - 0.004) / 0.004, loc=0.004, scale=0.004)
    assert stats.kstest(g, law.cdf).pvalue > 1e-3
    assert np.all(terrain.draw_slopes(GAMMA, 0.0, 5, rng) == GAMMA)


def test_kernel_slopes_follow_the_same_law():
    g = walker.noisy_slopes(0.004, 0.004, 40, seed=3, index=np.arange(500)).ravel()
    law = stats.truncnorm(-1.0, (0.1 - 0.004) / 0.004, loc=0.004, scale=0.004)
    assert stats.kstest(g, law.cdf).pvalue > 1e-3


# -- sigma = 0 is the deterministic map -----------------------------------------------------------


def test_map_at_sigma_zero_equals_count_steps():
    th, dth = (np.asarray(x).reshape(8, 8) for x in walker.from_rotated(*_window(64, 11)))
    steps, _, _, fall = walker.count_steps(th, dth, GAMMA, 60)
    res = terrain.lifetime_map(th, dth, GAMMA, 0.0, 3, 20, n_max=60)
    assert np.array_equal(res.mean_steps, steps.astype(float))
    assert np.all(res.sem_steps == 0.0)
    assert np.array_equal(res.p_survive, (steps >= 20).astype(float))
    assert np.array_equal(res.n_censored, 3 * (fall == 0))
    assert 0 < np.count_nonzero(fall == 0) < 64  # the sample holds basin points and falls


def test_standin_and_kernel_at_sigma_zero_follow_the_scipy_reference(fixed_point):
    """At sigma = 0 the stand-in and the noisy kernel (through terrain.walk) both give the step
    counts, fall codes and end points of the scipy DOP853 reference iterated stride by stride
    (tests/reference.py); a disagreement is allowed only on an orbit passing within 1e-6 of a
    boundary of D (the reference's margin), as in test_stride.py."""
    th, dth = walker.from_rotated(*_window(12, 4))
    # and two starts near the fixed point, which keep walking (a reference stride costs 0.4 s)
    th, dth = (
        np.append(th, fixed_point[0] + [0.003, -0.002]),
        np.append(dth, fixed_point[1] + [-0.003, 0.001]),
    )
    stand = standin_count(th, dth, GAMMA, 0.0, 6)
    kern = walker.noisy_count_steps(th, dth, GAMMA, 0.0, 6, seed=5)
    walked, cens, _ = terrain.walk(th, dth, GAMMA, 0.0, np.arange(th.size), n_max=6, max_rounds=1)
    assert np.array_equal(walked, kern[0]) and np.array_equal(cens, kern[3] == 0)
    for i in range(th.size):
        steps, end_th, end_dth, cause, margin = ref_count_steps(th[i], dth[i], GAMMA, 6)
        for name, got in (("stand-in", stand), ("kernel", kern)):
            same = got[0][i] == steps and got[3][i] == cause
            assert same or margin < 1e-6, (name, i, got[0][i], steps, got[3][i], cause)
            if same:
                np.testing.assert_allclose([got[1][i], got[2][i]], [end_th, end_dth], atol=1e-8)
    # walkers that keep going, ones that fall at once and ones that fall later, two fall causes
    assert np.count_nonzero(stand[3] == 0) == 2 and len(set(stand[0].tolist())) >= 3
    assert len(set(stand[3].tolist())) >= 3


def _window(n, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(-0.04, 0.02, n), rng.uniform(0.2, 1.0, n)


# -- the kernel against the stand-in, in distribution ----------------------------------------------


def _bins(steps, edges):
    return np.histogram(steps, bins=edges)[0]


def test_kernel_and_standin_walk_alike(fixed_point):
    sigma = 0.003
    n_k, n_s = 20000, 1500
    kern, _, _ = terrain.walk(
        np.full(n_k, fixed_point[0]), np.full(n_k, fixed_point[1]), GAMMA, sigma, np.arange(n_k), seed=1
    )
    stand, _, _ = terrain.walk(
        np.full(n_s, fixed_point[0]),
        np.full(n_s, fixed_point[1]),
        GAMMA,
        sigma,
        np.arange(n_s),
        seed=1,
        counter=standin_count,
    )
    z = (kern.mean() - stand.mean()) / math.hypot(kern.std() / math.sqrt(n_k), stand.std() / math.sqrt(n_s))
    assert abs(z) < 4.0
    edges = [0, 3, 4, 5, 6, 7, 8, 9, 10, 12, 15, 20, 10**6]
    table = np.stack([_bins(kern, edges), _bins(stand, edges)])
    assert stats.chi2_contingency(table).pvalue > 1e-3


# -- chunk invariance ------------------------------------------------------------------------------


def _near_orbit_grid(fixed_point, shape):
    a = np.linspace(-0.004, 0.004, shape[0])[:, None]
    b = np.linspace(-0.004, 0.004, shape[1])[None, :]
    return fixed_point[0] + a + 0 * b, fixed_point[1] + b + 0 * a


@pytest.mark.parametrize("counter", [None, standin_count], ids=["kernel", "standin"])
def test_map_is_chunk_invariant(fixed_point, counter):
    shape = (6, 5) if counter is None else (3, 4)
    th, dth = _near_orbit_grid(fixed_point, shape)
    kw = dict(n_max=400, seed=9, counter=counter)
    whole = terrain.lifetime_map(th, dth, GAMMA, 0.002, 4, 10, **kw)
    gidx = np.arange(th.size).reshape(shape)
    tiled = [np.empty(shape) for _ in range(4)]
    for rows in (slice(0, 2), slice(2, None)):
        for cols in (slice(0, 3), slice(3, None)):
            t = terrain.lifetime_map(
                th[rows, cols], dth[rows, cols], GAMMA, 0.002, 4, 10, point_index=gidx[rows, cols], **kw
            )
            for out, part in zip(tiled, (t.mean_steps, t.sem_steps, t.p_survive, t.n_censored), strict=True):
                out[rows, cols] = part
    for out, ref in zip(
        tiled, (whole.mean_steps, whole.sem_steps, whole.p_survive, whole.n_censored), strict=True
    ):
        assert np.array_equal(out, ref)
    chunked = terrain.lifetime_map(th, dth, GAMMA, 0.002, 4, 10, chunk=7, parallel=False, **kw)
    assert np.array_equal(chunked.mean_steps, whole.mean_steps)
    assert np.array_equal(chunked.p_survive, whole.p_survive)
    # a point's values follow its index, wherever it sits in the call
    perm = np.random.default_rng(0).permutation(th.size)
    moved = terrain.lifetime_map(
        th.ravel()[perm], dth.ravel()[perm], GAMMA, 0.002, 4, 10, point_index=gidx.ravel()[perm], **kw
    )
    assert np.array_equal(moved.mean_steps, whole.mean_steps.ravel()[perm])
    assert whole.mean_steps.std() > 0  # the points differ: the test compares something


# -- standard errors, censoring --------------------------------------------------------------------


def test_standard_errors_are_right_for_geometric_lifetimes():
    p, n, reps = 0.1, 400, 2000
    count = geometric_counter(p)
    mu, sd = (1 - p) / p, math.sqrt(1 - p) / p
    means, sems, band_hits = [], [], 0
    for r in range(reps):
        steps, cens, _ = terrain.walk(
            np.ones(n), -np.ones(n), GAMMA, 0.001, np.arange(n), seed=r, counter=count
        )
        mean, sem, surv, tail = terrain.survival_summary(steps, cens, 32767)
        assert not tail
        means.append(mean)
        sems.append(sem)
        band_hits += surv.lower[5] <= (1 - p) ** 5 <= surv.upper[5]
    means, sems = np.array(means), np.array(sems)
    assert np.mean(sems) == pytest.approx(sd / math.sqrt(n), rel=0.03)
    assert np.std(means, ddof=1) == pytest.approx(sd / math.sqrt(n), rel=0.08)
    assert np.mean(means) == pytest.approx(mu, abs=4 * sd / math.sqrt(n * reps))
    coverage = np.mean(np.abs(means - mu) <= 1.959964 * sems)
    assert 0.93 <= coverage <= 0.97
    assert 0.93 <= band_hits / reps <= 0.97


def test_survivors_at_the_cap_are_continued_or_counted_censored():
    p, n = 0.1, 2000
    count = geometric_counter(p)
    mu, sd = (1 - p) / p, math.sqrt(1 - p) / p
    # continued in rounds of 5 strides: the total is still geometric
    steps, cens, strides = terrain.walk(
        np.ones(n), -np.ones(n), GAMMA, 0.001, np.arange(n), n_max=5, max_rounds=1000, counter=count
    )
    assert not cens.any() and strides == steps.sum() + n
    assert steps.mean() == pytest.approx(mu, abs=4 * sd / math.sqrt(n))
    # cut at 10: a third of the walkers are censored; the tail fit restores the mean without bias
    ests = []
    for r in range(200):
        steps, cens, _ = terrain.walk(
            np.ones(500),
            -np.ones(500),
            GAMMA,
            0.001,
            np.arange(500),
            seed=r,
            n_max=5,
            max_rounds=2,
            counter=count,
        )
        assert cens.any() and np.all(steps[cens] == 10)
        mean, _, surv, tail = terrain.survival_summary(steps, cens, 10)
        assert tail and surv.p[10] == pytest.approx(cens.mean())
        ests.append(mean)
    assert np.mean(ests) == pytest.approx(mu, abs=4 * np.std(ests) / math.sqrt(200))


def test_round_seeds_are_fresh_and_reproducible():
    seeds = [montecarlo.round_seed(7, r) for r in range(5)]
    assert seeds[0] == 7 and len(set(seeds)) == 5
    assert seeds == [montecarlo.round_seed(7, r) for r in range(5)]
    assert all(0 <= s < 2**64 for s in seeds)


def countdown_counter(calls):
    """A deterministic counter: a walker at ``theta1 = L`` has ``L`` successful strides left, so a
    call takes ``min(L, n_max)`` of them, falls where ``L < n_max`` and returns ``L - steps`` as its
    end state; every call's seed is appended to ``calls``."""

    def count(
        theta1, dtheta1, gamma, sigma, n_max, seed=0, settings=None, *, start_index=None, parallel=True
    ):
        calls.append(int(seed))
        life = np.asarray(theta1, dtype=float).round().astype(np.int64)
        steps = np.minimum(life, n_max)
        return steps.astype(np.int16), (life - steps).astype(float), np.asarray(dtheta1), (life < n_max)

    return count


def test_continued_walkers_carry_their_state_and_total_exactly():
    """Walkers with a known number of strides left, continued in rounds of 3: each total is exactly
    that number, those left at the cap (3 x 4 = 12 strides) censored at 12, the strides simulated
    are the successful ones plus one fatal stride per fall, and round r uses round_seed(seed, r)
    (fresh keys: not a replay of round 0's slopes)."""
    life = np.array([0, 1, 2, 3, 4, 7, 11, 12, 13, 40])
    calls = []
    steps, cens, strides = terrain.walk(
        life.astype(float),
        np.zeros(life.size),
        GAMMA,
        0.001,
        np.arange(life.size),
        seed=7,
        n_max=3,
        max_rounds=4,
        counter=countdown_counter(calls),
    )
    np.testing.assert_array_equal(steps, np.minimum(life, 12))
    np.testing.assert_array_equal(cens, life >= 12)
    assert strides == np.minimum(life, 12).sum() + np.count_nonzero(life < 12)
    assert calls == [montecarlo.round_seed(7, r) for r in range(4)] and len(set(calls)) == 4


def test_continued_walkers_match_one_long_call(fixed_point):
    n = 6000
    x = np.full(n, fixed_point[0]), np.full(n, fixed_point[1])
    long, _, _ = terrain.walk(*x, GAMMA, 0.003, np.arange(n), seed=2)
    short, cens, _ = terrain.walk(*x, GAMMA, 0.003, np.arange(n), seed=3, n_max=2, max_rounds=500)
    assert not cens.any()
    sem = math.hypot(long.std(), short.std()) / math.sqrt(n)
    assert abs(long.mean() - short.mean()) < 4 * sem
    edges = [0, 3, 4, 5, 6, 7, 8, 9, 10, 12, 15, 20, 10**6]
    assert stats.chi2_contingency(np.stack([_bins(long, edges), _bins(short, edges)])).pvalue > 1e-3


# -- the attractor run -----------------------------------------------------------------------------


def start_geometric_counter(starts, p_fall):
    """Like :func:`geometric_counter`, but a walker starting at ``starts[j]`` falls with probability
    ``p_fall[j]`` per stride (steps from it ~ Geometric, mean ``(1 - p_j) / p_j``)."""

    def count(
        theta1, dtheta1, gamma, sigma, n_max, seed=0, settings=None, *, start_index=None, parallel=True
    ):
        idx = np.asarray(start_index, dtype=np.uint64).ravel()
        rng = np.random.default_rng([int(seed) % 2**63, int(idx[0]) if idx.size else 0, idx.size])
        th = np.asarray(theta1, dtype=float).ravel()
        which = np.argmin(np.abs(th[:, None] - starts[None, :, 0]), axis=1)
        t = rng.geometric(np.asarray(p_fall)[which]) - 1
        steps = np.minimum(t, n_max)
        return steps.astype(np.int16), th, np.asarray(dtheta1), (t < n_max).astype(np.int8)

    return count


def test_attractor_lifetime_period_two_and_survival():
    """From the period-2 orbit at gamma 0.016 (its two points checked against the scipy reference
    stride), walkers alternate between the two points; with a counter whose fall probability is
    0.1 from one point and 0.2 from the other, every summary has a closed form: start means 9 and 4,
    the mean 6.5, the standard deviation of the mixture sqrt((90 + 20) / 2 + 2.5^2), the survival
    curve ((0.9^n + 0.8^n) / 2) inside its 95 % bands at most n."""
    n = 20000
    starts = terrain.attractor_starts(0.016)
    assert starts.shape == (2, 2)
    for j in range(2):
        a, b, _, cause = ref_stride(*starts[j], 0.016)
        assert cause == walker.FALL_NONE
        np.testing.assert_allclose([a, b], starts[1 - j], atol=1e-8)
    assert abs(starts[0, 0] - starts[1, 0]) > 1e-3  # two distinct points: the counter tells them apart
    p_fall = np.array([0.1, 0.2])
    res = terrain.attractor_lifetime(0.016, 0.002, n, seed=4, counter=start_geometric_counter(starts, p_fall))
    np.testing.assert_array_equal(res.starts, starts)
    mu = (1 - p_fall) / p_fall
    sd = np.sqrt(1 - p_fall) / p_fall
    np.testing.assert_allclose(res.start_mean, mu, atol=float(4 * sd.max() / math.sqrt(n / 2)))
    np.testing.assert_allclose(res.start_sem, sd / math.sqrt(n / 2), rtol=0.1)
    sd_all = math.sqrt(np.mean(sd**2) + np.var(mu))
    assert res.mean == pytest.approx(mu.mean(), abs=4 * sd_all / math.sqrt(n))
    assert res.sem == pytest.approx(sd_all / math.sqrt(n), rel=0.05)
    s = res.survival
    exact = 0.5 * ((1 - p_fall[0]) ** s.n + (1 - p_fall[1]) ** s.n)
    inside = (s.lower <= exact) & (exact <= s.upper)
    assert s.p[0] == 1.0 and np.all(np.diff(s.p) <= 0) and np.mean(inside[:40]) >= 0.85
    # mean = sum over n >= 1 of P(steps >= n)
    assert res.mean == pytest.approx(s.p[1:].sum(), rel=1e-12)
    assert res.n_censored == 0 and not res.tail and res.strides == res.steps.sum() + n
    # the real walker from those points: every walker falls, 2000 from each point
    real = terrain.attractor_lifetime(0.016, 0.002, 4000, seed=4)
    np.testing.assert_array_equal(real.starts, starts)
    assert real.n_censored == 0 and real.strides == real.steps.sum() + 4000
    assert real.mean == pytest.approx(real.start_mean.mean(), rel=1e-12)


def test_attractor_lifetime_with_a_stand_in_counter_and_known_answer():
    res = terrain.attractor_lifetime(GAMMA, 0.001, 3000, counter=geometric_counter(0.05))
    assert res.mean == pytest.approx(19.0, abs=4 * math.sqrt(0.95) / 0.05 / math.sqrt(3000))


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(sigma=-0.001),
        dict(sigma=float("nan")),
        dict(sigma="0.1"),
        dict(n_walkers=0),
        dict(n_walkers=2.5),
        dict(n_max=0),
        dict(n_max=40000),
        dict(max_rounds=0),
        dict(seed=-1),
        dict(gamma=0.2),
    ],
)
def test_attractor_lifetime_rejects_bad_arguments(kwargs):
    args = dict(gamma=GAMMA, sigma=0.002, n_walkers=10) | kwargs
    with pytest.raises(ValueError):
        terrain.attractor_lifetime(args.pop("gamma"), args.pop("sigma"), args.pop("n_walkers"), **args)


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(n_survive=-1),
        dict(n_survive=101),
        dict(point_index=np.arange(3)),
        dict(point_index=np.array([[0.0, 1.0]])),
        dict(point_index=-np.ones((1, 2), dtype=int)),
        dict(chunk=0),
    ],
)
def test_lifetime_map_rejects_bad_arguments(kwargs, fixed_point):
    th, dth = np.full((1, 2), fixed_point[0]), np.full((1, 2), fixed_point[1])
    args = dict(n_survive=5) | kwargs
    with pytest.raises(ValueError):
        terrain.lifetime_map(th, dth, GAMMA, 0.002, 2, args.pop("n_survive"), n_max=100, **args)
    with pytest.raises(ValueError):
        terrain.lifetime_map([np.nan], [0.0], GAMMA, 0.002, 2, 5)


def test_walk_rejects_bad_arguments():
    x = np.ones(3), -np.ones(3)
    for kwargs in (
        dict(index=np.arange(2)),
        dict(index=np.array([0.0, 1.0, 2.0])),
        dict(index=-np.arange(3)),
        dict(index=np.arange(3), n_max=0),
        dict(index=np.arange(3), max_rounds=0),
        dict(index=np.arange(3), seed=2**64),
    ):
        idx = kwargs.pop("index")
        with pytest.raises(ValueError):
            terrain.walk(*x, GAMMA, 0.001, idx, counter=geometric_counter(0.5), **kwargs)
