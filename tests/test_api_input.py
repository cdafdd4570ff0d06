"""Bad input to walker's Python API (issue 33): each case is refused with a one-line ``ValueError``
that names the argument, or gets a right answer -- never a wrong answer without a word, another
exception type, or a call that cannot be interrupted."""

from __future__ import annotations

import importlib
import re

import numpy as np
import pytest

import walker
from walker import metrics as wm
from walker.bifurcation import follow_attractor, transient_lifetimes
from walker.capture_plan import plan_capture
from walker.capture_regions import orbit_regions
from walker.doubling import period_doubling
from walker.orbits import continue_orbits, iterate_map, map_jacobian, periodic_orbit, short_period_orbit

wstride = importlib.import_module("walker.stride")  # the module (walker.stride is the function)
GAMMA = 0.011
Z = np.array([0.2, -0.2])


def refused(call, name):
    """``call()`` raises a one-line ValueError whose message names ``name``; returns the message."""
    with pytest.raises(ValueError, match=re.escape(name)) as exc:
        call()
    msg = str(exc.value)
    assert msg and "\n" not in msg, msg
    return msg


def test_periodic_orbit_refuses_a_residual_bound_that_admits_no_fixed_point():
    # tol=1e3 returned (0.12221, -0.12221), no fixed point, with multipliers 1.746 and 0.623
    msg = refused(lambda: periodic_orbit(GAMMA, tol=1e3), "tol")
    assert "1e-08" in msg
    for call in (
        lambda: periodic_orbit(GAMMA, tol=0.0),
        lambda: periodic_orbit(GAMMA, tol="small"),
        lambda: short_period_orbit(GAMMA, tol=1.0),
        lambda: continue_orbits([GAMMA], tol=1e-3),
        lambda: period_doubling(0.0145, 0.0155, tol=1.0),
    ):
        refused(call, "tol")


@pytest.mark.parametrize("period", [2, 1000])
def test_periodic_orbit_refuses_a_smaller_minimal_period(period):
    # the period-1 gait at gamma = 0.011 was returned repeated, labelled period 2 (and 1000)
    msg = refused(lambda: periodic_orbit(GAMMA, period=period), f"period={period}")
    assert "minimal period 1" in msg


def test_period_two_from_a_period_one_guess_is_refused():
    z = periodic_orbit(GAMMA).points[0]
    refused(lambda: periodic_orbit(GAMMA, 2, guess=z), "period=2")
    # continuation marks such slopes as not converged instead of returning the period-1 gait
    br = continue_orbits([GAMMA], period=2, start=z)
    assert not br.converged.any() and np.all(np.isnan(br.points))


def test_orbit_bounds_n():
    refused(lambda: walker.orbit(0.2, -0.2, GAMMA, wstride.ORBIT_N_MAX + 1), "n must be an integer in")
    refused(lambda: walker.orbit(0.2, -0.2, GAMMA, 2.5), "n must")
    refused(lambda: walker.orbit(0.2, -0.2, GAMMA, True), "n must")


def test_orbit_returns_to_python_between_chunks(monkeypatch):
    """A long orbit is run in chunks of kernel calls (between them Ctrl-C is seen), and the chunks
    join seamlessly: the same points as one kernel call, bit for bit."""
    whole = walker.orbit(0.2, -0.2, GAMMA, 50)
    calls = []
    kernel = wstride.orbit_kernel

    def spy(*args):
        calls.append(args[3])
        return kernel(*args)

    monkeypatch.setattr(wstride, "orbit_kernel", spy)
    monkeypatch.setattr(wstride, "_ORBIT_CHUNK", 7)
    pts, times, fall = walker.orbit(0.2, -0.2, GAMMA, 50)
    assert calls == [7] * 7 + [1]
    np.testing.assert_array_equal(pts, whole[0])
    np.testing.assert_array_equal(times, whole[1])
    assert fall == whole[2] == 0
    # a fall inside a chunk stops there, as in one call
    calls.clear()
    whole = walker.orbit(0.6, -0.1, GAMMA, 50)
    monkeypatch.setattr(wstride, "_ORBIT_CHUNK", 2)
    part = walker.orbit(0.6, -0.1, GAMMA, 50)
    assert whole[2] != 0 and part[2] == whole[2]
    np.testing.assert_array_equal(part[0], whole[0])
    np.testing.assert_array_equal(part[1], whole[1])


