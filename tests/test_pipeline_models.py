"""The walker model as part of the pipeline: the ``model`` config group, its checks (one line, exit
2, nothing written), the ``design`` section, store keys and attrs that hold the model, and
``results.open`` selecting by model."""

from __future__ import annotations

import json
import os

import pytest

from pipeline import results
from pipeline.config import ConfigError, compose_plain, model_of, validate
from pipeline.engine import stage_key
from pipeline.testing import run_cli
from tests.test_hostile_pipeline import _refused

SMOKE = ["grid=smoke", "steps.capture=false", "stages=[steps]"]


def test_the_default_model_is_the_papers():
    c = compose_plain(["grid=smoke"])
    assert c["model"] == {"name": "simplest", "hip_stiffness": None, "push_off": None, "push_off_gain": None}
    m = model_of(c)
    assert m.name == "simplest" and m.is_passive and m.label() == "simplest"


def test_model_controlled_composes_with_its_parameters_and_level_ground():
    c = compose_plain(["model=controlled", "model.hip_stiffness=0.5", "grid=smoke", "gamma=0"])
    assert c["model"] == {"name": "controlled", "hip_stiffness": 0.5, "push_off": 0.0, "push_off_gain": 0.0}
    assert c["gamma"] == 0.0
    m = model_of(c)
    assert m.params == {"hip_stiffness": 0.5, "push_off": 0.0, "push_off_gain": 0.0}
    assert m.label() == "controlled(k=0.5, P=0, kappa=0)"


@pytest.mark.parametrize(
    "overrides, needle",
    [
        (["gamma=0"], "gamma must be a finite slope in (0, 0.1) for model simplest"),
        (["model.hip_stiffness=0.5"], "model.hip_stiffness must be null: model simplest has no parameter"),
        (["model=controlled", "model.hip_stiffness=-1"], "model.hip_stiffness must be a number in [0, 10]"),
        (["model=controlled", "model.push_off=1"], "model.push_off must be a number in [0, 0.5]"),
        (["model=controlled", "model.push_off=nan"], "model.push_off"),
        (["model=controlled", "model.hip_stiffness=inf"], "model.hip_stiffness"),
        (["model=controlled", "model.foo=1"], "unknown key 'model.foo'"),
        (["model=controlled", "gamma=0.1"], "for model controlled"),
        (["design.hip_stiffness=[2,1]"], "design.hip_stiffness"),
        (["design.push_off=[0,1]"], "design.push_off"),
        (["design.push_off_gain=-1"], "design.push_off_gain"),
        (["design.objective=speed"], "design.objective must be basin_share | lifetime"),
        (["design.coarse=1"], "design.coarse"),
        (["design.refine=-1"], "design.refine"),
    ],
)
def test_bad_model_and_design_values_are_one_config_error(overrides, needle):
    with pytest.raises(ConfigError) as e:
        compose_plain(["grid=smoke", *overrides])
    msg = str(e.value)
    assert needle in msg and "\n" not in msg, msg


def test_design_defaults_and_pinned_or_ranged_axes():
    c = compose_plain(["design.push_off=[0,0.1]", "design.push_off_gain=2"])
    d = c["design"]
    assert d["hip_stiffness"] == [0.0, 2.0] and d["push_off"] == [0, 0.1] and d["push_off_gain"] == 2
    assert (d["objective"], d["coarse"], d["refine"]) == ("basin_share", 5, 8)
    validate(c, preflight=False)


@pytest.mark.parametrize(
    "args, needle",
    [
        (["model=controlled", "model.hip_stiffness=-0.5", "grid=smoke"], "model.hip_stiffness"),
        (["model=controlled", "model.bogus=1", "grid=smoke"], "model.bogus"),
        (["gamma=0", "grid=smoke"], "for model simplest"),
        (
            ["model=controlled", "model.hip_stiffness=0,-1", "grid=smoke", "--multirun"],
            "model.hip_stiffness",
        ),
    ],
)
def test_bad_model_on_the_command_line_exits_2_with_one_line_and_writes_nothing(tmp_path, args, needle):
    _refused(tmp_path, args, needle)


def test_feedback_without_a_gait_is_refused_before_anything_is_written(tmp_path):
    # level ground with no push-off: the passive walker has no gait there for the feedback to hold
    args = ["model=controlled", "model.push_off_gain=1", "gamma=0", "grid=smoke"]
    _refused(tmp_path, args, "push_off_gain")


def test_keys_hold_the_model_and_a_simplest_key_ignores_other_models_parameters():
    base = compose_plain(SMOKE)
    ctl = compose_plain([*SMOKE, "model=controlled", "model.hip_stiffness=0.5"])
    ctl0 = compose_plain([*SMOKE, "model=controlled"])
    keys = {stage_key("steps", c) for c in (base, ctl, ctl0)}
    assert len(keys) == 3
    # null parameters given explicitly are the same simplest model, the same store
    again = compose_plain([*SMOKE, "model.hip_stiffness=null"])
    assert stage_key("steps", again) == stage_key("steps", base)


def test_steps_of_the_controlled_model_carry_it_and_open_by_model(tmp_path):
    root = str(tmp_path / "out")
    over = [*SMOKE, f"output.root={root}"]
    args = [*over, "model=controlled", "model.hip_stiffness=0.5"]
    res = run_cli(args, tmp_path, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "model controlled(k=0.5, P=0, kappa=0)" in res.stdout
    assert "not used" not in res.stdout
    model = model_of(compose_plain(args))
    ds = results.open("steps", overrides=over, model=model)
    a = ds.attrs
    assert a["model"] == "controlled" and a["model_label"] == "controlled(k=0.5, P=0, kappa=0)"
    assert json.loads(a["model_params"]) == {"hip_stiffness": 0.5, "push_off": 0.0, "push_off_gain": 0.0}
    assert results.path("steps", overrides=over, model=model) != results.path("steps", overrides=over)
    assert os.path.isdir(results.path("steps", overrides=args))
    # the paper's store under the same overrides was never made: open refuses it, naming the command
    with pytest.raises(results.IncompleteStore):
        results.open("steps", overrides=over)
    with pytest.raises(results.IncompleteStore, match="model=controlled"):
        results.open("steps", overrides=over, model="controlled")
