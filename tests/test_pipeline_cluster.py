"""A real dask.distributed cluster on 127.0.0.1: the stores it writes equal the local run's, bit for bit."""

from __future__ import annotations

import glob
import os
import socket
import subprocess
import sys
import time

import pytest

from pipeline.testing import assert_stores_identical, run_cli, statuses

ARGS = [
    "grid=smoke",
    "grid.chunk=[8,8]",
    "stages=[steps,preimage]",
    "preimage.shape=[32,32]",
    "preimage.chunk=[8,8]",
]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_for_worker(address: str, timeout: float = 60.0) -> None:
    from distributed import Client

    with Client(address, timeout="20s") as client:
        client.wait_for_workers(1, timeout=timeout)


@pytest.mark.cluster
def test_distributed_equals_local(tmp_path):
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, MPLBACKEND="Agg")
    bindir = os.path.dirname(sys.executable)
    dask_cli = (
        [os.path.join(bindir, "dask")]
        if os.path.exists(os.path.join(bindir, "dask"))
        else [sys.executable, "-m", "dask"]
    )
    log = open(tmp_path / "cluster.log", "w")
    procs = []
    try:
        procs.append(
            subprocess.Popen(
                [
                    *dask_cli,
                    "scheduler",
                    "--host",
                    "127.0.0.1",
                    "--port",
                    str(port),
                    "--no-dashboard",
                    "--idle-timeout",
                    "300",
                ],
                cwd=tmp_path,
                env=env,
                stdout=log,
                stderr=subprocess.STDOUT,
            )
        )
        time.sleep(1.0)
        procs.append(
            subprocess.Popen(
                [
                    *dask_cli,
                    "worker",
                    address,
                    "--host",
                    "127.0.0.1",
                    "--nthreads",
                    "2",
                    "--nworkers",
                    "1",
                    "--no-dashboard",
                    "--death-timeout",
                    "60",
                    "--memory-limit",
                    "2GiB",
                ],
                cwd="/",  # another working directory: stores must be addressed absolutely
                env=env,
                stdout=log,
                stderr=subprocess.STDOUT,
            )
        )
        _wait_for_worker(address)
        dist = run_cli([*ARGS, f"dask.address={address}", "output.root=dist"], tmp_path, timeout=240)
        assert dist.returncode == 0, dist.stderr[-3000:]
        assert statuses(dist.stdout)["steps"] == ["computed"]
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        log.close()
    local = run_cli([*ARGS, "output.root=local"], tmp_path, timeout=240)
    assert local.returncode == 0, local.stderr
    for stage in ("steps", "preimage"):
        (a,) = glob.glob(str(tmp_path / "dist" / "store" / stage / "*.zarr"))
        (b,) = glob.glob(str(tmp_path / "local" / "store" / stage / "*.zarr"))
        assert os.path.basename(a) == os.path.basename(b)  # same key: the cluster is not in it
        assert_stores_identical(a, b)