@pytest.mark.parametrize(
    "call",
    [
        lambda s: walker.count_steps(0.2, -0.2, GAMMA, 10, settings=s),
        lambda s: walker.count_steps_serial(0.2, -0.2, GAMMA, 10, settings=s),
        lambda s: walker.stride(0.2, -0.2, GAMMA, settings=s),
        lambda s: walker.heelstrike(0.2, -0.2, GAMMA, settings=s),
        lambda s: walker.orbit(0.2, -0.2, GAMMA, 3, settings=s),
        lambda s: iterate_map(Z, GAMMA, 1, settings=s),
        lambda s: map_jacobian(Z, GAMMA, settings=s),
        lambda s: periodic_orbit(GAMMA, settings=s),
        lambda s: walker.attractor(GAMMA, 10, 10, settings=s),
        lambda s: transient_lifetimes(GAMMA, Z, 10, settings=s),
        # follow_attractor caught attractor's ValueError and recorded every slope as fallen
        lambda s: follow_attractor([GAMMA], 10, 10, settings=s),
        lambda s: orbit_regions(GAMMA, Z, 1, settings=s),
    ],
)
def test_settings_must_be_integrator_settings(call):
    # settings="x" was an AttributeError
    refused(lambda: call("x"), "settings")
    refused(lambda: call({"tol": 1e-14}), "settings")


def test_t_max_is_checked_by_name():
    refused(lambda: walker.stride(0.2, -0.2, GAMMA, t_max="long"), "t_max")
    refused(lambda: walker.count_steps(0.2, -0.2, GAMMA, 5, t_max=-1.0), "t_max")


@pytest.mark.parametrize("bad", [np.zeros((0, 2)), np.zeros(5), np.zeros((3, 3)), [np.nan, -0.2], "point"])
def test_guess_must_be_a_point(bad):
    # guess=np.zeros((0, 2)) was an IndexError, np.zeros(5) a numpy reshape message
    refused(lambda: periodic_orbit(GAMMA, guess=bad), "guess")
    refused(lambda: short_period_orbit(GAMMA, guess=bad), "guess")


@pytest.mark.parametrize("bad", [np.zeros((0, 2)), np.zeros(5), [np.inf, -0.2]])
def test_start_and_z_must_be_points(bad):
    refused(lambda: continue_orbits([GAMMA], start=bad), "start")
    refused(lambda: period_doubling(0.0145, 0.0155, start=bad), "start")
    refused(lambda: walker.attractor(GAMMA, 10, 10, start=bad), "start")
    refused(lambda: follow_attractor([GAMMA], 10, 10, start=bad), "start")
    refused(lambda: map_jacobian(bad, GAMMA), "z")


def test_arrays_of_points_are_checked_by_name():
    refused(lambda: iterate_map(np.zeros(5), GAMMA, 1), "points")
    refused(lambda: walker.perturbed_starts(np.zeros(5), 2, 1e-6), "points")
    refused(lambda: transient_lifetimes(GAMMA, np.zeros(3), 5), "starts")
    refused(lambda: walker.escape_paths(GAMMA, np.zeros((2, 3)), 5), "starts")
    refused(lambda: walker.lyapunov_exponent(np.zeros(5), GAMMA), "points")
    refused(lambda: walker.detect_period(np.zeros(5)), "points")
    refused(lambda: orbit_regions(GAMMA, np.zeros(5), 1), "points")


@pytest.mark.parametrize(
    "capture, name",
    [
        ((np.zeros(3), 1e-3), "capture points"),
        ((np.zeros((2, 3)), 1e-3), "capture points"),
        (([[0.2, np.nan]], 1e-3), "capture points"),
        ((Z, "big"), "capture radius"),
        ((Z, -1.0), "capture radius"),
    ],
)
def test_capture_must_be_points_and_a_radius(capture, name):
    # capture=(np.zeros(3), r) was a numpy reshape message
    refused(lambda: walker.count_steps(0.2, -0.2, GAMMA, 10, capture=capture), name)
    refused(lambda: walker.capture_index(*capture), name)


def test_capture_radius_and_plan_check_their_arrays():
    refused(lambda: walker.capture_radius(np.zeros(3)), "jacobian")
    refused(lambda: walker.capture_radius(np.eye(2), scale=0.0), "scale")
    plan = dict(period=1, stable=True, orbit_points=[Z], orbit_jacobian=np.eye(2) * 0.5)
    refused(lambda: plan_capture(GAMMA, 10, **{**plan, "orbit_points": np.zeros(5)}), "orbit_points")
    refused(lambda: plan_capture(GAMMA, 10, **{**plan, "orbit_jacobian": np.zeros(3)}), "orbit_jacobian")
    refused(lambda: plan_capture(GAMMA, 10, **{**plan, "period": 2}), "orbit_points")
    refused(lambda: plan_capture(GAMMA, 0, **plan), "n_max")


