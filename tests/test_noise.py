"""The rough-terrain step counter (walker.noise): its random numbers, its model and its determinism."""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest
from conftest import GAMMA, window_sample
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

import walker
from walker.noise import philox4x64, slope_draw

U64 = np.uint64

# (key, counter): small and large words, and a counter whose first word wraps (numpy's carry).
PHILOX_CASES = [
    (0, (1, 0, 0, 0)),
    (5, (1, 0, 0, 0)),
    (2**64 - 1, (2**64 - 1, 2**64 - 1, 2**64 - 1, 2**64 - 1)),
    (0x243F6A8885A308D3 + (0x13198A2E03707344 << 64), (0xA4093822299F31D0, 0x082EFA98EC4E6C89, 7, 3)),
    (12345, (0, 9, 2**63, 1)),
]


@pytest.mark.parametrize("key, ctr", PHILOX_CASES)
def test_philox_matches_numpy_raw_output(key, ctr):
    """philox4x64 of counter c under key k equals the first block numpy.random.Philox(key=k,
    counter=c - 1).random_raw(4) gives (numpy increments its counter before encrypting; the counter
    is four little-endian 64-bit words, the key two), bit for bit."""
    prev = (sum(w << (64 * i) for i, w in enumerate(ctr)) - 1) % 2**256
    want = np.random.Philox(key=key, counter=prev).random_raw(4)
    got = philox4x64(*(U64(w) for w in ctr), U64(key % 2**64), U64(key >> 64))
    assert [int(w) for w in got] == [int(w) for w in want]


def test_philox_stream_of_numpy_continues_through_successive_counters():
    """Eight successive blocks (32 words) of numpy's stream are the blocks of counters 1..8."""
    want = np.random.Philox(key=99, counter=0).random_raw(32)
    got = [int(w) for c in range(1, 9) for w in philox4x64(U64(c), U64(0), U64(0), U64(0), U64(99), U64(0))]
    assert got == [int(w) for w in want]


def test_slope_draw_is_the_documented_box_muller_of_the_philox_block():
    """slope_draw's first attempt is gamma + sigma sqrt(-2 ln u1) cos(2 pi u2) with u1, u2 from
    the first two words of the block (index, step, 0, 0), recomputed here in Python."""
    seed, index, step, gamma, sigma = 7, 123456, 17, 0.05, 0.004
    w = np.random.Philox(key=seed, counter=[index - 1, step, 0, 0]).random_raw(2)
    u1 = ((int(w[0]) >> 11) + 1) * 2.0**-53
    u2 = (int(w[1]) >> 11) * 2.0**-53
    want = gamma + sigma * (math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2))
    assert 0.0 < want < 0.1
    assert slope_draw(gamma, sigma, U64(seed), index, step) == want


def _truncnorm(gamma, sigma):
    return stats.truncnorm((0.0 - gamma) / sigma, (0.1 - gamma) / sigma, loc=gamma, scale=sigma)


@pytest.mark.parametrize("gamma, sigma", [(0.011, 0.002), (0.004, 0.004), (0.095, 0.01)])
def test_slope_distribution_is_the_truncated_normal(gamma, sigma):
    """On 400 000 draws (2 000 starts x 200 steps, seed 1), every slope lies in (0, 0.1) and the
    sample mean, standard deviation and fraction below gamma match the truncated normal within
    5 standard errors of their estimates (truncation matters at the last two parameter sets)."""
    g = walker.noisy_slopes(gamma, sigma, 200, seed=1, index=np.arange(2000)).ravel()
    n = g.size
    assert np.all((g > 0.0) & (g < 0.1))
    ref = _truncnorm(gamma, sigma)
    mean, std = ref.mean(), ref.std()
    assert abs(g.mean() - mean) < 5.0 * std / math.sqrt(n)
    dev2 = (g - g.mean()) ** 2
    se_var = dev2.std() / math.sqrt(n)  # standard error of the sample variance
    assert abs(g.var() - std**2) < 5.0 * se_var
    p = ref.cdf(gamma)
    assert abs(np.mean(g < gamma) - p) < 5.0 * math.sqrt(p * (1 - p) / n)
    # independence of successive steps: lag-1 correlation within a start is zero to 5 sigma
    s = walker.noisy_slopes(gamma, sigma, 200, seed=1, index=np.arange(2000))
    a, b = s[:, :-1].ravel() - g.mean(), s[:, 1:].ravel() - g.mean()
    assert abs(np.mean(a * b) / g.var()) < 5.0 / math.sqrt(a.size)


