"""The analyses of walker (orbits, attractor, step counts) take ``model=`` and pass it down: a
non-passive model's gait is found, its multipliers are those of its own map, and a model with every
parameter zero is the paper's bit for bit."""

import numpy as np
import pytest

import walker
from walker.attractor import attractor
from walker.models import controlled, simplest
from walker.orbits import map_jacobian, periodic_orbit, short_period_orbit

CASES = [
    pytest.param(controlled(hip_stiffness=0.5), 0.011, id="hip_spring"),
    pytest.param(controlled(push_off=0.08), 0.0, id="push_off_level"),
]


@pytest.mark.parametrize("model, gamma", CASES)
def test_periodic_orbit_of_a_model_is_its_own_fixed_point(model, gamma):
    orb = periodic_orbit(gamma, 1, model=model)
    assert orb.model is model
    assert orb.residual <= 1e-12
    end, _, fell = walker.iterate_map(orb.points, gamma, 1, model=model)
    assert not fell[0] and np.max(np.abs(end[0] - orb.points[0])) <= 1e-12
    # not the paper's gait: the model changes the map
    if gamma > 0:
        assert np.max(np.abs(orb.points - periodic_orbit(gamma, 1).points)) > 1e-3
    ev = np.linalg.eigvals(map_jacobian(orb.points[0], gamma, model=model, method="differences"))
    ev = ev[np.argsort(-np.abs(ev), kind="stable")]
    assert np.allclose(np.sort_complex(orb.multipliers), np.sort_complex(ev), rtol=0, atol=1e-6)
    att = attractor(gamma, 400, 200, 0, model=model)
    assert not att.fell and att.period == 1 and att.model is model
    assert np.max(np.abs(att.orbit.points - orb.points)) <= 1e-9


def test_all_zero_controlled_model_is_the_paper_bit_for_bit():
    a = periodic_orbit(0.011, 1)
    b = periodic_orbit(0.011, 1, model=controlled())
    assert np.array_equal(a.points, b.points)
    assert np.array_equal(a.multipliers, b.multipliers)
    assert np.array_equal(a.jacobian, b.jacobian)
    assert a.model is None
    th, dth = np.meshgrid(np.linspace(0.15, 0.3, 7), np.linspace(-0.3, -0.1, 6))
    s0 = walker.count_steps(th, dth, 0.011, 60)
    s1 = walker.count_steps(th, dth, 0.011, 60, model=controlled())
    for x, y in zip(s0, s1, strict=True):
        assert np.array_equal(x, y, equal_nan=True)


def test_the_model_sets_the_slope_range():
    with pytest.raises(ValueError, match="simplest"):
        simplest().check_gamma(0.0)
    assert controlled().check_gamma(0.0) == 0.0
    with pytest.raises(ValueError, match="gamma"):
        walker.iterate_map(np.array([[0.2, -0.2]]), 0.0, 1)
    with pytest.raises(ValueError, match="gamma"):
        periodic_orbit(0.0, 1)


def test_short_period_orbit_of_a_model_needs_a_guess():
    with pytest.raises(ValueError, match="needs a guess"):
        short_period_orbit(0.011, model=controlled(hip_stiffness=0.5))


def test_continue_orbits_of_a_model_from_level_ground():
    model = controlled(push_off=0.08)
    start = periodic_orbit(0.0, 1, model=model)
    branch = walker.continue_orbits([0.0, 0.001], start=start, model=model)
    assert branch.converged.all() and branch.model is model
    assert np.array_equal(branch.points[0], start.points)
