"""The runner in-process: leftovers of crashed writers are never trusted, partial stores are resumed."""

from __future__ import annotations

import glob
import os

import numpy as np
import pytest
import xarray as xr

from pipeline import store
from pipeline.engine import Executor, Runner, stage_path
from pipeline.results import compose
from pipeline.testing import assert_stores_identical


@pytest.fixture
def cfg(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return compose(["grid=smoke", "grid.chunk=[8,8]", "output.root=out"], gamma=0.011)


def _run(cfg, stage="steps"):
    ex = Executor("", 2, progress=False)
    try:
        return Runner(ex).ensure(stage, cfg)
    finally:
        ex.close()


def test_leftovers_and_torn_store_are_rebuilt(cfg):
    path = stage_path("steps", cfg)
    os.makedirs(path)
    (open(os.path.join(path, "junk"), "w")).close()  # a torn directory where the store should be
    os.makedirs(path + ".tmp-999999-deadbeef")  # a crashed template build
    res = _run(cfg)
    assert res.status == "computed" and res.tiles == 16
    assert not glob.glob(path + ".tmp-*") and not os.path.exists(os.path.join(path, "junk"))
    assert _run(cfg).status == "cached"


def test_partial_store_resumes_missing_tiles_only(cfg, tmp_path):
    ref = _run(dict(cfg, output={"root": str(tmp_path / "ref")}))
    res = _run(cfg)
    path = res.path
    # Pretend a crash: four tiles lost their done marks (and their data is garbage), not complete.
    import zarr

    g = zarr.open_group(path, mode="r+", zarr_format=2)
    g["done"][0, :] = False
    g["steps"][0:8, :] = -7
    g.attrs["complete"] = False
    zarr.consolidate_metadata(path, zarr_format=2)
    res2 = Runner(Executor("", 2, progress=False)).ensure("steps", cfg)
    assert res2.status == "resumed" and res2.tiles == 4
    assert_stores_identical(path, ref.path)
    assert xr.open_zarr(path).attrs["complete"] is True
    assert np.all(store.done_mask(path))


def test_foreign_key_at_the_path_is_not_reused(cfg):
    res = _run(cfg)
    import zarr

    g = zarr.open_group(res.path, mode="r+", zarr_format=2)
    g.attrs["cache_key"] = "0" * 64
    zarr.consolidate_metadata(res.path, zarr_format=2)
    assert _run(cfg).status == "computed"


def test_tiles_start_in_the_order_given(monkeypatch):
    """tile_tasks names its tasks so that dask's local scheduler starts them in the given order
    (the runner passes costly tiles first); checked on one thread with a shuffled order."""
    import dask

    from pipeline.engine import tiles as run_mod
    from pipeline.stages.base import Tiling

    started = []
    monkeypatch.setattr(run_mod, "run_tile", lambda name, cfg, inputs, path, ij, window: started.append(ij))
    tiling = Tiling(xr.Dataset(coords={"y": np.arange(16), "x": np.arange(16)}), ("y", "x"), (4, 4))
    order = [(i, j) for i in range(4) for j in range(4)]
    np.random.default_rng(1).shuffle(order)
    order = [tuple(ij) for ij in order]
    tasks = run_mod.tile_tasks("steps", {}, {}, "p", tiling, order, "k" * 64)
    dask.compute(*tasks, scheduler="threads", num_workers=1)
    assert started == order


def test_refined_tile_cost_counts_the_boundary_its_samples_cross(monkeypatch):
    """Refined grids: the cost of a tile is how many pairs of neighbouring samples (every 32nd row
    and column) differ in label -- deterministic, unlike a timing; full grids: seconds."""
    from pipeline.stages import steps

    cfg = compose(["grid=smoke", "grid.shape=[256,256]", "grid.chunk=[128,128]", "grid.refine=4"])
    u0, u1 = cfg["grid"]["u"]
    cut = u0 + (u1 - u0) * 60.5 / 256  # a vertical line between columns 60 and 61

    def fake_kernel(cfg, inputs):
        def kernel(th, dth):  # u = theta1 + theta1' is the rotated frame's x
            s = np.where(th + dth > cut, 5, 0).astype(np.int16)
            return s, th, dth, np.where(s == 0, 1, 2).astype(np.int8)

        return kernel

    monkeypatch.setattr(steps, "_kernel", fake_kernel)
    crossed = {"y": slice(0, 128), "x": slice(0, 128)}  # samples at columns 16, 48 | 80, 112
    beside = {"y": slice(0, 128), "x": slice(128, 256)}
    assert steps.tile_cost(cfg, {}, crossed) == 4.0  # one crossing in each of the 4 sample rows
    assert steps.tile_cost(cfg, {}, crossed) == 4.0
    assert steps.tile_cost(cfg, {}, beside) == 0.0
    full = compose(["grid=smoke", "grid.shape=[256,256]", "grid.chunk=[128,128]"])
    assert 0.0 < steps.tile_cost(full, {}, crossed) < 1.0  # seconds


def test_template_written_beside_the_first_tiles(cfg):
    """Locally the template is written in its own thread while tiles compute; no Future is left
    behind, and the store is complete and equals walker's counts (checked elsewhere) either way."""
    from pipeline.engine import tiles as run_mod

    res = _run(cfg)
    assert res.status == "computed"
    assert run_mod._templates == {}
    assert xr.open_zarr(res.path).attrs["complete"] is True


def test_fsspec_url_root_equals_local(tmp_path, monkeypatch):
    """output.root as an fsspec URL (memory:// here; s3:// or gs:// with their packages): stores are
    written in place (no lock, no rename), reopen with xarray and results.open_path, are cached on a
    rerun, and hold exactly what a local run stores."""
    import uuid

    from pipeline.config import validate
    from pipeline.results import open_path

    monkeypatch.chdir(tmp_path)
    url = f"memory://walkbasin-{uuid.uuid4().hex[:8]}"
    over = ["grid=smoke", "grid.chunk=[8,8]"]
    remote = compose([*over, f"output.root={url}"], gamma=0.011)
    local = compose([*over, "output.root=out"], gamma=0.011)
    from omegaconf import OmegaConf

    validate(OmegaConf.create(remote))  # the URL passes validation (a probe written and removed)
    for stage in ("steps", "manifolds"):
        res = _run(remote, stage)
        assert res.status == "computed" and res.path.startswith(url + "/store/"), res.path
        assert _run(remote, stage).status == "cached"
        ref = _run(local, stage)
        a, b = open_path(res.path), xr.open_zarr(ref.path)
        for name in b.data_vars:
            np.testing.assert_array_equal(a[name].values, b[name].values)
        assert a.attrs["cache_key"] == b.attrs["cache_key"]
