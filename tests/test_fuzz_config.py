"""Fuzzing the config layer: no override produces anything but a valid config or one ConfigError line.

In-process: hypothesis over override strings fed to :func:`pipeline.cli.check` (Hydra's compose API
plus :func:`pipeline.config.validate`, what the CLI runs). Through the real CLI: a handful of hostile
overrides in subprocesses give one line on stderr, exit status 2, no traceback and no store.
"""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from omegaconf import OmegaConf

from pipeline.cli import check
from pipeline.config import Config, ConfigError
from pipeline.testing import run_cli


def _leaves(node, prefix=""):
    out = []
    for k, v in node.items():
        if isinstance(v, dict):
            out += _leaves(v, f"{prefix}{k}.")
        else:
            out.append(f"{prefix}{k}")
    return out


KEYS = _leaves(OmegaConf.to_container(OmegaConf.structured(Config)))

_numbers = st.one_of(
    st.integers(-(10**6), 10**6),
    st.sampled_from([0, 1, -1, 2, 16, 32, 32767, 32768, 2**31, 2**63, 10**30]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["nan", "inf", "-inf", "1e400", "-1e-400", "1" + "0" * 400, "0x10", "1_000", ".5"]),
)
_scalars = st.one_of(
    _numbers.map(str),
    st.sampled_from(
        [
            "",
            "null",
            "true",
            "false",
            "abc",
            "'quoted'",
            "rotated",
            "section",
            "smoke",
            "steps",
            "${gamma}",
            "${oc.env:NOPE_WALKBASIN}",
            "${nope}",
            "${oc.decode:'[1,2]'}",
            "/proc/x",
            "s3://b/k",
            "tcp://127.0.0.1:9",
            "a" * 300,
            "{a: 1}",
        ]
    ),
    st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=12),
)
_values = st.one_of(
    _scalars,
    st.lists(_numbers.map(str), max_size=4).map(lambda xs: "[" + ",".join(xs) + "]"),
    st.lists(_scalars, max_size=3).map(lambda xs: "[" + ",".join(xs) + "]"),
)
_prefix = st.sampled_from(["", "", "", "+", "++", "~"])
_key = st.one_of(
    st.sampled_from(KEYS), st.sampled_from(["grid", "dask", "foo", "grid.colour", "hydra.job.chdir"])
)
_override = st.builds(lambda p, k, v: f"{p}{k}" if p == "~" else f"{p}{k}={v}", _prefix, _key, _values)
_group = st.sampled_from(["grid=smoke", "grid=nope", "dask=local", "dask=distributed", "+experiment=smoke"])


@pytest.fixture(scope="module")
def cwd(tmp_path_factory):
    d = tmp_path_factory.mktemp("fuzzcwd")
    old = os.getcwd()
    os.chdir(d)
    try:
        yield d
    finally:
        os.chdir(old)


def _assert_clean(overrides, cwd):
    before = sorted(os.listdir(cwd))
    try:
        check(overrides)
    except ConfigError as exc:
        msg = str(exc)
        assert msg.startswith("config error: ") and "\n" not in msg and len(msg) < 5000, msg
    # Anything else (TypeError, KeyError, OverflowError, ...) fails the test with its traceback.
    assert sorted(os.listdir(cwd)) == before, "validation wrote something"


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.one_of(_override, _group), min_size=1, max_size=3))
def test_fuzz_overrides_in_process(cwd, overrides):
    _assert_clean(overrides, cwd)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.sampled_from(KEYS), _values)
def test_fuzz_every_key(cwd, key, value):
    _assert_clean(["grid=smoke", f"{key}={value}"], cwd)


@pytest.mark.parametrize(
    "overrides",
    [
        ["gamma=" + "1" * 400],
        ["~gamma"],
        ["grid.shape=[65536,65536]"],
        ["grid.chunk=[1,1]", "grid.shape=[512,512]"],
        ["integrator.tol=1e400"],
        ["output.root=" + "x" * 300],
        ["output.root="],
        ["task=crisis", "sweep.lifetime_offsets=[0.5]"],
        ["figures.only=[nope]"],
        ["task=terrain", "terrain.sigmas=[0.002,0.002]"],
        ["task=terrain", "terrain.sigmas=[]"],
        ["output.root=/"],
        ["hydra.run.dir=/"],
        ["gamma=${oc.env:NOPE_WALKBASIN}"],
        ["attractor.seed=" + "9" * 30],
    ],
)
def test_hostile_values_are_config_errors(cwd, overrides):
    with pytest.raises(ConfigError):
        check(["grid=smoke", *overrides])


CLI_BAD = [
    ["gamma=" + "1" * 400],
    ["~gamma"],
    ["grid.shape=[65536,65536]"],
    ["integrator.t_max=1e9"],
    ["output.root=" + "y" * 300],
    ["gamma=${oc.env:NOPE_WALKBASIN}"],
    ["task=crisis", "sweep.lifetime_offsets=[0.5]"],
    ["grid.u=[0.0,nan]"],
    ["output.root=/"],
]


@pytest.mark.parametrize("args", CLI_BAD, ids=[" ".join(a)[:40] for a in CLI_BAD])
def test_cli_hostile_input_one_line_exit_2(args, tmp_path):
    res = run_cli(["grid=smoke", *args], tmp_path, timeout=60)
    assert res.returncode == 2, (res.returncode, res.stderr[-2000:])
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in res.stderr, res.stderr[-2000:]
    assert not (tmp_path / "outputs" / "store").exists()
