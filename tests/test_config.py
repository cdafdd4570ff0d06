"""Config schema and range checks: every bad input is one line naming the key, exit 2, nothing written."""

from __future__ import annotations

import os

import pytest
from omegaconf import OmegaConf

from pipeline.cli import flags_first
from pipeline.config import TASKS, Config, ConfigError, validate
from pipeline.testing import run_cli


def _cfg(**dotted):
    cfg = OmegaConf.structured(Config)
    for k, v in dotted.items():
        OmegaConf.update(cfg, k.replace("__", "."), v, force_add=False)
    return cfg


def test_defaults_are_valid(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    validate(_cfg())


@pytest.mark.parametrize(
    "key, value, needle",
    [
        ("gamma", 0.0, "gamma"),
        ("gamma", 0.1, "gamma"),
        ("gamma", float("nan"), "gamma"),
        ("gamma", float("inf"), "gamma"),
        ("grid.frame", "polar", "grid.frame"),
        ("grid.u", [0.02, -0.04], "grid.u"),
        ("grid.v", [0.5, 0.5], "grid.v"),
        ("grid.u", [0.0], "grid.u"),
        ("grid.shape", [0, 32], "grid.shape"),
        ("grid.chunk", [-1, 16], "grid.chunk"),
        ("grid.chunk", [64, 16], "grid.chunk"),
        ("grid.chunk", [10, 16], "grid.chunk"),
        ("steps.n_max", 0, "steps.n_max"),
        ("steps.basin_check", 200, "steps.basin_check"),
        ("integrator.order", 1, "integrator.order"),
        ("integrator.tol", -1e-16, "integrator.tol"),
        ("integrator.t_max", float("nan"), "integrator.t_max"),
        ("task", "dance", "task"),
        ("stages", ["steps", "nope"], "stages"),
        ("experiment.grids", ["nope"], "experiment.grids"),
        ("dask.address", "localhost:8786", "dask.address"),
        ("output.root", "s3://bucket/walkbasin", "output.root"),
    ],
)
def test_validate_rejects(key, value, needle, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cfg = _cfg(grid__shape=[32, 32], grid__chunk=[16, 16])
    OmegaConf.update(cfg, key, value)
    with pytest.raises(ConfigError) as err:
        validate(cfg)
    msg = str(err.value)
    assert needle in msg and "must be" in msg and "\n" not in msg


def test_section_frame_needs_positive_theta1(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cfg = _cfg(grid__frame="section", grid__theta1=[-0.1, 1.0])
    with pytest.raises(ConfigError, match="grid.theta1"):
        validate(cfg)


def test_unwritable_output_root_below_a_file(tmp_path):
    """An output root below a regular file can be created by no user, root included: refused with one
    line naming output.root, and nothing is created (this case runs in every environment; the
    read-only-directory case below only where permissions bind)."""
    (tmp_path / "afile").write_text("a file, not a directory\n")
    with pytest.raises(ConfigError, match="output.root") as err:
        validate(_cfg(output__root=str(tmp_path / "afile" / "out")))
    assert "\n" not in str(err.value)
    assert (tmp_path / "afile").read_text() == "a file, not a directory\n"
    assert sorted(os.listdir(tmp_path)) == ["afile"]


def test_unwritable_output_root(tmp_path):
    """An output root inside a read-only directory (for users whom permissions bind: skipped for
    root, covered then by test_unwritable_output_root_below_a_file) is refused naming output.root."""
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        if os.access(ro, os.W_OK):
            pytest.skip("running as a user who can write anywhere (the below-a-file case runs instead)")
        with pytest.raises(ConfigError, match="output.root"):
            validate(_cfg(output__root=str(ro / "out")))
    finally:
        ro.chmod(0o700)


def test_unreachable_dask_address(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError, match="dask.address"):
        validate(_cfg(dask__address="tcp://127.0.0.1:9"))


# ---- the CLI: one line on stderr, exit status 2, no store written --------------------------------

BAD = [
    (["gamma=0.2"], "gamma"),
    (["gamma=nan"], "gamma"),
    (["gamma=abc"], "gamma"),
    (["grid.u=[0.02,-0.04]"], "grid.u"),
    (["grid.shape=[32,32]", "grid.chunk=[10,10]"], "grid.chunk"),
    (["steps.n_max=0"], "steps.n_max"),
    (["steps.basin_check=300"], "steps.basin_check"),
    (["grid.shape=[a,b]"], "grid.shape"),
    (["foo=1"], "foo"),
    (["grid.colour=red"], "grid.colour"),
    (["+bar=1"], "bar"),
    (["grid=nope"], "grid"),
    (["dask.address=tcp://127.0.0.1:9"], "dask.address"),
    (["output.root=/proc/walkbasin"], "output.root"),
    (["--bogus", "gamma=0.016"], "--bogus"),  # Hydra's parser: its usage text, then the error
    (["gamma=0.016", "--cfg"], "--cfg"),
]


@pytest.mark.parametrize("args, key", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_cli_rejects_bad_input(args, key, tmp_path):
    res = run_cli(["grid=smoke", *args], tmp_path, timeout=60)
    _one_line_exit_2(res, key, tmp_path)


def _one_line_exit_2(res, key, tmp_path):
    assert res.returncode == 2, res.stderr
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, res.stderr
    assert key in lines[0] and "Traceback" not in res.stderr
    assert not (tmp_path / "outputs" / "store").exists()


def test_cli_refuses_an_output_root_below_a_file(tmp_path):
    """``output.root=<tmp>/afile/out`` with ``afile`` a regular file: unwritable for every user (root
    too, unlike a chmod'ed directory), so the CLI's one-line refusal is exercised everywhere: exit 2,
    one line naming output.root, no traceback, nothing written."""
    (tmp_path / "afile").write_text("x\n")
    res = run_cli(["grid=smoke", f"output.root={tmp_path / 'afile' / 'out'}"], tmp_path, timeout=60)
    _one_line_exit_2(res, "output.root", tmp_path)
    assert (tmp_path / "afile").read_text() == "x\n"


@pytest.mark.parametrize(
    "args, expected",
    [
        (["a=1", "--multirun", "b=2"], ["--multirun", "a=1", "b=2"]),
        (["a=1", "-m", "b=2", "-c", "job", "c=3"], ["-m", "-c", "job", "a=1", "b=2", "c=3"]),
        (["--config-dir", "d", "a=1"], ["--config-dir", "d", "a=1"]),
        (["a=1", "--info", "defaults", "b=2"], ["--info", "defaults", "a=1", "b=2"]),
        (["a=1", "--info", "b=2"], ["--info", "a=1", "b=2"]),  # --info's value is optional
        (["a=1", "--cfg=job", "b=2"], ["--cfg=job", "a=1", "b=2"]),
        (["a=1", "+b=2", "~c", "-m"], ["-m", "a=1", "+b=2", "~c"]),
        (["a=1", "--multi", "b=2"], ["--multi", "a=1", "b=2"]),  # argparse takes unique prefixes
        (["a=1", "-cjob", "b=2"], ["-cjob", "a=1", "b=2"]),  # and a short option's value attached
        (["a=1", "-cd", "conf", "b=2"], ["-cd", "conf", "a=1", "b=2"]),
        ([], []),
    ],
)
def test_flags_first(args, expected):
    assert flags_first(args) == expected


@pytest.mark.parametrize("args", [["--bogus"], ["a=1", "--cfg"], ["--cfg", "-m"], ["--c"], ["-x"]])
def test_flags_first_rejects_unknown_or_valueless_options(args):
    with pytest.raises(ConfigError, match="option"):
        flags_first(args)


def test_cli_reads_overrides_after_multirun(tmp_path):
    # Hydra alone stops at the second run of overrides ("unrecognized arguments"); the bad value
    # after --multirun must reach validation and get its one line.
    res = run_cli(["grid=smoke", "--multirun", "gamma=0.016", "steps.n_max=0"], tmp_path, timeout=60)
    assert res.returncode == 2, res.stderr
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "steps.n_max" in lines[0], res.stderr
    assert not (tmp_path / "outputs" / "store").exists()


def test_cli_help_names_the_app_and_its_tasks(tmp_path):
    from pipeline.config.help import TASK_HELP

    res = run_cli(["--help"], tmp_path, timeout=60)
    assert res.returncode == 0, res.stderr
    assert res.stdout.startswith("walkbasin:")
    assert "--multirun" in res.stdout
    line = next(ln for ln in res.stdout.splitlines() if ln.startswith("task="))
    listed = [w.split()[0] for w in line[len("task=") :].split("|")]
    assert listed == list(TASKS), line
    assert "basin (default)" in line
    # each task's line is written by hand in pipeline/config/help.py: one for every task there is
    assert list(TASK_HELP) == list(TASKS)
    for task in TASKS:
        assert f"  {task} " in res.stdout, task
    assert "grid: default, " in res.stdout and "(default: default)" in res.stdout  # the groups
    assert "--cfg job" in res.stdout  # where the whole config went


def test_cli_version_names_walkbasin(tmp_path):
    # Hydra's --version prints only "Hydra 1.3.x"; a prefix is an option too (argparse's rule).
    for args in (["--version"], ["gamma=0.016", "--vers"]):
        res = run_cli(args, tmp_path, timeout=60)
        assert res.returncode == 0, res.stderr
        line = res.stdout.strip()
        assert line.startswith("walkbasin ") and "walker source " in line and "zarr " in line, line
        assert "Hydra" not in line
    assert not (tmp_path / "outputs").exists()
