"""Hostile input to the pipeline (issue 33) and the CLI as a new user meets it (issue 34).

Each refusal is one line on stderr, exit status 2, and nothing written: not the output root, not
Hydra's run directory, not the file-system root. A check of a section that no store of the task
reads does not refuse. A lock breaker's guard file left by a SIGKILL is removed by the next run.
"""

from __future__ import annotations

import fcntl
import os
import select
import signal
import socket
import subprocess
import sys

import pytest

from pipeline import store
from pipeline.cli import check
from pipeline.config import ConfigError, compose_plain, load_grid
from pipeline.config.grids import grid_label
from pipeline.config.help import COMMON_KEYS
from pipeline.config.keys import known_keys
from pipeline.config.validate import schema_fields
from pipeline.stages import STAGES
from pipeline.tasks import basin, crisis, plan, read_sections, store_label, unused_line
from pipeline.testing import run_cli, statuses


def _tree(path) -> list[str]:
    """Every file and directory under ``path`` (but numba's cache, where run_cli puts it)."""
    out = []
    for d, dirs, files in os.walk(path):
        dirs[:] = [x for x in dirs if x != ".numba_cache"]
        out += [os.path.relpath(os.path.join(d, x), path) for x in dirs + files]
    return sorted(out)


def _refused(tmp_path, args, needle):
    """One line naming ``needle``, exit 2, and no file anywhere under ``tmp_path`` (the command's
    directory, where the default output root and Hydra's run directories are)."""
    before = _tree(tmp_path)
    res = run_cli(args, tmp_path, timeout=120)
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert res.returncode == 2, (res.returncode, res.stderr[-2000:])
    assert len(lines) == 1 and needle in lines[0], res.stderr[-2000:]
    assert "Traceback" not in res.stderr + res.stdout
    assert _tree(tmp_path) == before, "something was written before the refusal"
    return lines[0]


# ---- lists whose elements name a store, a coordinate or a file: no element twice ------------------


def test_a_repeated_slope_spread_is_refused_before_anything_is_written(tmp_path):
    line = _refused(
        tmp_path, ["task=terrain", "terrain=smoke", "terrain.sigmas=[0.003,0.002,0.002]"], "sigmas"
    )
    assert "0.002 is given twice" in line


@pytest.mark.parametrize(
    "overrides, key",
    [
        (["task=terrain", "terrain.sigmas=[0.002,2e-3]"], "terrain.sigmas"),  # one number, two spellings
        (["stages=[steps,steps]"], "stages"),
        (["task=metrics-table", "experiment.gammas=[0.011,0.016,0.011]"], "experiment.gammas"),
        (["+experiment=paper", "experiment.grids=[section,section]"], "experiment.grids"),
        (["task=figures", "figures.formats=[png,png]"], "figures.formats"),
        (["task=figures", "figures.only=[fig03_manifolds,fig03_manifolds]"], "figures.only"),
        (["task=crisis", "sweep.lifetime_offsets=[1e-4,1e-4]"], "sweep.lifetime_offsets"),
        (["task=crisis", "sweep.distance_gammas=[0.019,0.019]"], "sweep.distance_gammas"),
    ],
)
def test_every_list_of_distinct_things_refuses_a_repeat(tmp_path, monkeypatch, overrides, key):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError, match=rf"^config error: {key} .*given twice") as err:
        check(["grid=smoke", *overrides])
    assert "\n" not in str(err.value)
    assert os.listdir(tmp_path) == []


def test_a_sweep_that_runs_one_job_twice_is_refused(tmp_path):
    # 0.016 and 0.0160 are one slope: the same config, the same stores, a second run for nothing
    line = _refused(tmp_path, ["grid=smoke", "gamma=0.016,0.0160", "--multirun"], "the sweep")
    assert "gamma=0.016 twice" in line
    line = _refused(tmp_path, ["grid=smoke", "gamma=0.016,0.019", "grid.refine=1,1", "--multirun"], "twice")
    assert "grid.refine=1" in line
    # two spellings Hydra keeps apart, one config: the same stores
    args = ["grid=smoke,default", "grid.shape=[32,32]", "grid.chunk=[16,16]", "--multirun"]
    assert "are the same run" in _refused(tmp_path, args, "the sweep's jobs")


# ---- directories: never the file-system root, never a file ------------------------------------------


