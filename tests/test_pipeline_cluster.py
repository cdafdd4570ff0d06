"""A real dask.distributed cluster on 127.0.0.1: the stores it writes equal the local run's, bit for bit."""

from __future__ import annotations

import glob
import os

import pytest

from pipeline.testing import assert_stores_identical, local_cluster, run_cli, statuses

ARGS = [
    "grid=smoke",
    "grid.chunk=[8,8]",
    "stages=[steps,preimage]",
    "preimage.shape=[32,32]",
    "preimage.chunk=[8,8]",
]


@pytest.mark.cluster
def test_distributed_equals_local(tmp_path):
    with local_cluster(tmp_path, n_workers=1, nthreads=2) as (address, _):
        dist = run_cli([*ARGS, f"dask.address={address}", "output.root=dist"], tmp_path, timeout=240)
        assert dist.returncode == 0, dist.stderr[-3000:]
        assert statuses(dist.stdout)["steps"] == ["computed"]
    local = run_cli([*ARGS, "output.root=local"], tmp_path, timeout=240)
    assert local.returncode == 0, local.stderr
    for stage in ("steps", "preimage"):
        (a,) = glob.glob(str(tmp_path / "dist" / "store" / stage / "*.zarr"))
        (b,) = glob.glob(str(tmp_path / "local" / "store" / stage / "*.zarr"))
        assert os.path.basename(a) == os.path.basename(b)  # same key: the cluster is not in it
        assert_stores_identical(a, b)
