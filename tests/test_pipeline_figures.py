"""The paper preset on tiny grids: every data stage, the crisis sweep, every figure and the report;
every number the figures and the report show is in report.json and agrees with its store."""

from __future__ import annotations

import glob
import json
import math
import os
import re

import pytest
import xarray as xr

from pipeline.figures import read
from pipeline.testing import run_cli, statuses


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("smoke")
    res = run_cli(["+experiment=smoke"], tmp, timeout=900)
    assert res.returncode == 0, res.stderr[-3000:]
    run_dir = res.stdout.split("run dir (logs, figures): ")[1].strip().splitlines()[0]
    return tmp, run_dir, res


def _records(report):
    for entry in report["figures"]:
        for key, rec in entry["numbers"].items():
            yield entry["name"], key, rec
    for g, row in report["per gamma"].items():
        for key, rec in row.items():
            yield f"per gamma {g}", key, rec
    for key, rec in report["crisis"].items():
        yield "crisis", key, rec


def _same(a, b):
    if isinstance(a, list) or isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if a is None or b is None or (isinstance(b, float) and math.isnan(b)):
        return (a is None or (isinstance(a, float) and math.isnan(a))) and (
            b is None or (isinstance(b, float) and math.isnan(b))
        )
    return a == pytest.approx(b, rel=1e-12, abs=0)


def test_experiment_smoke_draws_every_figure(smoke_run):
    from pipeline.figures import FIGURES

    tmp, run_dir, _ = smoke_run
    pngs = sorted(os.path.basename(p) for p in glob.glob(os.path.join(run_dir, "figures", "*.png")))
    pdfs = glob.glob(os.path.join(run_dir, "figures", "*.pdf"))
    assert pngs == sorted(f"{f.name}.png" for f in FIGURES) and len(pdfs) == len(pngs)
    (summary,) = glob.glob(str(tmp / "outputs" / "store" / "sweep" / "*.summary.json"))
    numbers = json.loads(open(summary).read())
    assert {"gamma_c", "gamma_c_lo", "gamma_c_hi", "period_doublings", "lifetime_exponent"} <= set(numbers)
    # ... and hold numbers, not the NaN of a failed bracket (the values themselves: test_crisis_sweep.py)
    assert numbers["crisis_error"] == "" and math.isfinite(numbers["gamma_c"])
    assert numbers["gamma_c_lo"] < numbers["gamma_c"] < numbers["gamma_c_hi"]
    # A figure option recomputes no data.
    again = run_cli(["+experiment=smoke", "figures.dpi=40", f"figures.only=[{FIGURES[0].name}]"], tmp)
    assert again.returncode == 0, again.stderr[-3000:]
    st = statuses(again.stdout)
    assert st and all(s == "cached" for v in st.values() for s in v), st


def test_report_json_agrees_with_the_stores(smoke_run):
    """Each number of report.json, read again from the store it names with the reading it names,
    gives the value recorded; its grid is that store's."""
    _, run_dir, _ = smoke_run
    report = json.load(open(os.path.join(run_dir, "report.json")))
    seen = 0
    for where, key, rec in _records(report):
        ds = xr.open_zarr(rec["store"])
        assert ds.attrs["stage"] == rec["stage"], (where, key)
        assert _same(
            rec["value"]
            if not isinstance(rec["value"], list) or not rec["value"] or not isinstance(rec["value"][0], list)
            else [complex(*v) for v in rec["value"]],
            read(ds, rec["how"]),
        ), (where, key, rec)
        if rec["stage"] == "steps":
            assert rec["grid"]["shape"] == [int(n) for n in ds["steps"].shape]
        seen += 1
    assert seen > 40


_TOKEN = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE]([-+]?\d+))?$")


def _printed_matches(token, value):
    """``token``, a number as printed, is ``value`` rounded to the digits shown (half a unit in the
    last printed place, a little more for the binary value behind it)."""
    if value is None:  # NaN or inf in report.json: printed as "none" (or as what it is)
        return token.lstrip("+-") in ("none", "nan", "inf")
    if isinstance(value, list):  # a complex number kept as [real, imag]
        return abs(complex(token) - complex(*value)) <= 1e-3 * max(abs(complex(*value)), 1e-12)
    m = _TOKEN.match(token)
    if m is None:
        return False
    mantissa = token.lower().split("e")[0]
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    last = 10.0 ** (int(m.group(1) or 0) - decimals)
    return abs(float(token) - float(value)) <= 0.51 * last + 1e-12 * abs(float(value))


