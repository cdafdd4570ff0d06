"""Fault injection: crashes, concurrent runs, damaged stores, a full disk, a lost dask worker.

After every fault the stores are compared bit for bit (every array, every attr but ``created``) to
a clean run of the same config. Faults are injected with the test hooks of :mod:`pipeline.store`
(``WALKBASIN_TEST_KILL_AT``, ``WALKBASIN_TEST_ENOSPC_AFTER_TILES``) and :mod:`pipeline.engine`
(``WALKBASIN_TEST_KILL_AFTER_TILES``, ``WALKBASIN_TEST_TILE_DELAY``), with SIGKILL sent from here,
or by editing the files of a finished store.
"""

from __future__ import annotations

import glob
import os
import random
import shlex
import shutil
import signal
import subprocess
import sys
import time

import pytest
import zarr

from pipeline import store
from pipeline.results import DamagedStore, IncompleteStore, open_path
from pipeline.store import faults
from pipeline.testing import assert_stores_identical, local_cluster, run_cli, statuses

# 16 tiles of steps (and the attractor it reads for early capture), manifolds published whole.
ARGS = [
    "grid=smoke",
    "grid.chunk=[8,8]",
    "stages=[steps,manifolds]",
    "steps.n_max=50",
    "steps.basin_check=20",
]
IGNORE = ("created",)


def _stores(root) -> dict:
    return {
        os.path.relpath(p, root): p
        for p in sorted(glob.glob(os.path.join(str(root), "store", "*", "*.zarr")))
    }


def _leftovers(root) -> list:
    pats = ("*.tmp-*", "*.lock")
    return [p for pat in pats for p in glob.glob(os.path.join(str(root), "store", "*", pat))]


def assert_same_as_reference(root, ref_root):
    """Every store of the reference is there and identical; nothing else; no temp dirs or locks."""
    got, ref = _stores(root), _stores(ref_root)
    assert sorted(got) == sorted(ref), (sorted(got), sorted(ref))
    for name, path in ref.items():
        assert_stores_identical(got[name], path, ignore_attrs=IGNORE)
        assert store.damage(got[name]) is None
    assert not _leftovers(root), _leftovers(root)


def assert_nothing_wrong_trusted(root, ref_root):
    """After a fault: a store is either refused by every reader or complete and identical to the
    reference (a store finished before the fault)."""
    ref = _stores(ref_root)
    for name, path in _stores(root).items():
        try:
            open_path(path)
        except IncompleteStore:
            assert (
                store.status(path, zarr.open_group(path, mode="r").attrs.get("cache_key", "")) != "complete"
            )
            continue
        assert name in ref, name
        assert_stores_identical(path, ref[name], ignore_attrs=IGNORE)


@pytest.fixture(scope="module")
def ref(tmp_path_factory):
    d = tmp_path_factory.mktemp("ref")
    res = run_cli([*ARGS, "output.root=ref"], d)
    assert res.returncode == 0, res.stderr[-3000:]
    return d / "ref"


def _run(tmp_path, root="run", env=None, extra=()):
    return run_cli([*ARGS, *extra, f"output.root={root}"], tmp_path, env=env)


class _InProcess:
    """The runner in-process on ARGS (what the CLI runs for these stages), for the damage tests."""

    def __init__(self, stdout, stderr):
        self.returncode, self.stdout, self.stderr = 0, stdout, stderr


def _run_here(tmp_path, caplog, root="run"):
    import logging

    from pipeline.engine import Executor, Runner
    from pipeline.results import compose

    cfg = compose([*ARGS, f"output.root={tmp_path / root}"])
    ex = Executor("", 2, progress=False)
    caplog.clear()
    try:
        with caplog.at_level(logging.INFO, logger="pipeline"):
            runner = Runner(ex)
            for name in ("steps", "manifolds"):
                runner.ensure(name, cfg)
    finally:
        ex.close()
    out = "".join(f"  {r.stage} {r.status} {r.path}\n" for r in runner.results)
    return _InProcess(out, caplog.text)


def _numba_cache(tmp_path) -> str:
    return os.environ.get("NUMBA_CACHE_DIR", str(tmp_path / ".nc"))


