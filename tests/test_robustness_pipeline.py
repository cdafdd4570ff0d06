"""task=robustness end to end on the smoke presets: the robustness store with its variables and the
model's attrs, the report row (every quantifier from the store it names) and the figures; bad
robustness values are one line, exit 2, before anything is written."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from pipeline.store import open_dataset
from pipeline.testing import run_cli
from tests.test_hostile_pipeline import _refused

SMOKE = ["task=robustness", "grid=smoke", "terrain=smoke", "robustness=smoke", "steps.capture=false"]
VARIABLES = (
    "outcome",
    "share_walks",
    "share_walks_err",
    "S_b",
    "S_bb",
    "wada_W_all",
    "wada",
    "wada_n_boundary",
    "mfp_radius",
    "mfp_direction",
    "mfp_point",
    "mfp_mean_radius",
    "push_forward",
    "push_backward",
    "gsn",
    "gsn_fd",
    "lbs_probability",
    "lbs_error",
    "wcs_dtheta1",
)
FIGURES = ("robustness_gamma", "robustness_push", "robustness_lbs", "robustness_map_gamma0.011")


def test_a_smoke_run_makes_the_store_the_report_row_and_the_figures(tmp_path):
    run_dir, root = tmp_path / "run", tmp_path / "out"
    res = run_cli([*SMOKE, f"output.root={root}", f"hydra.run.dir={run_dir}"], tmp_path, timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "not used by" not in res.stderr + res.stdout
    report = json.loads((run_dir / "report.json").read_text())
    assert report["not drawn"] == []
    row = report["per gamma"]["0.011"]
    store = row["MFP"]["store"]
    ds = open_dataset(store)
    for name in VARIABLES:
        assert name in ds.variables, name
    assert ds.attrs["model"] == "simplest" and ds.attrs["point_source"] == "stable period-1 gait"
    labels = set(np.unique(ds["outcome"].values).tolist())
    assert {0, 1, 2} <= labels <= {-1, 0, 1, 2}
    assert ds.sizes["q"] == 3 and ds.sizes["phase"] == 3  # robustness=smoke: wada_q=2, three phases
    # each number is the one in the store it names, with its error
    assert row["MFP"]["value"] == pytest.approx(float(ds["mfp_radius"].values))
    assert row["MFP"]["error"] == pytest.approx(float(ds["mfp_resolution"].values))
    assert row["GSN"]["value"] == pytest.approx(float(ds["gsn"].values))
    assert row["share walks"]["error"] == pytest.approx(float(ds["share_walks_err"].values))
    assert row["LBS, r=0.01"]["value"] == pytest.approx(float(ds["lbs_probability"].values[2]))
    ter = open_dataset(row["MC, sigma=0.001"]["store"])
    assert list(ter["sigma"].values) == [0.001]
    assert row["MC, sigma=0.001"]["value"] == pytest.approx(float(ter["mc_mean"].values[0]))
    assert row["MC, sigma=0.001"]["error"] == pytest.approx(float(ter["mc_sem"].values[0]))
    assert 0 < row["MFP"]["value"] < 0.5 and row["GSN"]["value"] > 0
    drawn = {f["name"] for f in report["figures"]}
    assert drawn == set(FIGURES)
    for name in FIGURES:
        assert os.path.getsize(run_dir / "figures" / f"{name}.png") > 10_000, name


@pytest.mark.parametrize(
    "override, needle",
    [
        ("robustness.n_max=0", "robustness.n_max"),
        ("robustness.resolution=0.6", "robustness.resolution"),
        ("robustness.phases=[]", "robustness.phases"),
        ("robustness.phases=[0.5,1.0]", "robustness.phases"),
        ("robustness.lbs_radii=[-0.01]", "robustness.lbs_radii"),
        ("robustness.sigma=0", "robustness.sigma"),
        ("robustness.entropy_box=64", "robustness.entropy_box"),
    ],
)
def test_bad_robustness_values_are_refused_before_anything_is_written(tmp_path, override, needle):
    _refused(tmp_path, [*SMOKE, override], needle)
