"""The HTML report is made from report.json alone: every figure with its caption, files, stores and
numbers; the key numbers per slope and of the crisis; how each store was obtained."""

from __future__ import annotations

import base64
import re

import matplotlib

matplotlib.use("Agg")

from matplotlib.figure import Figure

from pipeline.figures import save
from pipeline.report import read_json, write_json, write_report


def _number(text, store, value=1.0):
    return {
        "label": "a number",
        "value": value,
        "text": text,
        "units": "rad",
        "store": str(store),
        "grid": {"shape": [32, 32]},
    }


def _report(run_dir):
    entries = []
    for i, name in enumerate(["fig05b_domain_basin_rotated", "fig06_preimages", "crisis_lifetime"]):
        fig = Figure(figsize=(3, 2))
        fig.subplots().plot([0, 1], [0, i + 1])
        files = save(fig, run_dir / "figures", name)
        store = run_dir / "store" / "steps" / f"gamma=0.011-{i:08x}.zarr"
        store.mkdir(parents=True)
        entries.append(
            {
                "name": name,
                "caption": f"Caption <{i}> of {name} & more",
                "files": [str(f) for f in files],
                "stores": [str(store)],
                "numbers": {"gamma": _number(f"0.01{i}", store)},
            }
        )
    store = run_dir / "store" / "metrics" / "gamma=0.011-abcdef12.zarr"
    return {
        "figures": entries,
        "per gamma": {
            "0.011": {
                "area B": _number("0.000987 +- 5e-08 rad^2/sqrt(l/g)", store),
                "period": _number("1", store),
            },
            "0.016": {
                "area B": _number("0.000552 +- 1e-07 rad^2/sqrt(l/g)", store),
                "period": _number("2", store),
            },
        },
        "crisis": {"gamma_c": _number("0.019031 [0.01903, 0.019032] rad", store)},
        "stores": {store.name: {"stage": "metrics", "gamma": 0.011, "status": "computed", "seconds": 1.5}},
        "not drawn": [],
    }


def test_report_shows_every_figure_and_number_of_report_json(tmp_path):
    report = _report(tmp_path)
    write_json(tmp_path, report)
    path = write_report(tmp_path, read_json(tmp_path))
    assert path == tmp_path / "report.html"
    text = path.read_text()
    for entry in report["figures"]:
        assert f'id="{entry["name"]}"' in text
        assert "Caption &lt;" in text  # captions are escaped
        for number in entry["numbers"].values():
            assert number["text"] in text
    for row in report["per gamma"].values():
        for number in row.values():
            assert number["text"] in text
    assert report["crisis"]["gamma_c"]["text"] in text
    assert "abcdef12.zarr" in text and "computed" in text and "1.5 s" in text
    # figures are embedded, and their files and stores linked relative to the run directory
    imgs = re.findall(r'src="data:image/png;base64,([^"]+)"', text)
    assert len(imgs) == 3 and base64.b64decode(imgs[0])[:4] == b"\x89PNG"
    assert 'href="figures/fig06_preimages.pdf"' in text and 'href="store/steps/' in text


def test_report_lists_what_was_not_drawn(tmp_path):
    report = {**_report(tmp_path), "not drawn": ["fig99: ValueError: boom"]}
    text = write_report(tmp_path, report).read_text()
    assert "Not drawn" in text and "fig99: ValueError: boom" in text


def test_no_report_shows_nan_a_missing_number_is_null_with_its_reason(tmp_path):
    """Where a store holds no alpha (no boundary of B) or no standard error (a fit through two shifts,
    as on every grid under 48 cells a side), report.json records null with the reason and
    report.html prints the reason: neither writes NaN as a number."""
    import json

    import numpy as np
    import xarray as xr

    from pipeline.figures import show
    from pipeline.figures.metrics import ALPHA_MISSING, ALPHA_NO_ERROR
    from pipeline.tasks.figures import _record
    from pipeline.tasks.report_numbers import per_gamma_numbers

    def metrics(alpha):
        data = {"alpha": alpha, "alpha_stderr": np.nan, "area_D": 0.0131, "area_D_err": 1.6e-4}
        data |= {"area_B": 9.8e-4, "area_B_err": np.nan}
        return xr.Dataset(
            {k: ((), v) for k, v in data.items()}, attrs={"stage": "metrics", "frame": "rotated"}
        )

    rows = {}
    for gamma, ds in ((0.011, metrics(0.376)), (0.016, metrics(np.nan))):
        numbers = {k: n for k, n in per_gamma_numbers(gamma).items() if n.need.stage == "metrics"}
        rows[f"{gamma:g}"] = {k: _record(n, show(n, {n.need: ds}), "m.zarr", ds) for k, n in numbers.items()}
    write_json(tmp_path, {"figures": [], "per gamma": rows, "crisis": {}, "not drawn": []})
    raw = (tmp_path / "report.json").read_text()
    page = write_report(tmp_path, read_json(tmp_path)).read_text()
    for text in (raw, page):
        assert not re.search(r"\bnan\b", text, flags=re.I)
    report = json.loads(raw)["per gamma"]
    alpha = report["0.011"]["alpha"]
    assert alpha["value"] == 0.376 and alpha["error"] is None and alpha["reason"] == ALPHA_NO_ERROR
    assert report["0.016"]["alpha"]["value"] is None and report["0.016"]["alpha"]["reason"] == ALPHA_MISSING
    assert report["0.011"]["area D"]["reason"] is None  # a number with its error gives no reason
    assert report["0.011"]["area B"]["reason"] and report["0.011"]["area B"]["error"] is None
    assert f"0.376 ({ALPHA_NO_ERROR})" in page and f"none ({ALPHA_MISSING})" in page