def test_sigma_zero_is_count_steps_bit_for_bit():
    """sigma = 0: noisy_count_steps returns exactly count_steps(capture=None) -- steps, fall and
    the end states, bit for bit -- on window points and on points decided at t = 0 (invalid,
    backward), in the parallel and the serial driver; and the slopes are gamma itself."""
    th, dth = window_sample(3000, 4)
    th = np.concatenate([th, [-0.1, 0.3, 0.0]])
    dth = np.concatenate([dth, [-0.2, -0.05, -0.2]])
    want = walker.count_steps(th, dth, GAMMA, 60)
    for got in (
        walker.noisy_count_steps(th, dth, GAMMA, 0.0, 60, seed=3),
        walker.noisy_count_steps_serial(th, dth, GAMMA, 0.0, 60, seed=3),
    ):
        for x, y in zip(got, want, strict=True):
            assert x.dtype == y.dtype
            np.testing.assert_array_equal(x, y)
    assert np.all(walker.noisy_slopes(GAMMA, 0.0, 5, index=np.arange(3)) == GAMMA)


def test_model_is_the_stride_map_at_the_drawn_slopes():
    """For single starts, iterating walker.stride at the slopes noisy_slopes gives (step k on
    slope k) reproduces noisy_count_steps' steps, fall and end state exactly."""
    th, dth = window_sample(40, 9)
    idx = np.arange(40) + 1000
    sigma, n_max = 0.002, 30
    steps, a, b, fall = walker.noisy_count_steps(th, dth, GAMMA, sigma, n_max, seed=5, index_offset=1000)
    slopes = walker.noisy_slopes(GAMMA, sigma, n_max, seed=5, index=idx)
    for i in range(th.size):
        x = (float(th[i]), float(dth[i]))
        k, f = 0, walker.FALL_NONE
        while k < n_max:
            nx, ndx, _, f = walker.stride(*x, float(slopes[i, k]))
            if f != walker.FALL_NONE:
                break
            x = (nx, ndx)
            k += 1
        assert (steps[i], fall[i], a[i], b[i]) == (k, f, x[0], x[1])
    assert len(set(steps.tolist())) > 2


def test_same_seed_same_result_whatever_threads_tiles_and_order():
    """One seed: identical results (bit for bit) on 1 and 2 numba threads, serial and parallel,
    for a 2-D grid computed whole, in two halves with index_offset, in a 2-D tile with start_index
    (its grid indices), and with its points reversed (start_index reversed alike)."""
    th, dth = walker.from_rotated(*np.meshgrid(np.linspace(-0.04, 0.02, 48), np.linspace(0.2, 1.0, 40)))
    args = (GAMMA, 0.003, 40)
    nthreads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = walker.noisy_count_steps(th, dth, *args, seed=11)
        numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
        two = walker.noisy_count_steps(th, dth, *args, seed=11)
    finally:
        numba.set_num_threads(nthreads)
    serial = walker.noisy_count_steps_serial(th, dth, *args, seed=11)
    ft, fd = th.ravel(), dth.ravel()
    half = ft.size // 2 + 7
    lo = walker.noisy_count_steps_serial(ft[:half], fd[:half], *args, seed=11)
    hi = walker.noisy_count_steps(ft[half:], fd[half:], *args, seed=11, index_offset=half)
    flat_idx = np.arange(th.size).reshape(th.shape)
    tile = (slice(5, 23), slice(10, 40))
    t = walker.noisy_count_steps(th[tile], dth[tile], *args, seed=11, start_index=flat_idx[tile])
    rev = walker.noisy_count_steps(ft[::-1], fd[::-1], *args, seed=11, start_index=flat_idx.ravel()[::-1])
    for j in range(4):
        np.testing.assert_array_equal(one[j], two[j])
        np.testing.assert_array_equal(one[j], serial[j])
        np.testing.assert_array_equal(one[j].ravel(), np.concatenate([lo[j], hi[j]]))
        np.testing.assert_array_equal(one[j][tile], t[j])
        np.testing.assert_array_equal(one[j].ravel()[::-1], rev[j])
    other = walker.noisy_count_steps(th, dth, *args, seed=12)
    assert np.any(other[0] != one[0])  # the seed matters
    assert np.any(one[0] != walker.count_steps(th, dth, GAMMA, 40)[0])  # and so does the noise


@pytest.mark.parametrize("sigma", [0.0005, 0.003])
def test_lanes_equal_the_scalar_kernel_under_noise(sigma):
    """Under noise (a slope per lane that changes every stride) the lane engine, serial and
    parallel, returns the single-point kernel's results bit for bit."""
    th, dth = window_sample(3000, 6)
    want = walker.noisy_count_steps_serial(th, dth, GAMMA, sigma, 50, seed=8, kernel="scalar")
    for got in (
        walker.noisy_count_steps_serial(th, dth, GAMMA, sigma, 50, seed=8),
        walker.noisy_count_steps(th, dth, GAMMA, sigma, 50, seed=8),
    ):
        for x, y in zip(got, want, strict=True):
            np.testing.assert_array_equal(x, y)
    assert len(np.unique(want[0])) > 5


