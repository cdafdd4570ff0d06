"""The paper preset on tiny grids: every data stage, the crisis sweep, every figure and the report."""

from __future__ import annotations

import glob
import json
import math
import os

from pipeline.testing import run_cli, statuses


def test_experiment_smoke_draws_every_figure(tmp_path):
    from pipeline.figures import FIGURES

    res = run_cli(["+experiment=smoke"], tmp_path, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    run_dir = res.stdout.split("run dir (logs, figures): ")[1].strip().splitlines()[0]
    pngs = sorted(os.path.basename(p) for p in glob.glob(os.path.join(run_dir, "figures", "*.png")))
    pdfs = glob.glob(os.path.join(run_dir, "figures", "*.pdf"))
    assert pngs == sorted(f"{f.name}.png" for f in FIGURES) and len(pdfs) == len(pngs)
    report = open(os.path.join(run_dir, "report.html")).read()
    # The key numbers the report promises: areas, period, Lyapunov exponent, multipliers, grid, n_max,
    # and how each store was obtained, with its time.
    for text in (
        "area_D (section units)",
        "area_B (section units)",
        "lyapunov",
        "multipliers",
        "n_max=",
        "stores (how obtained in this run)",
        "computed",
        "seconds",
        "gamma_c",
    ):
        assert text in report, text
    (summary,) = glob.glob(str(tmp_path / "outputs" / "store" / "sweep" / "*.summary.json"))
    numbers = json.loads(open(summary).read())
    assert {"gamma_c", "gamma_c_lo", "gamma_c_hi", "period_doublings", "lifetime_exponent"} <= set(numbers)
    # ... and hold numbers, not the NaN of a failed bracket (the values themselves: test_crisis_sweep.py)
    assert numbers["crisis_error"] == "" and math.isfinite(numbers["gamma_c"])
    assert numbers["gamma_c_lo"] < numbers["gamma_c"] < numbers["gamma_c_hi"]
    # A figure option recomputes no data.
    again = run_cli(["+experiment=smoke", "figures.dpi=40", f"figures.only=[{FIGURES[0].name}]"], tmp_path)
    assert again.returncode == 0, again.stderr[-3000:]
    st = statuses(again.stdout)
    assert st and all(s == "cached" for v in st.values() for s in v), st


def test_crisis_task_alone(tmp_path):
    args = ["+experiment=smoke", "task=crisis"]
    res = run_cli(args, tmp_path, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    st = statuses(res.stdout)
    # steps at the distance slopes, and the attractor stores their early capture reads (steps.capture)
    assert st["sweep"] == ["computed"] and set(st) - {"attractor"} == {"steps", "sweep"}
