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