def _rerun_resumes(tmp_path, ref, extra=()) -> None:
    """Run ARGS again (plus ``extra``) into ``run``: it must succeed, say ``resumed`` for steps, and
    leave every store equal to the reference."""
    again = _run(tmp_path, extra=extra)
    assert again.returncode == 0, again.stderr[-3000:]
    assert statuses(again.stdout)["steps"] == ["resumed"]
    assert_same_as_reference(tmp_path / "run", ref)


def _worker_env(tmp_path, tile_delay: float) -> dict:
    """The whole environment for a test cluster's processes (``local_cluster(env=...)``), with every
    tile sleeping ``tile_delay`` s on the workers."""
    return {
        **os.environ,
        "MPLBACKEND": "Agg",
        "WALKBASIN_TEST_TILE_DELAY": str(tile_delay),
        "NUMBA_CACHE_DIR": _numba_cache(tmp_path),
    }


def _popen(args, cwd, env=None, *, out=subprocess.PIPE, err=subprocess.PIPE, **kw):
    """``python -m pipeline *args`` started in ``cwd`` (not waited for), text output to ``out``/``err``."""
    full = {**os.environ, "MPLBACKEND": "Agg", **(env or {})}
    return subprocess.Popen(
        [sys.executable, "-m", "pipeline", *args], cwd=cwd, env=full, stdout=out, stderr=err, text=True, **kw
    )


# ---- crashes ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("point", ["template", "tile", "complete", "consolidate", "publish"])
def test_sigkill_at_fault_point_then_rerun(point, tmp_path, ref):
    killed = _run(tmp_path, env={faults.KILL_AT_ENV: point})
    assert killed.returncode == -signal.SIGKILL, (killed.returncode, killed.stderr[-2000:])
    assert_nothing_wrong_trusted(tmp_path / "run", ref)
    if point in ("template", "publish"):
        assert glob.glob(str(tmp_path / "run" / "store" / "*" / "*.tmp-*")), "the temp dir is the only trace"
    if point in ("complete", "consolidate"):
        (path,) = glob.glob(str(tmp_path / "run" / "store" / "steps" / "*.zarr"))
        assert store.done_mask(path).all()
    if point == "complete":
        with pytest.raises(IncompleteStore, match="incomplete"):
            open_path(path)
    again = _run(tmp_path)
    assert again.returncode == 0, again.stderr[-3000:]
    assert_same_as_reference(tmp_path / "run", ref)
    if point == "complete":
        assert statuses(again.stdout)["steps"] == ["resumed"]  # with no tile left to compute
    if point == "consolidate":
        assert statuses(again.stdout)["steps"] == ["cached"]  # .zattrs said complete: it was


@pytest.mark.parametrize("seed", [1, pytest.param(2, marks=pytest.mark.slow)])
def test_sigkill_at_a_random_moment_then_resume(seed, tmp_path, ref):
    rnd = random.Random(seed)
    env = {"WALKBASIN_TEST_TILE_DELAY": "0.15", "NUMBA_CACHE_DIR": _numba_cache(tmp_path)}
    for _ in range(2):  # two crashes in a row, each at a random moment
        proc = _popen(
            [*ARGS, "output.root=run"], tmp_path, env, out=subprocess.DEVNULL, err=subprocess.DEVNULL
        )
        time.sleep(rnd.uniform(1.0, 4.0))
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
        assert_nothing_wrong_trusted(tmp_path / "run", ref)
    again = _run(tmp_path)
    assert again.returncode == 0, again.stderr[-3000:]
    assert_same_as_reference(tmp_path / "run", ref)


