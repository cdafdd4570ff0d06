"""Behaviour kept through the redesign: the smoke grid at two slopes and a refined 128^2 grid give,
array for array and bit for bit, the stores that main computed before it (tests/data/main_reference.json,
recorded by main 51e6651 with the commands stored there) -- but for what a later issue redefined on
purpose (RENAMED, REDEFINED below)."""

from __future__ import annotations

import glob
import json
import os

import pytest

from pipeline.testing import array_digests, run_cli

REFERENCE = json.load(open(os.path.join(os.path.dirname(__file__), "data", "main_reference.json")))
# What later issues redefined on purpose (the structure redesign changed nothing): the contact store's
# closest approach is measured since the figures-and-report issue -- main's grid distance is now
# min_distance_grid, and contact_* and boundary_* the sample and the point outside B the measurement
# found. Arrays that stores
# gained since are not compared (they did not exist on main).
RENAMED = {"contact": {"min_distance": "min_distance_grid"}}
REDEFINED = {"contact": {"boundary_theta1", "boundary_dtheta1", "contact_theta1", "contact_dtheta1"}}

RUNS = {
    "smoke": ["grid=smoke", "gamma=0.011,0.016", "--multirun"],
    "refined128": [
        "grid=smoke",
        "grid.shape=[128,128]",
        "grid.chunk=[64,64]",
        "grid.refine=8",
        "stages=[steps]",
    ],
}


@pytest.mark.parametrize("run", sorted(RUNS))
def test_stores_equal_those_main_computed(run, tmp_path):
    root = tmp_path / "out"
    res = run_cli(
        [*RUNS[run], f"output.root={root}", f"hydra.run.dir={tmp_path}/h", f"hydra.sweep.dir={tmp_path}/m"],
        tmp_path,
    )
    assert res.returncode == 0, res.stderr
    got = {}
    for path in glob.glob(str(root / "store" / "*" / "*.zarr")):
        stage, name = path.split(os.sep)[-2:]
        got[f"{stage}/{name.split('-')[0]}"] = array_digests(path)
    want = REFERENCE["digests"][run]
    assert sorted(got) == sorted(want)
    for store, arrays in want.items():
        stage = store.split("/")[0]
        renamed, redefined = RENAMED.get(stage, {}), REDEFINED.get(stage, set())
        mine = {k: got[store].get(renamed.get(k, k)) for k in arrays if k not in redefined}
        differ = sorted(k for k in mine if mine[k] != arrays[k])
        assert not differ, f"{store}: arrays differ from main's: {differ}"
