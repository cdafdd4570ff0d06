"""What the CLI and ``pipeline.results`` tell the user keeps its word: the command named for a
missing store makes that store, an unknown stage is named with the closest one, an override no store
read is reported, and a grid chosen on the command line reaches every grid a figure task computes.
All without running a stage."""

from __future__ import annotations

import shlex

import pytest

from pipeline import results
from pipeline.config import compose_plain, load_grid
from pipeline.stages import STAGES
from pipeline.tasks import derived_configs, unused_overrides


@pytest.mark.parametrize(
    ("stage", "word"),
    [
        ("steps", "stages=[steps]"),
        ("contact", "stages=[contact]"),
        ("sweep", "task=crisis"),
        ("terrain", "task=terrain"),
        ("terrain_map", "task=terrain"),
    ],
)
def test_the_command_for_a_store_runs_the_task_that_makes_it(stage, word):
    cmd = results.command(stage, 0.016, ["grid=smoke"])
    args = shlex.split(cmd)
    assert args[:3] == ["python", "-m", "pipeline"]
    assert word in args and "grid=smoke" in args and "gamma=0.016" in args


def test_the_command_keeps_a_task_the_user_gave():
    args = shlex.split(results.command("terrain", None, ["task=terrain", "terrain=smoke"]))
    assert args.count("task=terrain") == 1


def test_an_unknown_stage_is_named_with_the_closest_one():
    with pytest.raises(ValueError, match=r"unknown stage 'step'.*steps"):
        results.open("step", 0.011, ["grid=smoke"])
    with pytest.raises(ValueError, match="unknown stage"):
        results.path("terrainmap", 0.011)


def test_an_override_no_store_reads_is_reported():
    ov = ["grid=smoke", "steps.n_max=60", "terrain.walkers=10"]
    cfg = compose_plain(ov)
    jobs = [("attractor", cfg), ("steps", cfg)]
    assert unused_overrides(cfg, ov, jobs) == ["terrain.walkers=10"]
    # a run key and a removed key are never "unused"
    assert unused_overrides(cfg, ["dask.num_workers=2", "~figures"], jobs) == []
    # a slope the task replaces by its own (the sweep's) is not read with the value given
    other = compose_plain(["grid=smoke"], gamma=0.019)
    assert unused_overrides(cfg, ["gamma=0.016"], [("steps", other)]) == ["gamma=0.016"]
    assert STAGES["steps"].reads[0] == "gamma"


def test_a_grid_chosen_on_the_command_line_reaches_every_grid_of_a_figure_task():
    small = load_grid("smoke")
    cfg = compose_plain(["task=paper", "grid=smoke", "+experiment=paper"])
    assert cfg["experiment"]["grid_override"] == "smoke"
    assert cfg["preimage"]["shape"] == small["shape"]
    shapes = {tuple(c["grid"]["shape"]) for c in derived_configs(cfg)}
    assert shapes == {tuple(small["shape"])}
    # task=basin computes the grid given, and no other
    basin = compose_plain(["grid=smoke"])
    assert basin["experiment"]["grid_override"] == ""
