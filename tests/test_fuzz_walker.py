"""Fuzzing walker's public functions: NaN, inf, out-of-domain and wrong-kind arguments give either
``ValueError`` (with a message) or a documented result -- never another exception type or a crash.

Documented results checked here: a point with ``theta1 <= 0`` is not on T(H) and falls with
``FALL_INVALID`` (no step); fall codes are keys of ``walker.FALL_CAUSES``; step counts lie in
``[0, n_max]``; where the walker keeps walking the end state is finite.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import walker
from walker import linearized as wl
from walker import metrics as wm

FAST = settings(max_examples=40, deadline=None)

anyfloat = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e-300, -1e-300, 0.1, 0.011, 0.0999999, 1e300, math.pi]),
)
gammas = st.one_of(anyfloat, st.floats(0.0, 0.1), st.sampled_from([0.011, 0.016, 0.019]))
window = st.tuples(st.floats(-0.3, 1.2), st.floats(-1.2, 0.5))  # around T(H) and beyond
points = st.one_of(window, st.tuples(anyfloat, anyfloat))
ints = st.one_of(st.integers(-3, 40), st.sampled_from([0, 1, 32767, 32768]), st.booleans(), st.floats(-2, 5))


def _valid_gamma(g):
    return isinstance(g, float) and math.isfinite(g) and 0.0 < g < 0.1


def _check_fall_codes(fall):
    assert set(np.unique(np.asarray(fall)).tolist()) <= set(walker.FALL_CAUSES), fall


@FAST
@given(points, gammas)
def test_stride(pt, gamma):
    th, dth = pt
    try:
        a, b, t, fall = walker.stride(th, dth, gamma, t_max=20.0)
    except ValueError as exc:
        assert str(exc)
        assert not (_valid_gamma(gamma) and math.isfinite(th) and math.isfinite(dth)), exc
        return
    _check_fall_codes(fall)
    if th <= 0:
        assert fall == walker.FALL_INVALID
    if fall == walker.FALL_NONE:
        assert math.isfinite(a) and math.isfinite(b) and t > 0


@FAST
@given(st.lists(points, min_size=0, max_size=6), gammas, ints)
def test_count_steps_serial(pts, gamma, n_max):
    th = np.array([p[0] for p in pts], dtype=float)
    dth = np.array([p[1] for p in pts], dtype=float)
    try:
        steps, th_end, dth_end, fall = walker.count_steps_serial(th, dth, gamma, n_max, t_max=20.0)
    except ValueError as exc:
        assert str(exc)
        return
    assert steps.shape == th.shape and fall.shape == th.shape
    _check_fall_codes(fall)
    assert np.all((steps >= 0) & (steps <= int(n_max)))
    assert np.all(fall[th <= 0] == walker.FALL_INVALID) and np.all(steps[th <= 0] == 0)
    walking = fall == walker.FALL_NONE
    assert np.all(np.isfinite(th_end[walking])) and np.all(steps[walking] == int(n_max))


@FAST
@given(points, gammas)
def test_heelstrike(pt, gamma):
    try:
        out = walker.heelstrike(pt[0], pt[1], gamma, t_max=20.0)
    except ValueError as exc:
        assert str(exc)
        return
    _check_fall_codes(out[-1])


@FAST
@given(window, gammas, st.integers(-2, 6))
def test_orbit(pt, gamma, n):
    try:
        pts, times, fall = walker.orbit(pt[0], pt[1], gamma, n, t_max=20.0)
    except ValueError as exc:
        assert str(exc)
        return
    _check_fall_codes(fall)
    assert pts.shape[0] == times.shape[0] + 1 <= n + 1


def _valid_settings(order, tol, h_max, t_max, dt_scan):
    """The documented domain of IntegratorSettings, written out here: an integer order in 2..40 and
    positive finite numbers for the rest."""
    return (
        isinstance(order, int)
        and not isinstance(order, bool)
        and 2 <= order <= 40
        and all(isinstance(x, float) and math.isfinite(x) and x > 0 for x in (tol, h_max, t_max, dt_scan))
    )


def _settings_verdict(order, tol, h_max, t_max, dt_scan):
    try:
        s = walker.IntegratorSettings(order=order, tol=tol, h_max=h_max, t_max=t_max, dt_scan=dt_scan)
    except ValueError as exc:
        assert str(exc) and "\n" not in str(exc)
        return False
    assert s.args() == (order, tol, h_max, t_max, dt_scan)
    return True


@FAST
@given(st.integers(-1, 45), anyfloat, anyfloat, anyfloat, anyfloat)
def test_integrator_settings(order, tol, h_max, t_max, dt_scan):
    args = (order, tol, h_max, t_max, dt_scan)
    assert _settings_verdict(*args) == _valid_settings(*args), args


@pytest.mark.parametrize("order", [1, 2, 40, 41])
@pytest.mark.parametrize("field", range(4))
@pytest.mark.parametrize("value", [0.0, -0.0, -1e-300, 1e-300, 1e300, math.inf, math.nan])
def test_integrator_settings_edges(order, field, value):
    """The edges of the domain, each argument in turn (a fuzz run may miss a boundary)."""
    args = [order, 1e-12, 0.5, 20.0, 0.05]
    args[1 + field] = value
    assert _settings_verdict(*args) == _valid_settings(*args), args


# Not ``ints``: its int16 edge values are for step counts, and a period of 32767 is valid but makes
# every Newton iteration 32767 strides and more (minutes: one random seed in three took 130 s).
periods = st.one_of(st.integers(-3, 40), st.booleans(), st.floats(-2, 5))


@settings(max_examples=12, deadline=None)
@given(gammas, periods)
def test_periodic_orbit(gamma, period):
    try:
        orb = walker.periodic_orbit(gamma, period)
    except ValueError as exc:
        assert str(exc)
        return
    assert _valid_gamma(gamma) and orb.period == period and np.all(np.isfinite(orb.points))


@settings(max_examples=25, deadline=None)
@given(gammas, ints, ints, st.one_of(st.none(), points))
def test_attractor(gamma, n_transient, n_samples, start):
    if isinstance(n_transient, int) and n_transient > 50 or isinstance(n_samples, int) and n_samples > 50:
        return  # validation is what is fuzzed, not long runs
    try:
        a = walker.attractor(gamma, n_transient, n_samples, start=start)
    except ValueError as exc:
        assert str(exc)
        return
    assert _valid_gamma(gamma) and a.points.ndim == 2 and isinstance(a.fell, bool)


@FAST
@given(st.lists(points, max_size=4), gammas, st.integers(-2, 3))
def test_iterate_map(pts, gamma, n):
    try:
        end, times, fell = walker.iterate_map(np.array(pts, dtype=float).reshape(-1, 2), gamma, n)
    except ValueError as exc:
        assert str(exc)
        return
    assert end.shape == (len(pts), 2) and fell.shape == (len(pts),)
    assert np.all(np.isfinite(end[~fell]))


@FAST
@given(points, gammas, st.one_of(st.integers(-1, 2), st.floats(0, 2)), anyfloat)
def test_map_jacobian(z, gamma, period, h):
    try:
        jac = walker.map_jacobian(np.array(z), gamma, period, h=h)
    except ValueError as exc:
        assert str(exc)
        return
    assert jac.shape == (2, 2)


@FAST
@given(st.lists(points, max_size=8), st.integers(-2, 5), anyfloat, ints)
def test_perturbed_starts_and_detect_period(pts, max_period, noise, n):
    z = np.array(pts, dtype=float).reshape(-1, 2)
    try:
        p = walker.detect_period(z, max_period)
        assert isinstance(p, (int, np.integer)) and p >= 0
    except ValueError as exc:
        assert str(exc)
    try:
        out = walker.perturbed_starts(z, n, noise, seed=0)
    except ValueError as exc:
        assert str(exc)
        return
    assert out.shape == (int(n), 2) and np.all(np.isfinite(out))


@FAST
@given(anyfloat, anyfloat, anyfloat)
def test_bisect_crisis(lo, hi, tol):
    try:
        a, b = walker.bisect_crisis(lambda g: g < 0.5, lo, hi, tol)
    except ValueError as exc:
        assert str(exc)
        return
    assert a < 0.5 <= b and (b - a <= tol or np.nextafter(a, b) == b)


@FAST
@given(st.lists(anyfloat, max_size=4), ints, anyfloat)
def test_escape_times_and_fit(starts, n_max, gamma_c):
    try:
        c = walker.escape_times(walker.logistic_step(4.1), np.array(starts, dtype=float), n_max)
        assert np.all((c >= 0) & (c <= int(n_max)))
    except ValueError as exc:
        assert str(exc)
    try:
        walker.fit_lifetime_exponent(
            [0.02, 0.021, 0.03], np.abs(np.array(starts[:3] + [1.0] * 3)[:3]), gamma_c
        )
    except ValueError as exc:
        assert str(exc)


@FAST
@given(st.lists(points, max_size=3), gammas, st.integers(-1, 5))
def test_transient_lifetimes(pts, gamma, n_max):
    try:
        life = walker.transient_lifetimes(gamma, np.array(pts, dtype=float).reshape(-1, 2), n_max)
    except ValueError as exc:
        assert str(exc)
        return
    assert np.all((life >= 0) & (life <= n_max))


@settings(max_examples=30, deadline=None)
@given(
    anyfloat, anyfloat, gammas, st.one_of(anyfloat, st.floats(0, 40)), st.one_of(anyfloat, st.floats(0, 1))
)
def test_linearized_solve(c1, c2, gamma, delta_max, scan):
    try:
        sol = wl.solve(c1, c2, gamma, delta_max=delta_max, scan=scan)
    except ValueError as exc:
        assert str(exc)
        return
    assert _valid_gamma(gamma)
    assert math.isnan(sol.delta) or sol.delta > 0


@FAST
@given(gammas, ints)
def test_linearized_segment(gamma, n):
    try:
        out = wl.along_segment(gamma, n)
    except ValueError as exc:
        assert str(exc)
        return
    assert gamma == wl.PQ_GAMMA and out["C1"].shape == (int(n),)


labels = st.integers(2, 12).flatmap(
    lambda k: st.lists(st.integers(0, 2), min_size=k * k, max_size=k * k).map(
        lambda v: np.array(v).reshape(int(math.isqrt(len(v))), -1)
    )
)


@settings(max_examples=20, deadline=None)
@given(labels, anyfloat, ints, gammas, st.sampled_from(["section", "rotated", "polar"]))
def test_metrics(lab, dx, n_bins, gamma, frame):
    n = lab.shape[0]
    x = np.linspace(0.1, 0.9, n)
    y = np.linspace(-0.9, -0.1, n)
    for call in (
        lambda: wm.area(lab > 0, x, y, frame),
        lambda: wm.uncertainty_exponent(lab, dx),
        lambda: wm.width_profile(lab > 0, x, y, frame, gamma, n_bins),
        lambda: wm.basin_entropy(lab, n_bins),
        lambda: wm.step_classes(lab, lab > 1, n_bins),
        lambda: wm.distance_to_complement(np.array([dx]), np.array([-0.5]), lab > 0, x, y),
    ):
        try:
            call()
        except ValueError as exc:
            assert str(exc)


@pytest.mark.parametrize(
    "call",
    [
        lambda: walker.bisect_crisis(lambda g: g < 0.5, 0.0, 1.0, 0.0),  # was an endless loop
        lambda: walker.follow_attractor([0.011], 10, 0),  # was IndexError
        lambda: walker.continue_orbits([]),  # was IndexError
        lambda: walker.continue_orbits([0.011, float("nan")]),  # was NaN rows, silently
        lambda: walker.perturbed_starts(np.zeros((0, 2)), 2, 1e-3),  # was IndexError
        lambda: walker.period_doubling(0.02, 0.01),  # was a result on a reversed bracket
        lambda: walker.periodic_orbit(0.011, 1.5),  # was silently period 1
        lambda: walker.map_jacobian(np.array([0.2, -0.2]), 0.011, h=0.0),  # was NaN + warnings
        lambda: wl.solve(0.01, 0.1, 0.011, scan=0.0),  # was ZeroDivisionError
        lambda: wl.along_segment(float("nan")),  # was accepted
        lambda: wm.uncertainty_exponent(np.eye(16, dtype=int), 0.0),  # was LAPACK noise
    ],
)
def test_former_bugs_are_value_errors(call):
    with pytest.raises(ValueError):
        call()


def test_bisect_crisis_with_tol_below_float_spacing_terminates():
    lo, hi = walker.bisect_crisis(lambda g: g < 0.5, 0.0, 1.0, 1e-300)  # was an endless loop
    assert lo < 0.5 <= hi and np.nextafter(lo, hi) == hi