def test_noise_shortens_walks_in_the_basin():
    """Points that walk 40 steps at sigma = 0 near the stable gait: with sigma = 0.001 (a tenth of
    the slope) some of them fall, and the end states of those that still walk are finite and on T(H)."""
    orb = walker.periodic_orbit(GAMMA)
    p = orb.points[0]
    rng = np.random.default_rng(0)
    th = p[0] + 1e-3 * rng.standard_normal(300)
    dth = p[1] + 1e-3 * rng.standard_normal(300)
    keep = walker.count_steps(th, dth, GAMMA, 40)[0] == 40
    assert keep.sum() > 200
    th, dth = th[keep], dth[keep]
    steps, a, b, fall = walker.noisy_count_steps(th, dth, GAMMA, 0.001, 40, seed=2)
    walking = steps == 40
    assert 0 < walking.sum() < th.size
    assert np.all(fall[walking] == walker.FALL_NONE) and np.all(fall[~walking] != walker.FALL_NONE)
    assert np.all(np.isfinite(a[walking]) & (a[walking] > 0.0))


def test_scalar_and_broadcast_shapes():
    """Scalars give Python scalars; broadcast shapes come back as in count_steps."""
    s = walker.noisy_count_steps(0.2, -0.2, GAMMA, 0.001, 5)
    assert isinstance(s[0], int) and isinstance(s[1], float) and isinstance(s[3], int)
    out = walker.noisy_count_steps(np.full((2, 1), 0.2), np.full(3, -0.2), GAMMA, 0.001, 5)
    assert all(x.shape == (2, 3) for x in out)
    assert out[0].dtype == np.int16 and out[3].dtype == np.int8
    assert walker.noisy_slopes(GAMMA, 0.001, 4, index=np.zeros((2, 3), dtype=int)).shape == (2, 3, 4)


@pytest.mark.parametrize(
    "kw",
    [
        {"sigma": -1e-3},
        {"sigma": math.nan},
        {"sigma": math.inf},
        {"sigma": 2.0},
        {"sigma": True},
        {"sigma": "0.1"},
        {"seed": -1},
        {"seed": 2**64},
        {"seed": 1.5},
        {"seed": True},
        {"gamma": 0.0},
        {"gamma": math.nan},
        {"n_max": 0},
        {"n_max": 2.0},
        {"index_offset": -1},
        {"index_offset": 0.5},
        {"start_index": np.array([-1, 0, 1])},
        {"start_index": np.array([0.0, 1.0, 2.0])},
        {"start_index": np.arange(4)},
        {"index_offset": 2, "start_index": np.arange(3)},
        {"theta1": np.array([0.2, math.nan, 0.2])},
        {"kernel": "gpu"},
    ],
)
def test_invalid_arguments_raise_one_line_value_errors(kw):
    """Invalid sigma (negative, non-finite, above 1, not a number), seed (negative, >= 2^64, not an
    integer), gamma, n_max, index_offset, start_index (negative, not integers, wrong shape, with an
    offset) or points raise a ValueError with a one-line message."""
    args = {
        "theta1": np.full(3, 0.2),
        "dtheta1": np.full(3, -0.2),
        "gamma": GAMMA,
        "sigma": 0.001,
        "n_max": 5,
    }
    args.update(kw)
    with pytest.raises(ValueError) as exc:
        walker.noisy_count_steps(**args)
    assert str(exc.value) and "\n" not in str(exc.value)


def test_kernels_release_the_gil():
    """The serial kernels run with the GIL released (nogil), so dask threads run them side by side."""
    from walker import lanes, stride_kernels

    assert stride_kernels.count_serial.targetoptions["nogil"]
    assert stride_kernels.count_parallel.targetoptions["nogil"]
    assert lanes.count_lanes.targetoptions["nogil"] and lanes.count_lanes_parallel.targetoptions["nogil"]


_anyfloat = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([0.0, -0.0, 1e-300, 0.011, 0.1, 1.0, 2.0])
)


@settings(max_examples=40, deadline=None)
@given(
    st.tuples(st.one_of(st.floats(-0.3, 1.2), _anyfloat), st.one_of(st.floats(-1.2, 0.5), _anyfloat)),
    st.one_of(st.floats(0.0, 0.1), _anyfloat),
    st.one_of(st.floats(0.0, 0.01), _anyfloat),
    st.one_of(st.integers(-3, 30), st.booleans(), st.floats(-2, 5)),
    st.one_of(st.integers(-2, 2**64 + 1), st.booleans(), st.floats(-1, 3)),
)
def test_fuzz_noisy_count_steps(pt, gamma, sigma, n_max, seed):
    """Any arguments give a one-line ValueError or a documented result: steps in [0, n_max], fall
    codes of FALL_CAUSES, FALL_INVALID without a step where theta1 <= 0, finite ends for walkers."""
    try:
        steps, a, b, fall = walker.noisy_count_steps(
            np.array([pt[0]]), np.array([pt[1]]), gamma, sigma, n_max, seed
        )
    except ValueError as exc:
        assert str(exc) and "\n" not in str(exc)
        return
    assert 0 <= steps[0] <= n_max and int(fall[0]) in walker.FALL_CAUSES
    if pt[0] <= 0:
        assert steps[0] == 0 and fall[0] == walker.FALL_INVALID
    if fall[0] == walker.FALL_NONE:
        assert steps[0] == n_max and np.isfinite(a[0]) and np.isfinite(b[0])
