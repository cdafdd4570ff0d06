"""``output.root=s3://...`` against a real S3 protocol server: moto's server mode, started here on
127.0.0.1 (bounded, stopped afterwards). The smoke grid written there equals a local run array for
array; a run SIGKILLed after two tiles resumes from its done marks; a rerun is all cache hits.

The endpoint is given the standard way, ``AWS_ENDPOINT_URL`` (botocore, hence s3fs, reads it), with
moto's dummy credentials; docs/clusters.md says the same for a real endpoint.
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time

import pytest

from pipeline.testing import array_digests, free_port, run_cli, statuses

pytest.importorskip("s3fs")
pytest.importorskip("moto.server")

BUCKET = "walkbasin-test"
ARGS = [
    "grid=smoke",
    "stages=[attractor,steps,manifolds]",
    "attractor.n_samples=400",
    "attractor.n_transient=200",
]


@pytest.fixture(scope="module")
def s3_env(tmp_path_factory):
    """``(env, root)``: the environment that points botocore at a moto server on 127.0.0.1 with a
    fresh bucket, and the ``s3://`` root in it."""
    port = free_port()
    log = open(tmp_path_factory.mktemp("moto") / "moto.log", "w")
    server = subprocess.Popen(
        [sys.executable, "-m", "moto.server", "-H", "127.0.0.1", "-p", str(port)],
        stdout=log,
        stderr=subprocess.STDOUT,
    )
    env = dict(
        os.environ,
        AWS_ENDPOINT_URL=f"http://127.0.0.1:{port}",
        AWS_ACCESS_KEY_ID="testing",
        AWS_SECRET_ACCESS_KEY="testing",
        AWS_DEFAULT_REGION="us-east-1",
    )
    try:
        deadline = time.monotonic() + 30
        while True:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                if time.monotonic() > deadline or server.poll() is not None:
                    raise RuntimeError("moto server did not start") from None
                time.sleep(0.2)
        import boto3

        boto3.client(
            "s3",
            endpoint_url=env["AWS_ENDPOINT_URL"],
            aws_access_key_id="testing",
            aws_secret_access_key="testing",
        ).create_bucket(Bucket=BUCKET)
        yield env, f"s3://{BUCKET}/walkbasin"
    finally:
        server.terminate()
        try:
            server.wait(timeout=15)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()
        log.close()


def _digests_at(env, root):
    """Array digests of every store under an ``s3://`` root, keyed ``stage/gamma=...``."""
    code = (
        "import json, sys, s3fs; from pipeline.testing import array_digests; fs = s3fs.S3FileSystem();"
        "paths = fs.glob(sys.argv[1].removeprefix('s3://') + '/store/*/*.zarr');"
        "key = lambda p: p.split('/')[-2] + '/' + p.split('/')[-1].split('-')[0];"
        "print(json.dumps({key(p): array_digests('s3://' + p) for p in paths}))"
    )
    res = subprocess.run(
        [sys.executable, "-c", code, root], env=env, capture_output=True, text=True, timeout=120
    )
    assert res.returncode == 0, res.stderr
    import json

    return json.loads(res.stdout)


def test_s3_root_equals_local_resumes_and_caches(s3_env, tmp_path):
    env, root = s3_env
    local = run_cli([*ARGS, f"output.root={tmp_path}/local", f"hydra.run.dir={tmp_path}/h0"], tmp_path)
    assert local.returncode == 0, local.stderr
    want = {}
    for stage in ("attractor", "steps", "manifolds"):
        (path,) = (tmp_path / "local" / "store" / stage).glob("*.zarr")
        want[f"{stage}/{path.name.split('-')[0]}"] = array_digests(path)

    killed = run_cli(
        [*ARGS, f"output.root={root}", f"hydra.run.dir={tmp_path}/h1"],
        tmp_path,
        env={**env, "WALKBASIN_TEST_KILL_AFTER_TILES": "2"},
    )
    assert killed.returncode == -9, (killed.returncode, killed.stderr[-1500:])
    resumed = run_cli([*ARGS, f"output.root={root}", f"hydra.run.dir={tmp_path}/h2"], tmp_path, env=env)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    assert statuses(resumed.stdout)["steps"] == ["resumed"]
    assert _digests_at(env, root) == want
    again = run_cli([*ARGS, f"output.root={root}", f"hydra.run.dir={tmp_path}/h3"], tmp_path, env=env)
    assert again.returncode == 0 and set(sum(statuses(again.stdout).values(), [])) == {"cached"}


def test_s3_root_without_a_bucket_is_one_line(s3_env, tmp_path):
    env, _ = s3_env
    res = run_cli(
        ["grid=smoke", "output.root=s3://no-such-bucket-walkbasin/x", f"hydra.run.dir={tmp_path}/h"],
        tmp_path,
        env=env,
    )
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert res.returncode == 2 and len(lines) == 1 and "output.root" in lines[0], res.stderr[-1500:]