def _check_text(rec):
    """The text of a report.json record is its value (then +- its error, then [lower, upper], then
    its units, then the reason for what is missing) as printed: read back, each number rounds to
    the record's own."""
    text, value = rec["text"], rec["value"]
    if rec.get("reason"):  # a missing value or error is said, not printed
        assert text.endswith(f" ({rec['reason']})"), rec
        text = text[: -len(rec["reason"]) - 3]
        if value is None:
            assert text == "none", rec
            return
    if rec["units"] not in ("", "1"):
        assert text.endswith(" " + rec["units"]), rec
        text = text[: -len(rec["units"]) - 1]
    if rec["lower"] is not None or rec["upper"] is not None or (text.endswith("]") and " [" in text):
        text, _, band = text.rpartition(" [")
        lo, hi = band.rstrip("]").split(", ")
        # an end that is None in report.json is NaN there, or absent and printed as the value
        for tok, end in ((lo, rec["lower"]), (hi, rec["upper"])):
            assert _printed_matches(tok, end) or (end is None and _printed_matches(tok, value)), rec
    if rec["error"] is not None or " +- " in text:
        text, _, err = text.partition(" +- ")
        assert _printed_matches(err, rec["error"]), rec
    if isinstance(value, str):
        assert text == value, rec
    elif isinstance(value, list) and not (len(value) == 2 and "j" in text and ", " not in text):
        tokens = [] if text == "none" else text.split(", ")
        assert len(tokens) == len(value) and all(map(_printed_matches, tokens, value)), rec
    else:
        assert _printed_matches(text, value), rec


def test_every_text_prints_its_value(smoke_run):
    """What a figure or the report prints for a number is that number: the value, its error and its
    band read back from the text round to report.json's values (a text made from another reading,
    or with the band's ends swapped, fails)."""
    _, run_dir, _ = smoke_run
    report = json.load(open(os.path.join(run_dir, "report.json")))
    records = [rec for _, _, rec in _records(report)]
    for rec in records:
        _check_text(rec)
    assert len(records) > 40


def test_titles_and_report_come_from_report_json(smoke_run):
    """Every number a figure declares is printed, as report.json has it, in one of its titles or in
    its legend (checked for the titled ones), and report.html shows every number's text."""
    _, run_dir, _ = smoke_run
    report = json.load(open(os.path.join(run_dir, "report.json")))
    html = open(os.path.join(run_dir, "report.html")).read()
    titled = {"fig13a_crisis_gamma0.0187", "fig13b_crisis_gamma0.01903", "fig05b_domain_basin_rotated"}
    for entry in report["figures"]:
        if entry["name"] in titled:
            for rec in entry["numbers"].values():
                assert any(rec["text"].replace(" rad", "") in t for t in entry["titles"]), (
                    entry["name"],
                    rec["text"],
                    entry["titles"],
                )
    import html as _html

    for where, key, rec in _records(report):
        assert _html.escape(rec["text"]) in html, (where, key)


def test_report_is_complete_for_every_slope(smoke_run):
    """Every slope the report covers has every number, each from a store of its own grid."""
    _, run_dir, _ = smoke_run
    report = json.load(open(os.path.join(run_dir, "report.json")))
    rows = report["per gamma"]
    assert sorted(float(g) for g in rows) == sorted([0.011, 0.016, 0.0178, 0.0187, 0.019, 0.01903])
    keys = set(next(iter(rows.values())))
    for g, row in rows.items():
        assert set(row) == keys, g
        for key, rec in row.items():
            assert rec["text"] and rec["store"] and rec["grid"], (g, key)
            if key != "multipliers":  # empty where the attractor is not periodic ("none")
                assert rec["value"] is not None, (g, key)
    assert report["crisis"]["gamma_c"]["value"] is not None and not report["not drawn"]


def test_crisis_task_alone(tmp_path):
    args = ["+experiment=smoke", "task=crisis"]
    res = run_cli(args, tmp_path, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    st = statuses(res.stdout)
    # steps and attractors at the distance slopes (the attractors are the measurement's samples)
    assert st["sweep"] == ["computed"] and set(st) == {"steps", "attractor", "sweep"}
    assert "boundary crisis: gamma_c = " in res.stdout and "period doublings at gamma = " in res.stdout
