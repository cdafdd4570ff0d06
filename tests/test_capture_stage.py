"""The steps stage with early capture (steps.capture) and boundary refinement (grid.refine), in process
on the smoke grid: same steps/fall/in_basin as the plain rule, keys, attrs, the attractor input."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
import xarray as xr

from pipeline.engine import Executor, Runner, stage_key, stage_path
from pipeline.results import compose


def _steps(tmp_path, *overrides):
    cfg = compose(["grid=smoke", f"output.root={tmp_path}", *overrides])
    ex = Executor("", 2, progress=False)
    try:
        res = Runner(ex).ensure("steps", cfg)
    finally:
        ex.close()
    return cfg, xr.open_zarr(res.path).load()


@pytest.fixture(scope="module")
def plain(tmp_path_factory):
    return _steps(tmp_path_factory.mktemp("capture"), "steps.capture=false")


def test_capture_on_and_off_agree_and_keys_differ(tmp_path, plain):
    cfg_off, off = plain
    cfg_on, on = _steps(tmp_path)
    for name in ("steps", "fall", "in_basin", "survived_check"):
        np.testing.assert_array_equal(on[name].values, off[name].values)
    b = on["in_basin"].values
    np.testing.assert_array_equal(on["theta1_end"].values[~b], off["theta1_end"].values[~b])
    np.testing.assert_allclose(on["theta1_end"].values[b], off["theta1_end"].values[b], rtol=0, atol=1e-12)
    assert stage_key("steps", cfg_on) != stage_key("steps", cfg_off)
    # attr inputs is JSON: label -> file name of the store read (the attractor store, with capture)
    att_name = os.path.basename(stage_path("attractor", cfg_on))
    assert json.loads(on.attrs["inputs"]) == {"attractor": att_name} and json.loads(off.attrs["inputs"]) == {}
    assert on.attrs["capture"] is True and on.attrs["capture_radius"] > 0
    assert on.attrs["capture_period"] == len(on.attrs["capture_orbit_theta1"]) >= 1
    assert on.attrs["capture_kind"] == "orbit" and off.attrs["capture_kind"] == "none"
    assert on.attrs["capture_region"] == "ellipse" and 0 < on.attrs["capture_horizon"] < 200
    assert len(on.attrs["capture_region_bases"]) == 4 * len(on.attrs["capture_region_radii"]) >= 4
    assert off.attrs["capture"] is False and off.attrs["capture_radius"] == 0.0
    assert on["computed"].values.all() and off["computed"].values.all()
    # the capture scale enters the key, the refinement margin only when refinement is on
    other = compose(["grid=smoke", "steps.capture_scale=1e-7"])
    assert stage_key("steps", other) != stage_key("steps", cfg_on)
    assert stage_key("steps", compose(["grid=smoke", "grid.refine_margin=3"])) == stage_key(
        "steps", compose(["grid=smoke"])
    )


def test_the_ball_region_agrees_too(tmp_path, plain):
    _, off = plain
    _, ball = _steps(tmp_path, "steps.capture_region=ball")
    assert ball.attrs["capture_region"] == "ball" and ball.attrs["capture_region_radii"] == []
    assert ball.attrs["capture_horizon"] == 0 and ball.attrs["capture_radius"] > 0
    for name in ("steps", "fall", "in_basin"):
        np.testing.assert_array_equal(ball[name].values, off[name].values)


def test_capture_at_a_chaotic_attractor_uses_its_samples(tmp_path):
    # gamma 0.019: no stable periodic orbit, so the balls are around the attractor store's samples
    gamma = ["gamma=0.019", "grid.u=[0.0,0.014]", "grid.v=[0.465,0.53]"]  # around the attractor
    _, off = _steps(tmp_path, *gamma, "steps.capture=false")
    _, on = _steps(tmp_path, *gamma)
    a = on.attrs
    assert a["capture_kind"] == "samples" and a["capture_period"] == 0 and a["capture_orbit_theta1"] == []
    assert a["capture_radius"] == a["capture_sample_radius"] == 1e-6 and a["capture_samples"] == 20000
    assert "not exact" in a["capture_rule"].lower()
    b = off["in_basin"].values
    assert 0.02 < b.mean() < 0.98
    for name in ("steps", "fall", "in_basin"):
        np.testing.assert_array_equal(on[name].values, off[name].values)
    np.testing.assert_array_equal(on["theta1_end"].values[~b], off["theta1_end"].values[~b])
    # a zero radius turns it off: the plain rule's store, bit for bit
    _, zero = _steps(tmp_path, *gamma, "steps.capture_sample_radius=0")
    assert zero.attrs["capture_kind"] == "none"
    for name in ("steps", "fall", "theta1_end", "dtheta1_end"):
        np.testing.assert_array_equal(zero[name].values, off[name].values)


def test_refined_store_with_a_covering_margin_equals_the_full_one(tmp_path, plain):
    _, off = plain
    _, ref = _steps(tmp_path, "steps.capture=false", "grid.refine=2", "grid.refine_margin=20")
    assert ref["computed"].values.all() and ref.attrs["refine"] == 2
    for name in ("steps", "fall", "in_basin", "theta1_end", "dtheta1_end"):
        np.testing.assert_array_equal(ref[name].values, off[name].values)


def test_refined_store_default_margin(tmp_path, plain):
    _, off = plain
    _, ref = _steps(tmp_path, "steps.capture=false", "grid.refine=2")
    c = ref["computed"].values
    assert not c.all() and ref.attrs["refine_margin"] == 1
    for name in ("steps", "fall", "in_basin"):
        np.testing.assert_array_equal(ref[name].values, off[name].values)
    np.testing.assert_array_equal(ref["theta1_end"].values[c], off["theta1_end"].values[c])


def test_refined_store_with_an_audit(tmp_path, plain):
    from walker.refine import audit_summary

    cfg_off, off = plain
    cfg, ref = _steps(
        tmp_path, "steps.capture=false", "grid.refine=4", "grid.refine_margin=0", "grid.refine_audit=0.2"
    )
    a = ref["refine_audit"].values
    assert ref.attrs["refine_audit"] == 0.2 and "audit_rule" in ref.attrs and a.dtype == np.int8
    drawn = a > 0
    assert 0 < drawn.mean() < 0.2 and ref["computed"].values[drawn].all()
    for name in ("steps", "fall", "theta1_end"):
        np.testing.assert_array_equal(ref[name].values[drawn], off[name].values[drawn])
    summary = audit_summary(a, ref.attrs["refine_audit"])
    assert summary.drawn == drawn.sum() and summary.wrong == np.count_nonzero(a == 2)
    # the audit enters the key only when refinement is on; without it there is no such variable
    plain_ref = compose(["grid=smoke", "steps.capture=false", "grid.refine=4", "grid.refine_margin=0"])
    assert stage_key("steps", cfg) != stage_key("steps", plain_ref)
    assert stage_key("steps", compose(["grid=smoke", "steps.capture=false", "grid.refine_audit=0.2"])) == (
        stage_key("steps", cfg_off)
    )
    assert "refine_audit" not in off and off.attrs["refine_audit"] == 0.0


@pytest.mark.parametrize(
    "override, key",
    [
        ("steps.capture_scale=1e-2", "steps.capture_scale"),
        ("steps.capture_scale=0", "steps.capture_scale"),
        ("steps.capture_sample_radius=-1e-6", "steps.capture_sample_radius"),
        ("steps.capture_region=disk", "steps.capture_region"),
        ("steps.capture_sample_radius=0.01", "steps.capture_sample_radius"),
        ("grid.refine=3", "grid.refine"),  # does not divide the smoke chunk [16, 16]
        ("grid.refine=0", "grid.refine"),
        ("grid.refine_margin=-1", "grid.refine_margin"),
        ("grid.refine_audit=1.5", "grid.refine_audit"),
        ("grid.refine_audit=-0.1", "grid.refine_audit"),
        ("metrics.entropy_box=1", "metrics.entropy_box"),
        ("metrics.n_preimages=500", "metrics.n_preimages"),
        ("metrics.alpha_fit=largest", "metrics.alpha_fit"),
        ("metrics.alpha_tol=0", "metrics.alpha_tol"),
        ("metrics.alpha_tol=1.5", "metrics.alpha_tol"),
        ("metrics.alpha_tol=nan", "metrics.alpha_tol"),
    ],
)
def test_new_keys_are_range_checked(override, key):
    from pipeline.config import ConfigError

    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        compose(["grid=smoke", override])
