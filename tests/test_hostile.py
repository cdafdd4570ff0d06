"""What a hostile tester broke: runs that hung or ended in a traceback, values that passed their
own check but broke later, a sweep that wrote its good jobs before refusing a bad one. Each is now
one line on stderr and exit 2, before any store or lock is written (a run that hangs instead fails
its timeout; how long a refusal takes is not asserted)."""

from __future__ import annotations

import http.server
import os
import socketserver
import threading
import time

import pytest

from pipeline.testing import free_port, run_cli


def _refused(tmp_path, args, needle, *, timeout=120.0):
    """The CLI refuses ``args`` with one line naming ``needle``, exit 2, nothing written; a run
    still going after ``timeout`` seconds (a hang) fails."""
    out = tmp_path / "out"
    root = [] if any(a.startswith("output.root=") for a in args) else [f"output.root={out}"]
    res = run_cli([*args, *root, f"hydra.run.dir={tmp_path}/h"], tmp_path, timeout=timeout)
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert res.returncode == 2, (res.returncode, res.stderr[-2000:])
    assert len(lines) == 1 and needle in lines[0], res.stderr[-2000:]
    assert "Traceback" not in res.stderr + res.stdout
    assert not out.exists(), "something was written before the refusal"
    return lines[0]


@pytest.fixture
def http_server():
    """A plain HTTP server on 127.0.0.1: it accepts TCP but is no dask scheduler. Stopped after."""
    handler = http.server.SimpleHTTPRequestHandler
    srv = socketserver.TCPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    try:
        yield srv.server_address[1]
    finally:
        srv.shutdown()
        srv.server_close()


def test_a_tcp_port_that_is_no_scheduler_is_refused_not_waited_on(tmp_path, http_server):
    line = _refused(
        tmp_path, ["grid=smoke", f"dask.address=tcp://127.0.0.1:{http_server}"], "dask.address", timeout=90
    )
    assert "scheduler" in line


def test_a_bad_address_is_refused_even_where_no_stage_needs_the_cluster(tmp_path):
    port = free_port()  # nothing listens there
    _refused(
        tmp_path, ["task=crisis", "+experiment=smoke", f"dask.address=tcp://127.0.0.1:{port}"], "dask.address"
    )


@pytest.mark.parametrize(
    "args, needle",
    [
        (["dask.address=tcp://127.0.0.1:99999"], "dask.address"),
        (["dask.address=tcp://127.0.0.1:port"], "dask.address"),
        (["output.root=ftp://127.0.0.1:1/x"], "output.root"),
        (["output.root=nosuch://bucket/x"], "output.root"),
        (["grid.u=[-1e308,1e308]"], "grid.u"),
        (["grid.v=[-1.7e308,1.7e308]"], "grid.v"),
        (["integrator.dt_scan=1e-300"], "integrator.dt_scan"),
        (["integrator.h_max=1e-300"], "integrator.h_max"),
        (["metrics.entropy_box=33"], "metrics.entropy_box"),
        (["+experiment=smoke", "metrics.entropy_box=64"], "metrics.entropy_box"),
        (["gamma=0.011)"], "quote"),
        (["stages=[steps"], "quote"),
        (["grid.frame=rotatd"], "did you mean 'rotated'"),
        (["gama=0.02"], "did you mean 'gamma'"),
    ],
)
def test_hostile_inputs_are_one_line(tmp_path, args, needle):
    _refused(tmp_path, ["grid=smoke", *args], needle)


def test_a_sweep_with_one_bad_job_writes_nothing(tmp_path):
    line = _refused(tmp_path, ["grid=smoke", "gamma=0.011,nan", "--multirun"], "gamma")
    assert "gamma=nan" in line  # names the job


def test_a_scheduler_killed_mid_run_is_one_line_and_the_rerun_resumes(tmp_path):
    """The scheduler dies while tiles run on its worker: one line and exit 2, no traceback; the same
    command run locally afterwards resumes the store and completes it."""
    import subprocess
    import sys

    from pipeline.testing import statuses

    port = free_port()
    env = dict(
        os.environ, MPLBACKEND="Agg", NUMBA_CACHE_DIR=os.environ.get("NUMBA_CACHE_DIR", str(tmp_path / "nb"))
    )
    log = open(tmp_path / "cluster.log", "w")
    sched = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", str(port)]
        + ["--no-dashboard", "--idle-timeout", "120"],
        env=env,
        stdout=log,
        stderr=subprocess.STDOUT,
    )
    worker = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "distributed.cli.dask_worker",
            f"tcp://127.0.0.1:{port}",
            "--host",
            "127.0.0.1",
        ]
        + ["--nthreads", "1", "--no-dashboard", "--death-timeout", "30", "--memory-limit", "2GiB"],
        env=dict(env, WALKBASIN_TEST_TILE_DELAY="4"),
        stdout=log,
        stderr=subprocess.STDOUT,
    )
    args = ["grid=smoke", "stages=[steps]", "steps.capture=false", f"output.root={tmp_path}/out"]
    run = None
    try:
        from distributed import Client

        with Client(f"tcp://127.0.0.1:{port}", timeout="30s") as c:
            c.wait_for_workers(1, timeout=60)
        run = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "pipeline",
                *args,
                f"dask.address=tcp://127.0.0.1:{port}",
                f"hydra.run.dir={tmp_path}/h",
            ],
            cwd=tmp_path,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        deadline = time.monotonic() + 60
        while not list((tmp_path / "out").glob("store/steps/*.zarr/done")) and time.monotonic() < deadline:
            time.sleep(0.2)
        time.sleep(2)
        sched.kill()
        _, err = run.communicate(timeout=60)
    finally:
        for p in (run, worker, sched):
            if p is None:
                continue
            if p.poll() is None:
                p.kill()
            p.wait()
        log.close()
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert run.returncode == 2 and len(lines) == 1 and lines[0].startswith("cluster error"), err[-2000:]
    res = run_cli([*args, f"hydra.run.dir={tmp_path}/h2"], tmp_path)
    assert res.returncode == 0, res.stderr
    assert statuses(res.stdout)["steps"] == ["resumed"]
