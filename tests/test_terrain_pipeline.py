"""task=terrain through the pipeline: its stores, the map independent of the tiling (equal to one
call of walker.lifetime_map over the whole grid), its figures and report, a sweep over two slopes,
and bad input refused in one line."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
import xarray as xr

from pipeline.testing import run_cli, statuses

SMOKE = ["task=terrain", "terrain=smoke", "grid=smoke"]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("terrain")
    res = run_cli([*SMOKE, f"output.root={tmp}/out", f"hydra.run.dir={tmp}/run"], tmp, timeout=900)
    assert res.returncode == 0, res.stderr[-3000:]
    return tmp, res


def _store(tmp, stage):
    (path,) = (tmp / "out" / "store" / stage).glob("gamma=0.011-*.zarr")
    return xr.open_zarr(path)


def test_terrain_task_makes_its_stores_figures_and_report(run):
    tmp, res = run
    st = statuses(res.stdout)
    assert set(st) == {"attractor", "terrain", "terrain_map", "steps"}, st
    figs = sorted(os.listdir(tmp / "run" / "figures"))
    for name in ("terrain_lifetimes", "terrain_survival", "terrain_map_gamma0.011", "terrain_qsd_gamma0.011"):
        assert f"{name}.png" in figs
    report = json.load(open(tmp / "run" / "report.json"))
    row = report["per gamma"]["0.011"]
    ter = _store(tmp, "terrain")
    for k, s in enumerate(ter["sigma"].values):
        assert row[f"MC, sigma={s:g}"]["value"] == pytest.approx(float(ter["mc_mean"].values[k]), rel=1e-12)
    # the store holds what its attrs say it computed, with units on every variable
    assert ter.attrs["walkers"] == 200 and all("units" in ter[v].attrs for v in ter.data_vars)
    assert np.all(ter["mc_mean"].values > 0) and np.all(ter["chain_lambda2"].values < 1)
    # the Monte Carlo and the chain at these coarse settings: the same order of magnitude
    ratio = ter["chain_mean"].values / ter["mc_mean"].values
    assert np.all((ratio > 0.5) & (ratio < 2.0)), ratio
    again = run_cli([*SMOKE, f"output.root={tmp}/out", f"hydra.run.dir={tmp}/run2"], tmp, timeout=600)
    assert again.returncode == 0 and set(sum(statuses(again.stdout).values(), [])) == {"cached"}


def test_terrain_map_does_not_depend_on_the_tiling(run):
    """The tiled store equals walker.lifetime_map on the whole grid in one call, bit for bit: walker k
    of point p draws from stream p K + k whichever tile computes it."""
    import walker
    from pipeline.config import compose_plain, grids, terrain_grid

    tmp, _ = run
    ds = _store(tmp, "terrain_map")
    cfg = compose_plain([*SMOKE, f"output.root={tmp}/out"])
    g, t = terrain_grid(cfg), cfg["terrain"]
    th, dth = grids.points(g)
    whole = walker.lifetime_map(
        th,
        dth,
        0.011,
        t["map_sigma"],
        t["map_walkers"],
        t["map_survive"],
        seed=t["seed"],
        n_max=t["map_n_max"],
    )
    np.testing.assert_array_equal(ds["mean_steps"].values, whole.mean_steps)
    np.testing.assert_array_equal(ds["p_survive"].values, whole.p_survive)
    np.testing.assert_array_equal(ds["n_censored"].values, whole.n_censored)


def test_a_sweep_over_two_slopes(tmp_path):
    res = run_cli(
        [*SMOKE, "gamma=0.011,0.016", "--multirun", f"output.root={tmp_path}/out"], tmp_path, timeout=900
    )
    assert res.returncode == 0, res.stderr[-3000:]
    got = sorted(p.name.split("-")[0] for p in (tmp_path / "out" / "store" / "terrain").glob("*.zarr"))
    assert got == ["gamma=0.011", "gamma=0.016"]


@pytest.mark.parametrize(
    "bad, key",
    [
        ("terrain.sigmas=[-0.001]", "terrain.sigmas"),
        ("terrain.sigmas=[nan]", "terrain.sigmas"),
        ("terrain.sigmas=[]", "terrain.sigmas"),
        ("terrain.map_sigma=inf", "terrain.map_sigma"),
        ("terrain.walkers=100000000000", "terrain.walkers"),
        ("terrain.map_walkers=1000000", "terrain.map_walkers"),
        ("terrain.map_survive=5000", "terrain.map_survive"),
        ("terrain=rough", "terrain"),
    ],
)
def test_bad_terrain_input_is_one_line(bad, key, tmp_path):
    res = run_cli([*SMOKE, bad, f"output.root={tmp_path}/out"], tmp_path)
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert res.returncode == 2 and len(lines) == 1 and key in lines[0], res.stderr[-2000:]
    assert not (tmp_path / "out").exists()