@pytest.mark.parametrize(
    "args, key",
    [
        (["output.root=/"], "output.root"),
        (["output.root=file:///"], "output.root"),
        (["output.root=/tmp/.."], "output.root"),
        (["hydra.run.dir=/"], "hydra.run.dir"),
        (["hydra.sweep.dir=/", "gamma=0.016,0.019", "--multirun"], "hydra.sweep.dir"),
    ],
)
def test_the_file_system_root_is_refused(tmp_path, args, key):
    before = sorted(os.listdir("/"))
    line = _refused(tmp_path, ["grid=smoke", *args], key)
    assert "file-system root" in line
    assert sorted(os.listdir("/")) == before


@pytest.mark.parametrize("key", ["output.root", "hydra.run.dir"])
def test_a_directory_that_is_an_existing_file_is_refused(tmp_path, key):
    (tmp_path / "afile").write_text("x\n")
    _refused(tmp_path, ["grid=smoke", f"{key}={tmp_path / 'afile'}"], key)
    assert (tmp_path / "afile").read_text() == "x\n"


# ---- the checks of what runs, only ------------------------------------------------------------------


def test_a_section_no_store_of_the_task_reads_is_not_checked(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    tiny = ["grid.shape=[1,1]", "grid.chunk=[1,1]"]
    check([*tiny, "stages=[steps]"])  # metrics.entropy_box's bound min(grid.shape) binds metrics only
    with pytest.raises(ConfigError, match="metrics.entropy_box"):
        check(tiny)  # every stage: metrics runs
    check(["grid=smoke", "sweep.n_gamma=1", "terrain.walkers=0", "stages=[steps,attractor]"])
    with pytest.raises(ConfigError, match="sweep.n_gamma"):
        check(["grid=smoke", "task=crisis", "sweep.n_gamma=1"])
    with pytest.raises(ConfigError, match="terrain.walkers"):
        check(["grid=smoke", "task=terrain", "terrain.walkers=0"])
    # the run keys are checked whatever the task
    with pytest.raises(ConfigError, match="figures.dpi"):
        check(["grid=smoke", "figures.dpi=1"])
    assert os.listdir(tmp_path) == []


def test_an_unread_section_is_named_before_the_run_as_not_used(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    ov = ["grid.shape=[1,1]", "grid.chunk=[1,1]", "stages=[steps]", "metrics.entropy_box=8"]
    line = unused_line(compose_plain(ov, sections=read_sections), ov)
    assert line.startswith("not used by task=basin: metrics.entropy_box=8")


# ---- a lock breaker's guard file --------------------------------------------------------------------


def _dead_pid() -> int:
    return int(
        subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True).stdout
    )


def test_breaking_a_stale_lock_leaves_no_guard_file(tmp_path):
    path = str(tmp_path / "s.zarr")
    (tmp_path / "s.zarr.lock").write_text(f"{socket.gethostname()} {_dead_pid()}")
    with store.lock(path, timeout=5, poll=0.01):
        pass
    assert os.listdir(tmp_path) == []


def test_a_guard_file_left_by_a_sigkill_is_removed_unless_held(tmp_path):
    path = str(tmp_path / "s.zarr")
    guard = tmp_path / "s.zarr.lock.break"
    guard.touch()  # a breaker SIGKILLed while it held its turn
    store.clear_stale_lock(path)
    assert not guard.exists()
    guard.touch()
    with store.lock(path, timeout=5, poll=0.01):
        assert not guard.exists()
    # a breaker holding its turn right now keeps its file (another open file, another flock)
    guard.touch()
    with open(guard) as held:
        fcntl.flock(held, fcntl.LOCK_EX)
        store.clear_stale_lock(path)
        assert guard.exists()
    store.clear_stale_lock(path)
    assert not guard.exists()


def test_the_next_run_removes_a_stale_guard_and_lock_and_works(tmp_path):
    args = ["grid=smoke", "grid.shape=[2,2]", "grid.chunk=[1,1]", "stages=[steps]", "steps.capture=false"]
    args += ["steps.n_max=5", "steps.basin_check=2", f"output.root={tmp_path}/out"]
    first = run_cli(args, tmp_path)
    assert first.returncode == 0, first.stderr[-2000:]
    (zarr,) = (tmp_path / "out" / "store" / "steps").glob("*.zarr")
    broken = [f"{zarr}.lock.break", f"{zarr}.lock"]
    open(broken[0], "w").close()
    with open(broken[1], "w") as f:
        f.write(f"{socket.gethostname()} {_dead_pid()}")
    again = run_cli(args, tmp_path)
    assert again.returncode == 0, again.stderr[-2000:]
    assert statuses(again.stdout)["steps"] == ["cached"]
    assert [p for p in broken if os.path.exists(p)] == []


# ---- what the CLI tells a new user (issue 34) -------------------------------------------------------


def test_experiment_without_plus_says_how_to_write_it(tmp_path):
    line = _refused(tmp_path, ["experiment=paper"], "+experiment=paper")
    assert "unknown" not in line and "allowed" not in line
    line = _refused(tmp_path, ["experiment=papr"], "+experiment=NAME")
    assert "did you mean 'paper'" in line


def test_an_unused_grid_is_named_before_a_crisis_run_starts(tmp_path):
    """``task=crisis grid=smoke``: the sweep reads no grid of the user's; the line comes first, with
    the quick form, before any store is made (the run is stopped then)."""
    env = dict(os.environ, MPLBACKEND="Agg")
    env.setdefault("NUMBA_CACHE_DIR", str(tmp_path / "nb"))
    cmd = [sys.executable, "-m", "pipeline", "task=crisis", "grid=smoke", f"output.root={tmp_path}/out"]
    proc = subprocess.Popen(cmd, cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    try:
        ready, _, _ = select.select([proc.stdout], [], [], 120)
        first = proc.stdout.readline().decode() if ready else ""
        made = list((tmp_path / "out").glob("store/*/*.zarr"))
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert first.startswith("not used by task=crisis: grid=smoke"), first
    assert "+experiment=smoke task=crisis" in first
    assert [p for p in made if (p / ".zattrs").exists() and "complete" in (p / ".zattrs").read_text()] == []


def test_the_quick_crisis_is_a_small_sweep_that_reads_everything_it_is_given(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    ov = ["+experiment=smoke", "task=crisis"]
    cfg = compose_plain(ov)
    check(ov)
    assert cfg["task"] == "crisis" and cfg["sweep"]["n_gamma"] <= 8
    assert unused_line(cfg, ov) is None
    assert [s for s, _ in plan(cfg)][-1] == "sweep"


class _Recorder:
    """A runner that records what a task ensures (inputs first, as Runner.ensure) and computes nothing."""

    def __init__(self):
        self.jobs = []

    def ensure(self, stage, cfg):
        for name, c in STAGES[stage].inputs(cfg).values():
            self.ensure(name, c)
        self.jobs.append((stage, cfg))


@pytest.mark.parametrize(
    "overrides",
    [["grid=smoke"], ["task=crisis"], ["stages=[metrics]", "experiment.gammas=[0.011,0.016]"]],
)
def test_the_plan_is_what_the_task_ensures(tmp_path, monkeypatch, overrides):
    monkeypatch.chdir(tmp_path)
    cfg = compose_plain(overrides)
    rec = _Recorder()
    if cfg["task"] == "basin":
        basin(rec, cfg)
    else:
        crisis(rec, cfg)
    assert plan(cfg) == rec.jobs


def test_each_store_is_labelled_with_its_grid(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cfg = compose_plain(["+experiment=paper", "grid=smoke"])
    section = dict(cfg, grid=load_grid("section"))
    assert store_label("steps", section) == "section 2048x2048"
    assert store_label("metrics", dict(cfg, grid=load_grid("zoom_fig05b"))) == "zoom_fig05b 1024x1024"
    assert store_label("contact", cfg) == "rotated 32x32"  # grid=smoke itself
    assert store_label("preimage", cfg) == "heelstrike 32x32"  # the smoke tiling reaches T^-1(D)
    assert store_label("attractor", cfg) == ""
    assert store_label("sweep", cfg).startswith(f"{cfg['sweep']['n_gamma']} slopes in [")
    assert store_label("terrain_map", cfg) == "rotated 256x256"
    odd = dict(load_grid("smoke"), u=[-0.03, 0.01])
    assert grid_label(odd) == "rotated window 32x32"
    # the paper's figure task labels every store of its plan by a grid or by what it is
    labels = {(s, store_label(s, c)) for s, c in plan(cfg)}
    assert {lab for s, lab in labels if s == "steps"} >= {"rotated 32x32", "section 32x32", "fig07 32x32"}


def test_help_is_a_page_not_the_config(tmp_path):
    res = run_cli(["--help"], tmp_path, timeout=60)
    assert res.returncode == 0, res.stderr
    out = res.stdout
    assert len(out.splitlines()) <= 60, len(out.splitlines())
    assert "--cfg job" in out and "+experiment=smoke task=crisis" in out
    keys = {dotted for dotted, _, _ in schema_fields()}
    assert set(COMMON_KEYS) <= keys
    for key in COMMON_KEYS:
        assert f"  {key} " in out, key
    for group in ("grid", "dask", "terrain", "experiment"):
        assert f"  {group}: " in out
    assert "  u:" not in out and "integrator" not in out  # no config dump
    assert set(known_keys()) >= {k.split(".")[0] for k in COMMON_KEYS}
    assert os.listdir(tmp_path) == []
