"""The metrics stage: numbers on synthetic grids with known answers, the store on the smoke grid, the
table of task=metrics-table."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr

from pipeline.stages.metrics import summary
from pipeline.tasks.metrics_table import TABLE_COLUMNS, table_rows, write_table
from walker.metrics import grid_metrics


def measure(steps, in_basin, x, y, frame, gamma, m):
    """:func:`walker.metrics.grid_metrics` with the metrics config section ``m``, as a dict."""
    return grid_metrics(steps, in_basin, x, y, frame, gamma, **m)._asdict()


M = {
    "n_bins": 8,
    "n_preimages": 3,
    "n_classes": 2,
    "entropy_box": 8,
    "alpha_fit": "linear",
    "alpha_tol": 0.25,
}


def _grid(n=128):
    x = (np.arange(n) + 0.5) / n  # section frame, unit square
    return x, x.copy()


def test_measure_known_areas_and_smooth_boundary():
    x, y = _grid()
    X, Y = np.meshgrid(x, y)
    steps = np.zeros(X.shape, dtype=np.int16)
    steps[X < 0.75] = 1
    steps[X < 0.5] = 2
    steps[X < 0.25] = 50
    in_b = steps == 50
    r = measure(steps, in_b, x, y, "section", 0.011, M)
    assert math.isclose(r["area_D"], 0.75) and math.isclose(r["area_B"], 0.25)
    assert r["area_D_err"] == 0.0 and r["area_B_err"] == 0.0  # boundaries on even cell edges
    np.testing.assert_allclose(r["area_S"], [0.5, 0.25, 0.25])
    assert abs(r["fit"].alpha - 1.0) < 0.05  # straight boundary: alpha = 1, dimension 1
    assert r["fit_k"][0] >= 1 and len(r["v"]) == M["n_bins"]
    # boundaries inside the entropy boxes: each box sees at most two labels, so S_bb <= ln 2
    shifted = np.roll(steps, 3, axis=1)
    e = measure(shifted, shifted == 50, x, y, "section", 0.011, M)["entropy"]
    assert 0 < e.S_bb <= math.log(2) + 1e-12 and not e.fractal and e.n_boundary_boxes == 4 * 16


def test_measure_fits_alpha_on_the_linear_region_unless_told_every_shift():
    from test_metrics import weierstrass_labels

    lab, dx = weierstrass_labels(0.5, n=1024)
    above = lab.astype(bool)
    in_b = above & ~np.roll(above, 192, axis=0)  # a thin band with fractal edges: f(eps) saturates
    steps = np.where(in_b, 200, 1).astype(np.int16)
    x = np.arange(1024) * dx
    r = measure(steps, in_b, x, x, "section", 0.011, M)
    assert r["fit"].fit_range[1] < r["fit_all"].fit_range[1]  # the saturated shifts are left out
    assert abs(r["fit"].alpha - 0.5) < abs(r["fit_all"].alpha - 0.5)
    k0, k1 = r["fit_k"]
    assert r["fit"].fit_range == pytest.approx((k0 * dx, k1 * dx))
    # its grid-convergence error: the same rule on the every-2nd-point subgrid
    from walker.metrics import uncertainty_exponent

    half = uncertainty_exponent(in_b[::2, ::2], 2 * dx, fit_range="linear")
    assert r["alpha_grid_err"] == abs(r["fit"].alpha - half.alpha) and 0 < r["alpha_grid_err"] < 0.05
    every = measure(steps, in_b, x, x, "section", 0.011, {**M, "alpha_fit": "all"})
    assert every["fit"] is every["fit_all"] and every["fit"].alpha == r["fit_all"].alpha


def test_measure_rotated_frame_halves_areas():
    x, y = _grid(64)
    steps = np.full((64, 64), 50, dtype=np.int16)
    r = measure(steps, steps == 50, x, y, "rotated", 0.011, M)
    assert math.isclose(r["area_B"], 0.5)  # du dv / 2
    assert math.isnan(r["fit"].alpha)  # no boundary: no exponent, not an error
    assert math.isnan(r["alpha_grid_err"])


def test_metrics_store_on_smoke_grid_and_table(tmp_path):
    from pipeline.engine import Executor, Runner
    from pipeline.results import compose

    cfg = compose(["grid=smoke", f"output.root={tmp_path}", "steps.capture=false", "metrics.n_preimages=2"])
    ex = Executor("", 2, progress=False)
    try:
        res = Runner(ex).ensure("metrics", cfg)
    finally:
        ex.close()
    ds = xr.open_zarr(res.path).load()
    for name in (
        "area_D",
        "area_D_err",
        "area_B",
        "area_B_err",
        "alpha",
        "alpha_stderr",
        "alpha_grid_err",
        "alpha_all",
        "alpha_all_stderr",
        "dimension",
        "S_b",
        "S_bb",
    ):
        assert ds[name].ndim == 0 and "units" in ds[name].attrs, name
    assert ds["area_S"].sizes["n"] == 2 and float(ds["area_B"]) <= float(ds["area_S"][-1]) <= float(
        ds["area_D"]
    )
    assert math.isclose(float(ds["dimension"]), 2 - float(ds["alpha"]))
    js = json.loads(open(res.path[: -len(".zarr")] + ".summary.json").read())
    assert math.isclose(js["area_B"], float(ds["area_B"])) and set(js["area_S"]) == {"1", "2"}
    rows = table_rows({0.011: ds})
    assert list(rows[0]) == list(TABLE_COLUMNS) and rows[0]["grid"] == "rotated 32x32"
    csv_path, md_path = write_table(rows, tmp_path / "table")
    assert open(csv_path).readline().strip() == ",".join(TABLE_COLUMNS)
    md = open(md_path).read()
    assert "| 0.011 | rotated 32x32 |" in md
    assert md.rstrip().endswith("| - | - |")  # computed_fraction, audit bound: not refined
    assert summary(ds)["gamma"] == 0.011
    assert "computed_fraction" not in ds  # not refined: nothing to say


def test_metrics_of_a_refined_store_say_what_its_audit_found(tmp_path):
    from pipeline.engine import Executor, Runner
    from pipeline.results import compose
    from walker.refine import audit_summary

    cfg = compose(
        [
            "grid=smoke",
            f"output.root={tmp_path}",
            "steps.capture=false",
            "grid.refine=4",
            "grid.refine_audit=0.25",
        ]
    )
    ex = Executor("", 2, progress=False)
    try:
        runner = Runner(ex)
        ds = xr.open_zarr(runner.ensure("metrics", cfg).path).load()
        steps = xr.open_zarr(runner.ensure("steps", cfg).path).load()
    finally:
        ex.close()
    a = audit_summary(steps["refine_audit"].values, 0.25)
    assert float(ds["computed_fraction"]) == steps["computed"].values.mean() < 1
    assert int(ds["audit_drawn"]) == a.drawn > 0 and int(ds["audit_wrong"]) == a.wrong
    assert float(ds["audit_wrong_fraction"]) == a.grid_fraction
    assert 0 < float(ds["audit_wrong_fraction_upper"]) == a.grid_fraction_upper < 1
    assert summary(ds)["audit_wrong_fraction_upper"] == a.grid_fraction_upper
    row = table_rows({0.011: ds})[0]
    assert row["computed_fraction"] == float(ds["computed_fraction"])
    assert row["audit_wrong_fraction_upper"] == a.grid_fraction_upper
