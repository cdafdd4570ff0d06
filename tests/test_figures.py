"""Every figure renders from small stores in the schemas, with the paper's axes, labels and legends."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import figure_data
import numpy as np
import pytest
from figure_data import build_data, steps_dataset
from matplotlib.image import imread

from pipeline.config.grids import load_grid, window
from pipeline.figures import FIGURES, FigureSpec, Need, save, show
from pipeline.figures.base import grid_extent
from walker.paper import ROTATED_WINDOW, SECTION_WINDOW

FIG07_WINDOW = window(load_grid("fig07"))

ROT_LABELS = (r"$\theta_1+\dot\theta_1$", r"$\theta_1-\dot\theta_1$")
SEC_LABELS = (r"$\theta_1$", r"$\dot\theta_1$")

PAPER_NAMES = [
    "fig03_phase_portrait",
    "fig05a_domain_basin_section",
    "fig05b_domain_basin_rotated",
    "fig06_preimages",
    "fig07_preimage7",
    "fig08_parameters",
    "fig08a_gamma0.016_basin",
    "fig08b_gamma0.016_preimages",
    "fig08c_gamma0.0178_basin",
    "fig08d_gamma0.0178_preimages",
    "fig08e_gamma0.019_basin",
    "fig08f_gamma0.019_preimages",
    "fig09_T_inverse_D",
    "fig10_PQ_and_image",
    "fig11_d_vs_C2",
    "fig12_linearized_vs_C2",
    "fig13a_crisis_gamma0.0187",
    "fig13b_crisis_gamma0.01903",
    "extra_steps_map",
    "extra_fall_causes",
    "crisis_bifurcation",
    "crisis_distance",
    "crisis_lifetime",
    "metrics_areas_alpha",
    "metrics_uncertainty",
    "metrics_widths",
]

# name -> (window, axis labels, legend labels that must appear) of the first (main) axes
EXPECTED = {
    "fig05a_domain_basin_section": (SECTION_WINDOW, SEC_LABELS, {"$D$", "$B$", r"$W^{cs}\cap T(H)$"}),
    "fig05b_domain_basin_rotated": (ROTATED_WINDOW, ROT_LABELS, {"$D$", "$B$", r"$W^{cs}\cap T(H)$"}),
    "fig06_preimages": (ROTATED_WINDOW, ROT_LABELS, {"$D$", "$S^{-1}(D)$", "$S^{-2}(D)$"}),
    "fig07_preimage7": (FIG07_WINDOW, ROT_LABELS, {"$D$", "$S^{-7}(D)$"}),
    "fig13a_crisis_gamma0.0187": (ROTATED_WINDOW, ROT_LABELS, {"$D$", "$B$", "attractor"}),
    "fig13b_crisis_gamma0.01903": (ROTATED_WINDOW, ROT_LABELS, {"$D$", "$B$", "attractor"}),
    "extra_steps_map": (ROTATED_WINDOW, ROT_LABELS, {r"$W^{cs}\cap T(H)$"}),
    "extra_fall_causes": (ROTATED_WINDOW, ROT_LABELS, set()),
}
for _g in ("0.016", "0.0178", "0.019"):
    EXPECTED[f"fig08{'ace'[('0.016', '0.0178', '0.019').index(_g)]}_gamma{_g}_basin"] = (
        ROTATED_WINDOW,
        ROT_LABELS,
        {"$D$", "$B$", r"$W^{cs}\cap T(H)$", "attractor"},
    )
    EXPECTED[f"fig08{'bdf'[('0.016', '0.0178', '0.019').index(_g)]}_gamma{_g}_preimages"] = (
        ROTATED_WINDOW,
        ROT_LABELS,
        {"$D$", "$S^{-1}(D)$", "$S^{-2}(D)$"},
    )


@pytest.fixture(scope="module")
def data():
    return build_data(FIGURES, shape=(40, 40), n_max=20)


def _labels(fig):
    """Legend labels of every axes and figure legend."""
    out = set()
    for ax in fig.axes:
        leg = ax.get_legend()
        if leg is not None:
            out |= {t.get_text() for t in leg.get_texts()}
    for leg in fig.legends:
        out |= {t.get_text() for t in leg.get_texts()}
    return out


def _draw(spec, data):
    """``spec.draw`` on ``data`` with the numbers it declares, shown from the same data (as the
    figures task does)."""
    mine = {n: data[n] for n in spec.needs}
    return spec.draw(mine, {k: show(num, mine) for k, num in spec.numbers.items()})


def test_registry_names_and_types():
    names = [s.name for s in FIGURES]
    assert sorted(names) == sorted(PAPER_NAMES)
    assert len(set(names)) == len(names)
    for spec in FIGURES:
        assert isinstance(spec, FigureSpec)
        assert spec.caption and len(spec.caption) > 30
        assert spec.needs and all(isinstance(n, Need) for n in spec.needs)
        stages = {"steps", "attractor", "manifolds", "preimage", "linearized", "contact", "sweep", "metrics"}
        assert all(n.stage in stages for n in spec.needs)
        grids = {None, "section", "rotated", "fig07", "zoom_fig05a", "zoom_fig05b", "zoom_fig07", "preimage"}
        assert all(n.grid in grids for n in spec.needs)
    with pytest.raises(AttributeError):
        FIGURES[0].name = "x"  # frozen


@pytest.mark.parametrize("spec", FIGURES, ids=lambda s: s.name)
def test_renders_non_empty_image(spec, data, tmp_path):
    fig = _draw(spec, data)
    png = tmp_path / f"{spec.name}.png"
    fig.savefig(png, dpi=100)
    assert png.stat().st_size > 10_000
    img = imread(png)
    assert img.shape[0] > 300 and img.shape[1] > 300
    rgb = img[..., :3].reshape(-1, 3)
    assert np.unique(np.round(rgb, 2), axis=0).shape[0] > 10  # not a single colour
    if spec.name in EXPECTED:
        window, (xl, yl), legend = EXPECTED[spec.name]
        ax = fig.axes[0]
        assert ax.get_xlim() == pytest.approx(window[0])
        assert ax.get_ylim() == pytest.approx(window[1])
        assert ax.get_xlabel() == xl and ax.get_ylabel() == yl
        assert legend <= _labels(fig)


@pytest.mark.parametrize("name", ["fig05a_domain_basin_section", "crisis_lifetime"])
def test_save_writes_png_and_pdf(name, data, tmp_path):
    spec = next(s for s in FIGURES if s.name == name)
    png, pdf = save(_draw(spec, data), tmp_path / "figs", spec.name)
    assert (png, pdf) == (tmp_path / "figs" / f"{name}.png", tmp_path / "figs" / f"{name}.pdf")
    assert png.stat().st_size > 20_000 and pdf.stat().st_size > 5_000
    assert pdf.read_bytes()[:5] == b"%PDF-"
    assert imread(png).shape[1] > 1000  # written at the figure dpi (about 170)


@pytest.mark.parametrize(
    "name, zoom",
    [
        ("fig05a_domain_basin_section", Need("steps", 0.011, "zoom_fig05a")),
        ("fig05b_domain_basin_rotated", Need("steps", 0.011, "zoom_fig05b")),
        ("fig07_preimage7", Need("steps", 0.011, "zoom_fig07")),
    ],
)
def test_magnified_panel_is_the_zoom_store(name, zoom, data):
    spec = next(s for s in FIGURES if s.name == name)
    assert zoom in spec.needs
    fig = _draw(spec, data)
    main, zax = fig.axes[0], fig.axes[1]
    x0, x1, y0, y1 = grid_extent(data[zoom])
    assert zax.get_xlim() == pytest.approx((x0, x1))
    assert zax.get_ylim() == pytest.approx((y0, y1))
    # the magnified panel shows the zoom store's own cells, not a crop of the main grid
    img = zax.get_images()[0]
    assert img.get_array().shape == data[zoom]["steps"].shape
    # the box on the main panel is the zoom store's extent
    box = [p for p in main.patches if p.get_xy().shape[0] >= 4][0].get_xy()
    assert box[:, 0].min() == pytest.approx(x0) and box[:, 0].max() == pytest.approx(x1)
    assert box[:, 1].min() == pytest.approx(y0) and box[:, 1].max() == pytest.approx(y1)


def test_regions_are_drawn_from_steps(data):
    spec = next(s for s in FIGURES if s.name == "fig06_preimages")
    need = Need("steps", 0.011, "rotated")
    fig = _draw(spec, data)
    img = np.asarray(fig.axes[0].get_images()[0].get_array())
    steps = np.asarray(data[need]["steps"].values)
    assert np.array_equal(img >= 1, steps >= 1)
    assert np.array_equal(img >= 2, steps >= 2)
    assert np.array_equal(img == 3, steps >= 3)
    assert fig.axes[0].get_images()[0].get_extent() == pytest.approx(list(grid_extent(data[need])))


def test_preimage_needs_enough_steps():
    spec = next(s for s in FIGURES if s.name == "fig07_preimage7")
    shallow = {n: steps_dataset(0.011, n.grid, (6, 6), n_max=5) for n in spec.needs}
    with pytest.raises(ValueError, match="n_max"):
        _draw(spec, shallow)


def test_fall_legend_uses_store_meanings(data):
    spec = next(s for s in FIGURES if s.name == "extra_fall_causes")
    fig = _draw(spec, data)
    labels = _labels(fig)
    assert any(lab.startswith("1: fell backward") for lab in labels)
    assert any(lab.startswith("0: still walking") for lab in labels)


def test_figures_only_read_and_draw(data, monkeypatch):
    """No figure computes dynamics: of walker, pipeline.figures imports only the frames and the
    paper's windows (numpy-only modules; import-linter checks the same), and never calls walker."""
    import pathlib
    import re

    import walker

    src = pathlib.Path(__file__).resolve().parents[1] / "pipeline" / "figures"
    for path in src.glob("*.py"):
        text = path.read_text()
        used = set(re.findall(r"^\s*(?:from|import) (walker[\w.]*)", text, flags=re.M))
        assert used <= {"walker.frames", "walker.paper"}, (path.name, used)

    def refuse(*args, **kwargs):
        raise AssertionError("a figure called walker")

    for name in ("count_steps", "count_steps_serial", "stride", "heelstrike", "orbit", "wcs"):
        monkeypatch.setattr(walker, name, refuse)
    for spec in FIGURES:
        _draw(spec, data)


def test_linearized_figures_drop_points_past_the_fold():
    """Past the fold of the linearized solution (on_branch False) the smallest root is on another
    branch; Figs. 10-12 must not draw those points (the paper's curves start at C2 ~ 0.004)."""
    from pipeline.figures.linearized import LIN, _along_pq

    ds = figure_data.linearized_dataset(0.011, n=120)
    on = ds["on_branch"].values
    assert on.any() and (~on).any(), "PQ should cross the fold"
    lin = _along_pq(ds)
    c2_off = np.sort(ds["C2"].values[~on])
    assert np.all(np.isnan(lin["d"][np.isin(lin["C2"], c2_off)]))
    spec = next(s for s in FIGURES if s.name == "fig11_d_vs_C2")
    fig = _draw(spec, {LIN: ds})
    drawn = np.concatenate([ln.get_xdata() for ax in fig.axes for ln in ax.get_lines()]).astype(float)
    assert not np.any(np.isin(drawn[np.isfinite(drawn)], c2_off))