def test_fit_uncertainty_needs_one_fraction_per_shift():
    # mismatched lengths were an IndexError
    refused(lambda: wm.fit_uncertainty([1, 2, 4], 0.1, [0.1, 0.2]), "f must hold one fraction per shift")
    refused(lambda: wm.fit_uncertainty([1.5, 2, 4], 0.1, [0.1, 0.2, 0.3]), "ks")
    refused(lambda: wm.fit_uncertainty([4, 2, 1], 0.1, [0.1, 0.2, 0.3]), "ks")
    refused(lambda: wm.fit_uncertainty([1, 2, 4], 0.1, [0.1, np.nan, 0.3]), "f must be fractions")
    refused(lambda: wm.fit_uncertainty([1, 2, 4], 0.1, [0.1, 0.2, 0.3], fit_range=(2,)), "fit_range")
    refused(lambda: wm.uncertainty_exponent(np.eye(40, dtype=int), 0.1, ks=[0.5, 2]), "ks")


def _grid(n=8):
    x = np.linspace(0.1, 0.2, n)
    return x, np.linspace(-0.3, -0.2, n)


def test_area_takes_boolean_masks_only():
    # a float mask counted NaN as inside
    x, y = _grid(2)
    mask = np.array([[np.nan, 1.0], [0.0, 0.0]])
    refused(lambda: wm.area(mask, x, y), "mask must be a boolean array")
    refused(lambda: wm.area(np.eye(2, dtype=int), x, y), "mask must be a boolean array")
    ok = mask == 1.0
    assert wm.area(ok, x, y) == pytest.approx(0.1 * 0.1)
    refused(lambda: wm.area_with_error(ok, x, y, mask, x, y), "mask_coarse")
    refused(lambda: wm.width_profile(mask, x, y, "section", GAMMA, 2), "mask")
    refused(lambda: wm.distance_to_complement(0.15, -0.25, mask, x, y), "mask")


def test_labels_are_integers_or_bools():
    lab = np.eye(8)
    lab[0, 0] = np.nan
    refused(lambda: wm.uncertainty_fraction(lab, [1]), "labels")
    refused(lambda: wm.basin_entropy(lab, 2), "labels")
    refused(lambda: wm.basin_entropy(np.eye(8, dtype=int), 2.5), "box")
    refused(lambda: wm.step_classes(np.eye(8), np.eye(8, dtype=bool), 2), "steps")
    refused(lambda: wm.step_classes(np.eye(8, dtype=int), np.eye(8), 2), "in_basin")


def _metrics(steps, in_basin, **kw):
    x, y = _grid(steps.shape[0])
    args = dict(n_preimages=2, n_classes=2, entropy_box=2, n_bins=2)
    return wm.grid_metrics(steps, in_basin, x, y, "section", GAMMA, **{**args, **kw})


def test_grid_metrics_refuses_negative_counts_and_preimages_beyond_n_max():
    steps = np.full((8, 8), 5, dtype=np.int16)
    steps[:4] = 1
    in_b = steps >= 5
    _metrics(steps, in_b, n_preimages=4)  # S^-4(D) is steps >= 5 = n_max: the last one there is
    bad = steps.copy()
    bad[0, 0] = -3
    refused(lambda: _metrics(bad, in_b), "steps must be step counts >= 0")
    # n_max inferred from B (its points walked n_max = 5 steps), or given
    refused(lambda: _metrics(steps, in_b, n_preimages=5), "n_preimages must be an integer in [0, 4]")
    refused(lambda: _metrics(steps, in_b, n_preimages=7, n_max=7), "n_preimages must be an integer in [0, 6]")
    refused(lambda: _metrics(steps, in_b, n_max=4), "steps must be at most n_max")
    refused(lambda: _metrics(steps, in_b, n_classes=6), "n_classes")
    refused(lambda: _metrics(steps, in_b.astype(float)), "in_basin")
    refused(lambda: _metrics(steps.astype(float), in_b), "steps")
    refused(lambda: _metrics(steps, in_b, entropy_box=2.5), "entropy_box")


def test_map_jacobian_method_and_step():
    refused(lambda: map_jacobian(Z, GAMMA, method="exact"), "method")
    refused(lambda: map_jacobian(Z, GAMMA, method="differences", h=-1e-5), "h")
