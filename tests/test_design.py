"""task=design: the search over the controlled walker's box (its lattice and compass search on exact
fractions), a smoke run end to end (table, figures, summary), its stores reused by a rerun and by a
longer refinement, and bad design input refused before anything is written."""

from __future__ import annotations

import csv
import glob
import math
import os
from fractions import Fraction

import pytest

from pipeline.tasks.design import _search, design_axes, lattice_value
from pipeline.testing import run_cli, statuses
from tests.test_hostile_pipeline import _refused

SMOKE = ["task=design", "grid=smoke", "design.coarse=3", "design.refine=1", "design.hip_stiffness=[0,2]"]


class _Quadratic:
    """A stand-in objective with a known maximum, counting its evaluations."""

    kind = "basin_share"

    def __init__(self, best):
        self.best, self.rows = best, []

    def __call__(self, params):
        v = -sum((params[k] - self.best[k]) ** 2 for k in self.best)
        self.rows.append({**params, "objective": v, "error": 0.0})
        return v


def test_lattice_values_are_exact_fractions_of_the_box():
    assert lattice_value(0.0, 2.0, Fraction(1, 4)) == 0.5
    assert lattice_value(0.1, 0.3, Fraction(1, 2)) == lattice_value(0.1, 0.3, Fraction(2, 4))
    cfg = {"design": {"hip_stiffness": [0, 2], "push_off": 0.01, "push_off_gain": [0.0, 0.0]}}
    assert design_axes(cfg) == {
        "hip_stiffness": (0.0, 2.0),
        "push_off": (0.01, 0.01),
        "push_off_gain": (0.0, 0.0),
    }


def test_the_compass_search_finds_a_known_maximum_to_its_lattice_step():
    """On a smooth objective with its maximum inside the box, the search ends within the last lattice
    step of the maximum, and never evaluates a point twice."""
    axes = {"hip_stiffness": (0.0, 2.0), "push_off": (0.0, 0.1), "push_off_gain": (0.0, 0.0)}
    obj = _Quadratic({"hip_stiffness": 1.37, "push_off": 0.0613})
    best, value = _search(obj, axes, coarse=5, refine=12)
    assert abs(best["hip_stiffness"] - 1.37) <= 2.0 / 4 / 2**5
    assert abs(best["push_off"] - 0.0613) <= 0.1 / 4 / 2**5
    keys = [(r["hip_stiffness"], r["push_off"]) for r in obj.rows]
    assert len(keys) == len(set(keys))
    assert best["push_off_gain"] == 0.0 and math.isfinite(value)


def _run_dir(stdout):
    line = next(ln for ln in stdout.splitlines() if ln.startswith("run dir"))
    return line.split(":", 1)[1].strip()


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("design")
    res = run_cli(SMOKE, cwd, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    return cwd, res


def test_a_smoke_design_writes_its_table_figures_and_summary(smoke):
    cwd, res = smoke
    run = _run_dir(res.stdout)
    run = run if os.path.isabs(run) else os.path.join(cwd, run)
    with open(os.path.join(run, "design_table.csv")) as f:
        rows = list(csv.DictReader(f))
    ks = sorted(float(r["hip_stiffness"]) for r in rows)
    assert ks[:3] == [0.0, 1.0, 2.0] or set(ks) >= {0.0, 1.0, 2.0}
    assert all(0.0 <= float(r["objective"]) <= 1.0 for r in rows)
    figs = sorted(os.path.basename(p) for p in glob.glob(os.path.join(run, "figures", "*.png")))
    assert figs == [
        "design_mechanism_gamma0.011_basin_share.png",
        "design_objective_gamma0.011_basin_share.png",
    ]
    assert "design gamma=0.011: best controlled(" in res.stdout
    assert "passive baseline" in res.stdout


def test_a_rerun_and_a_longer_refinement_reuse_every_store(smoke):
    cwd, _ = smoke
    again = run_cli(SMOKE, cwd, timeout=600)
    assert again.returncode == 0, again.stderr[-3000:]
    st = statuses(again.stdout)
    assert st and all(s == "cached" for v in st.values() for s in v), st
    longer = run_cli([*SMOKE[:-2], "design.refine=2", "design.hip_stiffness=[0,2]"], cwd, timeout=600)
    assert longer.returncode == 0, longer.stderr[-3000:]
    assert statuses(longer.stdout).get("steps", []).count("cached") >= 3


@pytest.mark.parametrize(
    "override, needle",
    [
        ("design.hip_stiffness=[2,1]", "design.hip_stiffness"),
        ("design.push_off=[0,0.9]", "design.push_off"),
        ("design.objective=speed", "design.objective"),
        ("design.sigma=0", "design.sigma"),
    ],
)
def test_bad_design_input_is_refused_before_anything_is_written(tmp_path, override, needle):
    _refused(tmp_path, ["task=design", "grid=smoke", override], needle)
