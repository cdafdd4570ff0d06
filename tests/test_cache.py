"""Cache keys: what enters them and what does not."""

from __future__ import annotations

import copy

import pytest
from omegaconf import OmegaConf

from pipeline.config import Config
from pipeline.engine import stage_key
from pipeline.stages import STAGES
from pipeline.store import keys as cache


@pytest.fixture
def cfg():
    return OmegaConf.to_container(OmegaConf.structured(Config), resolve=True)


def _with(cfg, dotted, value):
    c = copy.deepcopy(cfg)
    node = c
    *parts, last = dotted.split(".")
    for p in parts:
        node = node[p]
    node[last] = value
    return c


def test_key_is_deterministic(cfg):
    assert stage_key("steps", cfg) == stage_key("steps", copy.deepcopy(cfg))
    assert len(stage_key("steps", cfg)) == 64


def test_n_max_changes_steps_not_manifolds(cfg):
    other = _with(cfg, "steps.n_max", 100)
    assert stage_key("steps", other) != stage_key("steps", cfg)
    for name in ("manifolds", "attractor", "preimage", "linearized"):
        assert stage_key(name, other) == stage_key(name, cfg), name


def test_dependent_stage_follows_its_inputs(cfg):
    other = _with(cfg, "steps.n_max", 100)
    assert stage_key("contact", other) != stage_key("contact", cfg)


@pytest.mark.parametrize(
    "dotted, value", [("figures.dpi", 72), ("output.root", "elsewhere"), ("dask.address", "tcp://x:1")]
)
def test_options_outside_data_change_no_key(cfg, dotted, value):
    other = _with(cfg, dotted, value)
    for name in STAGES:
        assert stage_key(name, other) == stage_key(name, cfg), name


def test_gamma_and_grid_enter_the_key(cfg):
    assert stage_key("steps", _with(cfg, "gamma", 0.016)) != stage_key("steps", cfg)
    assert stage_key("steps", _with(cfg, "grid.shape", [256, 256])) != stage_key("steps", cfg)
    assert stage_key("steps", _with(cfg, "integrator.t_max", 30.0)) != stage_key("steps", cfg)


def test_code_version_depends_on_the_modules_named():
    # (tests/test_code_version.py edits every module of every stage; here only the basic contract)
    assert cache.code_version("pipeline.stages.steps") == cache.code_version("pipeline.stages.steps")
    assert cache.code_version("pipeline.stages.steps") != cache.code_version("pipeline.stages.attractor")
    assert len(cache.code_version("pipeline.stages.steps")) == 16


def test_artifact_key_depends_on_every_part():
    base = cache.artifact_key("s", {"a": 1}, {"x": "k"}, "c")
    assert cache.artifact_key("t", {"a": 1}, {"x": "k"}, "c") != base
    assert cache.artifact_key("s", {"a": 2}, {"x": "k"}, "c") != base
    assert cache.artifact_key("s", {"a": 1}, {"x": "j"}, "c") != base
    assert cache.artifact_key("s", {"a": 1}, {"x": "k"}, "d") != base


def test_select_takes_dotted_keys(cfg):
    sub = cache.select(cfg, ("gamma", "steps.n_max"))
    assert sub == {"gamma": cfg["gamma"], "steps": {"n_max": cfg["steps"]["n_max"]}}


def test_other_frames_window_changes_no_key(cfg):
    assert stage_key("steps", _with(cfg, "grid.theta1", [0.2, 0.9])) == stage_key("steps", cfg)
    section = _with(cfg, "grid.frame", "section")
    assert stage_key("steps", _with(section, "grid.u", [-0.1, 0.1])) == stage_key("steps", section)
    assert stage_key("steps", section) != stage_key("steps", cfg)


def test_steps_code_version_covers_the_refinement_module():
    from pipeline.stages import STAGES
    from pipeline.store.code import closure

    # refinement computes the refined grids and the store's layout is the template's: both enter
    modules = closure(STAGES["steps"].module)
    assert "walker.refine" in modules and "pipeline.stages.steps_template" in modules