def _interrupt_once_templated(tmp_path, delay: float, extra=()) -> tuple[int, str]:
    """Run the steps job (plus overrides ``extra``) with every tile sleeping ``delay`` s, SIGINT it
    once the steps template is in place (as from a terminal: a child of a background job would
    otherwise ignore it); its exit status and stderr, waited for 60 s at most."""
    env = {"WALKBASIN_TEST_TILE_DELAY": str(delay), "NUMBA_CACHE_DIR": _numba_cache(tmp_path)}
    proc = _popen(
        [*ARGS, "output.root=run", *extra],
        tmp_path,
        env,
        out=subprocess.DEVNULL,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        steps = str(tmp_path / "run" / "store" / "steps" / "*.zarr")
        deadline = time.monotonic() + 120
        while not glob.glob(steps) and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
        proc.wait()
    return proc.returncode, err


def test_ctrl_c_gives_one_line_and_a_rerun_resumes(tmp_path, ref):
    code, err = _interrupt_once_templated(tmp_path, 0.3)  # 16 tiles of 0.3 s still to run
    assert code == 130, err[-3000:]
    lines = [ln for ln in err.splitlines() if ln.strip() and not ln.startswith("[")]  # log lines
    assert lines == [lines[-1]] and lines[-1].startswith("interrupted:"), err[-3000:]
    assert "Traceback" not in err
    assert_nothing_wrong_trusted(tmp_path / "run", ref)
    _rerun_resumes(tmp_path, ref)


def test_ctrl_c_does_not_wait_for_the_tiles_computing(tmp_path, ref):
    # Every tile sleeps 120 s: a process that joined its dask threads at exit would take that long
    # (and time out the 60 s wait).
    code, err = _interrupt_once_templated(tmp_path, 120)
    assert code == 130, err[-3000:]
    assert "Traceback" not in err and err.strip().splitlines()[-1].startswith("interrupted:"), err
    assert_nothing_wrong_trusted(tmp_path / "run", ref)


@pytest.mark.slow  # a minute: a cluster, a run to its template, a rerun
@pytest.mark.cluster
def test_ctrl_c_on_a_cluster_leaves_it_idle(tmp_path, ref):
    """Ctrl-C of a run on a dask.distributed cluster: exit 130 with the one line, and the tiles it
    had queued do not go on running on the workers (the scheduler soon holds no task of it: the
    client closed in ``tasks.run_task``'s ``finally`` releases them); a rerun on the same cluster
    resumes and equals the local run."""
    env = _worker_env(tmp_path, 0.5)
    with local_cluster(tmp_path, n_workers=1, nthreads=2, env=env, idle_timeout=120) as (address, _):
        t0 = time.monotonic()
        code, err = _interrupt_once_templated(tmp_path, 0, [f"dask.address={address}"])
        assert code == 130 and time.monotonic() - t0 < 60, err[-3000:]
        assert "Traceback" not in err and err.strip().splitlines()[-1].startswith("interrupted:"), err
        assert_nothing_wrong_trusted(tmp_path / "run", ref)
        from distributed import Client

        with Client(address, timeout="30s") as client:
            deadline = time.monotonic() + 30
            # a lambda: cloudpickle sends it by value (the scheduler cannot import this module)
            tasks = lambda dask_scheduler: len(dask_scheduler.tasks)  # noqa: E731
            while (left := client.run_on_scheduler(tasks)) and time.monotonic() < deadline:
                time.sleep(0.2)
        assert left == 0, f"{left} tasks of the interrupted run still on the scheduler"
        _rerun_resumes(tmp_path, ref, [f"dask.address={address}"])


# ---- concurrency -----------------------------------------------------------------------------------


def test_three_processes_at_once_share_the_work(tmp_path, ref):
    procs = [
        _popen([*ARGS, "output.root=run"], tmp_path, {"WALKBASIN_TEST_TILE_DELAY": "0.05"}) for _ in range(3)
    ]
    outs = [p.communicate(timeout=300) for p in procs]
    assert [p.returncode for p in procs] == [0, 0, 0], [o[1][-2000:] for o in outs]
    got = [statuses(o[0])["steps"][0] for o in outs]
    assert got.count("computed") == 1 and got.count("cached") == 2, got  # the work was done once
    assert_same_as_reference(tmp_path / "run", ref)


def test_overlapping_multiruns_at_once(tmp_path):
    common = ["grid=smoke", "stages=[steps]", "steps.n_max=30", "steps.basin_check=10", "steps.capture=false"]
    a = _popen(["gamma=0.016,0.0178", *common, "output.root=run", "--multirun"], tmp_path)
    b = _popen(["gamma=0.0178,0.019", *common, "output.root=run", "--multirun"], tmp_path)
    outs = [p.communicate(timeout=300) for p in (a, b)]
    assert [a.returncode, b.returncode] == [0, 0], [o[1][-2000:] for o in outs]
    st = [statuses(o[0])["steps"] for o in outs]
    # gamma=0.0178 was computed once; the other process found it cached.
    assert sorted(st[0][1:] + st[1][:1]) == ["cached", "computed"], st
    ref = run_cli(["gamma=0.016,0.0178,0.019", *common, "output.root=ref", "--multirun"], tmp_path)
    assert ref.returncode == 0, ref.stderr[-2000:]
    assert_same_as_reference(tmp_path / "run", tmp_path / "ref")


def test_stale_lock_broken_by_many_at_once(tmp_path):
    """A dead process's lock, four processes breaking it at once: they still take turns."""
    path = str(tmp_path / "s.zarr")
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True
    )
    import socket

    with open(path + ".lock", "w") as f:
        f.write(f"{socket.gethostname()} {int(dead.stdout)}")
    log = tmp_path / "log"
    code = (
        "import sys, time; from pipeline import store\n"
        "with store.lock(sys.argv[1], timeout=60, poll=0.005):\n"
        "    open(sys.argv[2], 'a').write('+'); time.sleep(0.05); open(sys.argv[2], 'a').write('-')\n"
    )
    procs = [subprocess.Popen([sys.executable, "-c", code, path, str(log)]) for _ in range(4)]
    assert [p.wait(timeout=120) for p in procs] == [0] * 4
    assert log.read_text() == "+-" * 4
    assert not os.path.exists(path + ".lock")


