"""Tampered stores: whatever a reader decodes or a stage consumes is covered by a digest, so an
edited store is rebuilt (never written into) by the runner and refused by ``results.open``.

Each case edits a complete store the way a hostile tester would (array metadata, the consolidated
copy xarray reads, variable encodings, root attrs, the summary JSON, a store of another slope copied
over the path), then checks that a rerun recomputes it to the values of a clean run and that
``pipeline.results.open`` refused it before.
"""

from __future__ import annotations

import glob
import json
import os
import shutil

import numpy as np
import pytest

from pipeline.results import DamagedStore, IncompleteStore
from pipeline.testing import array_digests, run_cli, statuses

BASE = ["grid=smoke", "steps.n_max=30", "steps.basin_check=10", "stages=[attractor,steps,metrics]"]
SMALL = ["attractor.n_samples=400", "attractor.n_transient=200"]


def _run(tmp, *extra):
    res = run_cli([*BASE, *SMALL, f"output.root={tmp}/out", f"hydra.run.dir={tmp}/h", *extra], tmp)
    assert res.returncode == 0, res.stderr
    return res


def _store(tmp, stage):
    (path,) = glob.glob(f"{tmp}/out/store/{stage}/gamma=0.011-*.zarr")
    return path


def _edit_json(path, fn):
    with open(path) as fh:
        obj = json.load(fh)
    fn(obj)
    with open(path, "w") as fh:
        json.dump(obj, fh)


def _both(store, name, fn):
    """Edit ``<store>/<name>`` and its entry in the consolidated metadata alike."""
    _edit_json(os.path.join(store, name), fn)
    _edit_json(os.path.join(store, ".zmetadata"), lambda m: fn(m["metadata"][name]))


def _open(stage):
    import pipeline.results as results

    return results.open(stage, gamma=0.011, overrides=[*BASE, *SMALL, f"output.root={os.getcwd()}/out"])


CASES = {
    "steps dtype": ("steps", lambda s: _both(s, "steps/.zarray", lambda a: a.update(dtype="|i1"))),
    "fill value": ("steps", lambda s: _both(s, "theta1_end/.zarray", lambda a: a.update(fill_value=0.0))),
    "scale_factor": ("steps", lambda s: _both(s, "steps/.zattrs", lambda a: a.update(scale_factor=2.0))),
    "only .zmetadata": (
        "steps",
        lambda s: _edit_json(f"{s}/.zmetadata", lambda m: m["metadata"]["fall/.zattrs"].update(add_offset=1)),
    ),
    "attractor period": ("attractor", lambda s: _both(s, ".zattrs", lambda a: a.update(period=7))),
    "steps frame": ("steps", lambda s: _both(s, ".zattrs", lambda a: a.update(frame="section"))),
    "summary json": (
        "metrics",
        lambda s: _edit_json(s[: -len(".zarr")] + ".summary.json", lambda d: d.update(area_B=1.0)),
    ),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_tampered_store_is_refused_then_rebuilt(case, tmp_path, monkeypatch):
    stage, tamper = CASES[case]
    _run(tmp_path)
    store = _store(tmp_path, stage)
    clean = array_digests(store)
    tamper(store)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(DamagedStore):
        _open(stage)
    res = _run(tmp_path)
    assert statuses(res.stdout)[stage] in (["computed"], ["resumed"]), res.stdout
    assert array_digests(_store(tmp_path, stage)) == clean
    ds = _open(stage)  # trusted again, with the clean values
    if stage == "steps":
        assert ds["steps"].dtype == np.int16 and int(ds["steps"].max()) == 30
    again = statuses(_run(tmp_path).stdout)  # and now cached: nothing left damaged
    assert again and all(st == ["cached"] for st in again.values()), again


def test_store_of_another_slope_copied_over_the_path_is_refused(tmp_path, monkeypatch):
    """A complete, undamaged store of gamma = 0.016 put where gamma = 0.011's belongs: its key says
    whose it is, and results.open checks it as the runner does."""
    _run(tmp_path)
    _run(tmp_path, "gamma=0.016")
    mine = _store(tmp_path, "steps")
    (other,) = glob.glob(f"{tmp_path}/out/store/steps/gamma=0.016-*.zarr")
    shutil.rmtree(mine)
    shutil.copytree(other, mine)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(IncompleteStore, match="another configuration"):
        _open("steps")
    res = _run(tmp_path)
    assert statuses(res.stdout)["steps"] == ["computed"]
    assert float(_open("steps").attrs["gamma"]) == 0.011
