"""Behaviour kept through the redesign: the smoke grid at two slopes and a refined 128^2 grid give,
array for array and bit for bit, the stores that main computed before it (tests/data/main_reference.json,
recorded by main 51e6651 with the commands stored there)."""

from __future__ import annotations

import glob
import json
import os

import pytest

from pipeline.testing import array_digests, run_cli

REFERENCE = json.load(open(os.path.join(os.path.dirname(__file__), "data", "main_reference.json")))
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
        differ = sorted(k for k in arrays if got[store].get(k) != arrays[k])
        assert got[store] == arrays, f"{store}: arrays differ from main's: {differ}"
