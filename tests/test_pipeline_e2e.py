"""End to end on the smoke grid: compute, cache hits, multirun, SIGKILL + resume, concurrency, correctness."""

from __future__ import annotations

import glob
import os
import shlex
import subprocess

import numpy as np
import pytest
import xarray as xr

from pipeline.testing import assert_stores_identical, run_cli, statuses

SMOKE = ["grid=smoke", "stages=[steps]"]
TILED = ["grid=smoke", "grid.chunk=[8,8]", "stages=[steps]"]  # 16 tiles


def _stores(root, stage):
    return sorted(glob.glob(os.path.join(str(root), "store", stage, "*.zarr")))


def test_first_run_computes_second_is_cached(tmp_path):
    first = run_cli(["grid=smoke"], tmp_path)
    assert first.returncode == 0, first.stderr
    st = statuses(first.stdout)
    assert set(st) >= {"steps", "attractor", "manifolds", "preimage", "linearized"}
    assert all(s == ["computed"] for s in st.values()), st
    assert "results:" in first.stdout
    second = run_cli(["grid=smoke"], tmp_path)
    assert second.returncode == 0, second.stderr
    st2 = statuses(second.stdout)
    assert st2.keys() == st.keys() and all(s == ["cached"] for s in st2.values()), st2
    assert "0 computed, 0 resumed" in second.stdout
    # n_max: steps (and what reads steps) recompute, manifolds and the others do not.
    third = run_cli(["grid=smoke", "steps.n_max=100", "steps.basin_check=20"], tmp_path)
    st3 = statuses(third.stdout)
    assert st3["steps"] == ["computed"]
    for name in ("attractor", "manifolds", "preimage", "linearized"):
        assert st3[name] == ["cached"], (name, st3)
    if "contact" in st3:
        assert st3["contact"] == ["computed"]
    # A figure option: no data recomputed.
    fourth = run_cli(["grid=smoke", "figures.dpi=50"], tmp_path)
    assert all(s == ["cached"] for s in statuses(fourth.stdout).values())
    # Every store reopens with labels, units and provenance.
    for path in glob.glob(str(tmp_path / "outputs" / "store" / "*" / "*.zarr")):
        ds = xr.open_zarr(path)
        for k in ("gamma", "config_yaml", "config_sha256", "code_version", "package_versions", "created"):
            assert k in ds.attrs, (path, k)
        assert ds.attrs["complete"] is True
        for name, var in ds.variables.items():
            if name not in ds.dims or name in ("x", "y"):
                assert "long_name" in var.attrs or name == "branch", (path, name)


def test_steps_equal_walker_directly(tmp_path):
    import walker

    res = run_cli(SMOKE, tmp_path)
    assert res.returncode == 0, res.stderr
    (path,) = _stores(tmp_path / "outputs", "steps")
    ds = xr.open_zarr(path)
    th, dth = ds["theta1"].values, ds["dtheta1"].values
    # the same early capture as the stage (steps.capture, on by default; radius 0 = plain rule)
    a = ds.attrs
    cap = (np.column_stack([a["capture_orbit_theta1"], a["capture_orbit_dtheta1"]]), a["capture_radius"])
    steps, th_end, dth_end, fall = walker.count_steps(th, dth, 0.011, 200, capture=cap)
    np.testing.assert_array_equal(ds["steps"].values, steps)
    np.testing.assert_array_equal(ds["fall"].values, fall)
    np.testing.assert_array_equal(ds["theta1_end"].values, th_end)
    np.testing.assert_array_equal(ds["dtheta1_end"].values, dth_end)
    np.testing.assert_array_equal(ds["in_basin"].values, steps == 200)
    np.testing.assert_array_equal(ds["survived_check"].values, steps >= 50)
    # the grid is the rotated window's cell centres
    u, v = walker.to_rotated(th, dth)
    np.testing.assert_allclose(u[0], ds["x"].values, atol=1e-15)
    assert ds["x"].values[0] == pytest.approx(-0.04 + 0.5 * 0.06 / 32)  # cell centres


