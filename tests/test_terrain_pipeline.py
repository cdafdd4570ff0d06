"""task=terrain through the pipeline: its stores, the map independent of the tiling (equal to one
call of walker.lifetime_map over the whole grid), its figures and report, a sweep over two slopes,
and bad input refused in one line."""

from __future__ import annotations

import json
import os
from types import SimpleNamespace

import numpy as np
import pytest
import xarray as xr
from reference import ref_stride

from pipeline.testing import run_cli, statuses

SMOKE = ["task=terrain", "terrain=smoke", "grid=smoke"]
# Mean steps to fall from the attractor, Monte Carlo of 100 000 walkers (docs/terrain.md's table,
# sems 0.02 to 0.03): what a 200-walker store must agree with at its own sem.
DOCUMENTED_MC_MEAN = {(0.011, 0.002): 13.426, (0.011, 0.003): 7.405, (0.016, 0.002): 9.393}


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
    import walker
    from pipeline.config import compose_plain, integrator_settings

    res = run_cli(
        [*SMOKE, "gamma=0.011,0.016", "--multirun", f"output.root={tmp_path}/out"], tmp_path, timeout=900
    )
    assert res.returncode == 0, res.stderr[-3000:]
    paths = sorted((tmp_path / "out" / "store" / "terrain").glob("*.zarr"))
    assert [p.name.split("-")[0] for p in paths] == ["gamma=0.011", "gamma=0.016"]
    # each store is its own slope's: the walkers start on that slope's periodic orbit (one point at
    # 0.011, the two of the period-2 orbit at 0.016), an orbit of the scipy reference stride there
    for path, gamma, period in zip(paths, (0.011, 0.016), (1, 2), strict=True):
        ds = xr.open_zarr(path)
        starts = np.column_stack([ds["start_theta1"].values, ds["start_dtheta1"].values])
        assert starts.shape == (period, 2), (gamma, starts)
        for j in range(period):
            a, b, _, cause = ref_stride(*starts[j], gamma)
            assert cause == 0, (gamma, j)
            np.testing.assert_allclose([a, b], starts[(j + 1) % period], atol=1e-8)
        # the store's Monte Carlo is walker's at the store's own slope, walker for walker: the same
        # starts, seeds and settings give the same walks (a stage computing every slope at one
        # gamma fails here; 200 walkers could not tell 0.011 from 0.016 by their mean alone)
        cfg = compose_plain([*SMOKE, f"gamma={gamma}", f"output.root={tmp_path}/out"])
        t = cfg["terrain"]
        orbit = SimpleNamespace(fell=False, orbit=SimpleNamespace(points=starts), points=starts)
        for k, sigma in enumerate(ds["sigma"].values):
            direct = walker.attractor_lifetime(
                gamma,
                float(sigma),
                t["walkers"],
                attractor=orbit,
                seed=t["seed"],
                n_max=t["n_max"],
                max_rounds=t["rounds"],
                settings=integrator_settings(cfg["integrator"]),
            )
            assert float(ds["mc_mean"].values[k]) == direct.mean, (gamma, sigma)
        # more noise, shorter lives (the smoke preset's sigmas are 0.002 < 0.003)
        assert np.all(np.diff(ds["sigma"].values) > 0) and np.all(np.diff(ds["mc_mean"].values) < 0), gamma
        # and the lifetimes of docs/terrain.md's table (100 000 walkers) within this store's error
        for sigma, mc, sem in zip(ds["sigma"].values, ds["mc_mean"].values, ds["mc_sem"].values, strict=True):
            ref = DOCUMENTED_MC_MEAN.get((gamma, round(float(sigma), 6)))
            if ref is not None:
                assert abs(mc - ref) < 4 * sem, (gamma, sigma, mc, sem, ref)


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
