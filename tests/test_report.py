"""The HTML report shows every figure with its caption, links PNG, PDF and stores, and the key numbers."""

from __future__ import annotations

import base64
import re

import matplotlib

matplotlib.use("Agg")

from matplotlib.figure import Figure

from pipeline.figures import save
from pipeline.report import write_report


def _entries(run_dir):
    entries = []
    for i, name in enumerate(["fig05b_domain_basin_rotated", "fig06_preimages", "crisis_lifetime"]):
        fig = Figure(figsize=(3, 2))
        fig.subplots().plot([0, 1], [0, i + 1])
        png, pdf = save(fig, run_dir / "figures", name)
        store = run_dir / "store" / "steps" / f"gamma=0.011-{i:08x}.zarr"
        store.mkdir(parents=True)
        entries.append(
            {
                "name": name,
                "caption": f"Caption <{i}> of {name} & more",
                "png": png,
                "pdf": pdf,
                "stores": [store],
            }
        )
    return entries


SUMMARY = {
    "grid": "rotated 400x400",
    "n_max": 200,
    "per_gamma": {
        0.011: {
            "area_D": 0.0123456789,
            "area_B": 0.00042,
            "period": 1,
            "lyapunov": -0.5,
            "multipliers": [0.1, -0.2],
        },
        0.016: {"area_D": 0.0111, "area_B": 0.0004, "period": 2, "lyapunov": -0.1},
    },
    "crisis": {"gamma_c": 0.019045, "bracket": [0.01904, 0.01905], "lifetime_exponent": 0.52},
    "timings_s": {"steps": 12.5, "figures": 3.25},
    "cache": {"steps": "hit", "sweep": "computed"},
}


def test_report_references_every_figure_and_number(tmp_path):
    entries = _entries(tmp_path)
    path = write_report(tmp_path, entries, SUMMARY)
    assert path == tmp_path / "report.html"
    text = path.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>")
    for e in entries:
        assert f'href="figures/{e["name"]}.png"' in text
        assert f'href="figures/{e["name"]}.pdf"' in text
        assert e["name"] in text
        # captions are escaped, not dropped
        assert e["caption"].replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;") in text
        for s in e["stores"]:
            assert f'href="{s.relative_to(tmp_path).as_posix()}"' in text
    # self-contained: every image is embedded and decodes to the PNG written
    blobs = re.findall(r'src="data:image/png;base64,([^"]+)"', text)
    assert len(blobs) == len(entries)
    assert base64.b64decode(blobs[0]) == entries[0]["png"].read_bytes()
    for number in ("0.0123457", "0.00042", "0.019045", "0.01904, 0.01905", "0.52", "12.5", "200", "-0.5"):
        assert number in text
    for word in ("per_gamma", "area_D", "lyapunov", "crisis", "hit", "computed", "rotated 400x400"):
        assert word in text
    assert "/tmp" not in text.replace(str(tmp_path), "")  # links are relative


def test_report_accepts_relative_paths_and_missing_png(tmp_path):
    entries = [
        {
            "name": "fig03_phase_portrait",
            "caption": "Fig. 3",
            "png": "figures/missing.png",
            "pdf": None,
            "stores": ["store/manifolds/gamma=0.011-abc.zarr"],
        }
    ]
    text = write_report(tmp_path, entries, {"n_max": 50}).read_text()
    assert 'src="figures/missing.png"' in text
    assert 'href="store/manifolds/gamma=0.011-abc.zarr"' in text
