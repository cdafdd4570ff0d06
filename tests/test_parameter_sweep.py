"""walker.parameter_sweep: the crisis sweep along a model parameter, checked where the slope sweep
has the answer (a flip along gamma), on the controlled walker's hip stiffness, and its input checks."""

from __future__ import annotations

import numpy as np
import pytest

import walker
from walker.models import controlled, simplest
from walker.parameter_sweep import model_at


def test_model_at_sets_the_slope_or_a_parameter_and_checks_it():
    assert model_at(None, "gamma", 0.012, 0.5) == (0.012, simplest())
    g, m = model_at(controlled(push_off=0.01), "hip_stiffness", 0.5, 0.011)
    assert g == 0.011 and m.params == {"hip_stiffness": 0.5, "push_off": 0.01, "push_off_gain": 0.0}
    for bad in [("hip_stiffness", 1.0, None), ("push_off", -1.0, controlled()), ("gamma", 0.0, None)]:
        with pytest.raises(ValueError) as e:
            model_at(bad[2], bad[0], bad[1], 0.011)
        assert "\n" not in str(e.value)


def test_a_flip_along_gamma_is_the_slope_sweeps_period_doubling():
    """Along gamma (the paper model) the sweep's 1 -> 2 flip is walker.period_doubling's, to 1e-8."""
    r = walker.parameter_sweep(
        "gamma", np.linspace(0.0148, 0.0158, 6), gamma=0.0148, n_transient=3000, n_samples=64
    )
    flips = [f for f in r.flips if f.period == 1]
    assert len(flips) == 1 and flips[0].stable_side == "below"
    ref = walker.period_doubling(0.0148, 0.0158)
    assert abs(flips[0].value - ref.gamma) < 1e-8


def test_a_hip_spring_turns_chaos_into_a_stable_gait_at_gamma_0019():
    """At gamma = 0.019 the passive walker's attractor is chaotic; along k the attractor ends as the
    period-1 gait after a reverse cascade 4 -> 2 -> 1 (each flip's lower period stable above it)."""
    ks = np.linspace(0.02, 0.1, 17)
    r = walker.parameter_sweep(
        "hip_stiffness", ks, gamma=0.019, model=controlled(), n_transient=2000, n_samples=64
    )
    assert r.period[-1] == 1 and r.period[0] in (0, 4, 8)
    halving = [f for f in r.flips if f.period == 1]
    assert len(halving) == 1 and halving[0].stable_side == "above" and 0.06 < halving[0].value < 0.09
    orb = halving[0].orbit
    assert abs(walker.doubling.flip_function(orb)) < 1e-6