# ---- damaged stores --------------------------------------------------------------------------------


def _chunk_files(path, var):
    return sorted(
        p for p in glob.glob(os.path.join(path, var, "*")) if not os.path.basename(p).startswith(".")
    )


def _damage_truncate(f):
    with open(f, "r+b") as fh:
        fh.truncate(max(1, os.path.getsize(f) // 2))


def _damage_delete(f):
    os.remove(f)


def _damage_flip(f):
    data = bytearray(open(f, "rb").read())
    data[len(data) // 2] ^= 0xFF
    open(f, "wb").write(bytes(data))


DAMAGE = {"truncate": _damage_truncate, "delete": _damage_delete, "flip": _damage_flip}


@pytest.fixture
def finished(tmp_path, ref):
    """A copy of the reference stores to damage."""
    shutil.copytree(ref, tmp_path / "run")
    return tmp_path / "run"


def _steps_path(root):
    (path,) = glob.glob(str(root / "store" / "steps" / "*.zarr"))
    return path


@pytest.mark.parametrize("how", sorted(DAMAGE))
@pytest.mark.parametrize("var", ["steps", "theta1_end", "in_basin"])
def test_damaged_chunk_of_complete_store_is_detected_and_recomputed(
    how, var, finished, tmp_path, ref, caplog
):
    path = _steps_path(finished)
    files = _chunk_files(path, var)
    assert files, "every tile of this grid has non-fill data"
    DAMAGE[how](files[len(files) // 2])
    with pytest.raises(DamagedStore, match="damaged"):
        open_path(path)
    key = zarr.open_group(path, mode="r").attrs["cache_key"]
    assert store.status(path, key) == "damaged"
    again = _run_here(tmp_path, caplog)
    assert again.returncode == 0, again.stderr[-3000:]
    assert statuses(again.stdout)["steps"] == ["resumed"]
    log = again.stdout + again.stderr
    assert "is damaged" in log and "recomputing 1 tiles" in log, log[-3000:]
    assert_same_as_reference(finished, ref)


@pytest.mark.parametrize(
    "target",
    ["done", "tile_checksum", "theta1", "x", ".zmetadata", "steps/.zarray"],
)
def test_damaged_metadata_or_coordinates_rebuild(target, finished, tmp_path, ref, caplog):
    path = _steps_path(finished)
    if target.startswith("."):
        _damage_truncate(os.path.join(path, target))
    elif "/" in target:
        _damage_flip(os.path.join(path, target))  # not used by readers (consolidated metadata)
    else:
        _damage_delete(_chunk_files(path, target)[0])
    again = _run_here(tmp_path, caplog)
    assert again.returncode == 0, again.stderr[-3000:]
    assert_same_as_reference(finished, ref) if target != "steps/.zarray" else None
    if target == "steps/.zarray":
        # The arrays' own metadata is what the checks read: garbled, the store is rebuilt.
        assert statuses(again.stdout)["steps"] == ["computed"], again.stdout
        assert_same_as_reference(finished, ref)
    else:
        assert statuses(again.stdout)["steps"] in (["computed"], ["resumed"]), again.stdout


def test_damaged_whole_store_is_rebuilt(finished, tmp_path, ref, caplog):
    (path,) = glob.glob(str(finished / "store" / "manifolds" / "*.zarr"))
    _damage_delete(_chunk_files(path, "dtheta1")[0])
    with pytest.raises(DamagedStore):
        open_path(path)
    again = _run_here(tmp_path, caplog)
    assert again.returncode == 0, again.stderr[-3000:]
    assert statuses(again.stdout)["manifolds"] == ["computed"]
    assert_same_as_reference(finished, ref)


def test_damaged_done_tile_of_partial_store_is_recomputed(finished, tmp_path, ref, caplog):
    path = _steps_path(finished)
    g = zarr.open_group(path, mode="r+", zarr_format=2)
    g.attrs["complete"] = False  # as if killed before completion ...
    zarr.consolidate_metadata(path, zarr_format=2)
    _damage_delete(_chunk_files(path, "steps")[3])  # ... and a finished tile lost a chunk
    again = _run_here(tmp_path, caplog)
    assert again.returncode == 0, again.stderr[-3000:]
    assert statuses(again.stdout)["steps"] == ["resumed"]
    assert_same_as_reference(finished, ref)


@pytest.mark.parametrize(
    "attr, value",
    [("cache_key", "0" * 64), ("schema_version", 1), ("code_version", "0" * 16), ("complete", "yes")],
)
def test_foreign_or_old_store_at_the_path_is_never_trusted(attr, value, finished, tmp_path, ref, caplog):
    path = _steps_path(finished)
    g = zarr.open_group(path, mode="r+", zarr_format=2)
    g.attrs[attr] = value
    zarr.consolidate_metadata(path, zarr_format=2)
    if attr in ("schema_version", "complete"):
        with pytest.raises(IncompleteStore):
            open_path(path)
    again = _run_here(tmp_path, caplog)
    assert again.returncode == 0, again.stderr[-3000:]
    assert statuses(again.stdout)["steps"] in (["computed"], ["resumed"])
    assert_same_as_reference(finished, ref)


def test_store_of_older_code_version_is_not_read(tmp_path, monkeypatch, caplog):
    """Another code version is another key: another path, never opened for this code."""
    import pipeline.store.keys as cache
    from pipeline.engine import Executor, Runner, stage_path
    from pipeline.results import compose

    monkeypatch.chdir(tmp_path)
    cfg = compose(["grid=smoke", "steps.n_max=20", "steps.basin_check=5", "steps.capture=false"], gamma=0.011)
    real = cache.code_version
    monkeypatch.setattr(cache, "code_version", lambda *files: "0ld" + real(*files)[3:])
    ex = Executor("", 2, progress=False)
    try:
        old = Runner(ex).ensure("steps", cfg)
        monkeypatch.setattr(cache, "code_version", real)
        assert stage_path("steps", cfg) != old.path
        with pytest.raises(IncompleteStore, match="no store"):
            open_path(stage_path("steps", cfg))
        new = Runner(ex).ensure("steps", cfg)
    finally:
        ex.close()
    assert new.status == "computed" and new.path != old.path


# ---- a full disk -----------------------------------------------------------------------------------


def test_enospc_one_line_exit_2_then_resume(tmp_path, ref):
    full = _run(tmp_path, env={faults.ENOSPC_ENV: "5"})
    assert full.returncode == 2, (full.returncode, full.stderr[-2000:])
    lines = [ln for ln in full.stderr.splitlines() if ln.strip() and "%|" not in ln and "[" not in ln[:2]]
    assert any("ENOSPC" in ln for ln in lines) and "Traceback" not in full.stderr, full.stderr[-2000:]
    assert_nothing_wrong_trusted(tmp_path / "run", ref)
    _rerun_resumes(tmp_path, ref)


def _in_a_small_tmpfs(tmp_path, args):
    """Run ``python -m pipeline *args output.root=<mnt>`` twice in a private mount namespace
    (``unshare -m`` for root, ``unshare -rm`` -- a user namespace -- for anyone else), ``<mnt>`` a
    160 KiB tmpfs for the first run and grown to 16 MiB for the second; ``<mnt>`` is copied out after
    each run (``after_full``, ``after_resume``), since the mount vanishes with the namespace.
    Returns ``{run: (returncode, stdout, stderr)}``, or None when no namespace or tmpfs can be had."""
    mnt = tmp_path / "mnt"
    mnt.mkdir()
    env = dict(os.environ)
    env.setdefault("NUMBA_CACHE_DIR", str(tmp_path / ".numba_cache"))
    env["MPLBACKEND"] = "Agg"
    lines = ["set -u", f"mount -t tmpfs -o size=160k tmpfs {mnt} || exit 97"]
    for name, size in (("full", None), ("resume", "16m")):
        if size:
            lines.append(f"mount -t tmpfs -o remount,size={size} tmpfs {mnt} || exit 98")
        cmd = shlex.join([sys.executable, "-m", "pipeline", *args, f"output.root={mnt}"])
        log = tmp_path / name
        lines.append(f"{cmd} >{log}.out 2>{log}.err; echo $? >{log}.rc")
        lines.append(f"cp -a {mnt} {tmp_path / ('after_' + name)}")
    ns = ["unshare", "-m"] if os.geteuid() == 0 else ["unshare", "-r", "-m"]
    try:
        res = subprocess.run([*ns, "sh", "-c", "\n".join(lines)], cwd=tmp_path, env=env, timeout=600)
    except FileNotFoundError:
        return None
    if res.returncode != 0:  # 97/98: no tmpfs; anything else: no namespace (unshare refused)
        return None
    return {
        name: (
            int((tmp_path / f"{name}.rc").read_text()),
            *((tmp_path / f"{name}.{e}").read_text() for e in ("out", "err")),
        )
        for name in ("full", "resume")
    }


def test_real_full_disk(tmp_path, ref):
    """A real ENOSPC: output.root on a 160 KiB tmpfs, in a private mount namespace so that root and
    non-root users both run it (unshare -m / unshare -rm): exit 2 with one ``storage error`` line
    naming ENOSPC, no traceback, nothing wrong trusted; then the disk grows and the rerun ends with
    stores equal to a clean run's. (Where neither namespace is allowed it is skipped, and
    test_enospc_one_line_exit_2_then_resume covers the same path through the fault hook.)"""
    out = _in_a_small_tmpfs(tmp_path, ARGS)
    if out is None:
        pytest.skip("no mount namespace with a tmpfs here (unshare -m / -rm refused)")
    rc, stdout, stderr = out["full"]
    assert rc == 2, (rc, stderr[-2000:], stdout[-500:])
    lines = [ln for ln in stderr.splitlines() if ln.startswith("storage error")]
    assert len(lines) == 1 and "ENOSPC" in lines[0] and "Traceback" not in stderr, stderr[-2000:]
    assert_nothing_wrong_trusted(tmp_path / "after_full", ref)
    rc, stdout, stderr = out["resume"]
    assert rc == 0, stderr[-3000:]
    assert_same_as_reference(tmp_path / "after_resume", ref)


# ---- a dask worker killed mid-run ---------------------------------------------------------------------


@pytest.mark.slow
@pytest.mark.cluster
def test_worker_sigkilled_mid_run(tmp_path, ref):
    """Scheduler + 2 workers on 127.0.0.1 (no nanny); one worker is SIGKILLed while tiles run: dask
    reruns its tasks on the other, no tile is lost, and the store equals the local run's."""
    env = _worker_env(tmp_path, 0.4)
    with local_cluster(
        tmp_path, n_workers=2, nthreads=1, nanny=False, env=env, memory_limit="1GiB", idle_timeout=120
    ) as (address, workers):
        run = _popen([*ARGS, f"dask.address={address}", "output.root=run"], tmp_path, env)
        path = None
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and run.poll() is None:  # wait for a few tiles, then kill
            found = glob.glob(str(tmp_path / "run" / "store" / "steps" / "*.zarr"))
            if found and os.path.exists(os.path.join(found[0], "done", ".zarray")):
                path = found[0]
                try:
                    if store.done_mask(path).sum() >= 3:
                        break
                except Exception:
                    pass
            time.sleep(0.05)
        assert path is not None and run.poll() is None, "the run ended before a worker could be killed"
        workers[0].send_signal(signal.SIGKILL)
        workers[0].wait(timeout=10)
        out, err = run.communicate(timeout=240)
        assert run.returncode == 0, err[-3000:]
        assert statuses(out)["steps"] == ["computed"]
    assert_same_as_reference(tmp_path / "run", ref)