def test_multirun_two_gammas(tmp_path):
    res = run_cli(["gamma=0.016,0.0178", *SMOKE, "--multirun"], tmp_path)
    assert res.returncode == 0, res.stderr
    names = [os.path.basename(p) for p in _stores(tmp_path / "outputs", "steps")]
    assert len(names) == 2 and names[0].startswith("gamma=0.016-") and names[1].startswith("gamma=0.0178-")
    again = run_cli(["gamma=0.016,0.0178", *SMOKE, "--multirun"], tmp_path)
    assert statuses(again.stdout)["steps"] == ["cached", "cached"]


def test_sigkill_and_resume_equals_uninterrupted(tmp_path):
    from pipeline.results import IncompleteStore, open_path

    ref = run_cli([*TILED, "output.root=ref"], tmp_path)
    assert ref.returncode == 0, ref.stderr
    killed = run_cli([*TILED, "output.root=run"], tmp_path, env={"WALKBASIN_TEST_KILL_AFTER_TILES": "5"})
    assert killed.returncode == -9, (killed.returncode, killed.stderr[-2000:])
    (path,) = _stores(tmp_path / "run", "steps")
    with pytest.raises(IncompleteStore):
        open_path(path)
    import pipeline.store as store

    done = store.done_mask(path)
    assert 5 <= done.sum() < done.size
    resumed = run_cli([*TILED, "output.root=run"], tmp_path)
    assert resumed.returncode == 0, resumed.stderr
    assert statuses(resumed.stdout)["steps"] == ["resumed"]
    assert f"{done.size - done.sum()} tiles" in resumed.stdout + resumed.stderr
    (ref_path,) = _stores(tmp_path / "ref", "steps")
    assert_stores_identical(path, ref_path)
    assert not glob.glob(str(tmp_path / "run" / "store" / "steps" / "*.tmp-*"))
    assert not glob.glob(str(tmp_path / "run" / "store" / "steps" / "*.lock"))


def test_two_processes_on_one_config(tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    import sys

    cmd = [sys.executable, "-m", "pipeline", *TILED]
    procs = [
        subprocess.Popen(
            cmd, cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        for _ in range(2)
    ]
    outs = [p.communicate(timeout=300) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], [o[1][-2000:] for o in outs]
    got = sorted(statuses(o[0])["steps"][0] for o in outs)
    assert got in (["cached", "computed"], ["computed", "computed"]) or "cached" in got
    (path,) = _stores(tmp_path / "outputs", "steps")
    ref = run_cli([*TILED, "output.root=ref"], tmp_path)
    assert ref.returncode == 0
    assert_stores_identical(path, _stores(tmp_path / "ref", "steps")[0])


def test_results_open_from_overrides(tmp_path, monkeypatch):
    import pipeline.results as results

    res = run_cli(SMOKE, tmp_path)
    assert res.returncode == 0, res.stderr
    monkeypatch.chdir(tmp_path)
    ds = results.open("steps", gamma=0.011, overrides=["grid=smoke"])
    assert ds["steps"].shape == (32, 32) and ds.attrs["gamma"] == 0.011
    with pytest.raises(results.IncompleteStore, match="no store") as err:
        results.open("steps", gamma=0.016, overrides=["grid=smoke"])
    cmd = "python -m pipeline grid=smoke gamma=0.016 'stages=[steps]'"  # quoted: a glob to zsh
    assert f"(`{cmd}`)" in str(err.value)
    # the command it names makes exactly that store (read as a POSIX shell reads it)
    made = run_cli(shlex.split(cmd)[3:], tmp_path)
    assert made.returncode == 0, made.stderr
    assert results.open("steps", gamma=0.016, overrides=["grid=smoke"])["steps"].shape == (32, 32)
    assert results.command("sweep") == "python -m pipeline task=crisis"


@pytest.mark.slow
def test_the_default_run_computes_every_stage(tmp_path):
    # its time is benchmarks/grid.py's to measure, not a test's
    res = run_cli([], tmp_path, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    st = statuses(res.stdout)
    assert st["steps"] == ["computed"] and "results:" in res.stdout
