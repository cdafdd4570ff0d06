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
from pipeline.figures import FIGURES, FigureSpec, Need, Number, save, show, terrain_specs
from pipeline.figures.categorical import categorical_map
from pipeline.figures.maps import FALL_COLORS, step_classes
from pipeline.figures.metrics import ALPHA_RANGE, NEAR_CRISIS, clipped_bar
from pipeline.figures.stores import grid_array, grid_extent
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


def _spec(name, specs=FIGURES):
    return next(s for s in specs if s.name == name)


def test_categorical_maps_have_one_drawing(data):
    """The fall causes and the step classes are drawn by categorical_map: every cell in the colour of
    its own code or class; no figure module builds a categorical colour map of its own."""
    import pathlib

    need = Need("steps", 0.011, "rotated")
    fall, steps = grid_array(data[need], "fall"), grid_array(data[need], "steps")
    im = _draw(_spec("extra_fall_causes"), data).axes[0].get_images()[0]
    want = np.array([matplotlib.colors.to_rgba(FALL_COLORS[c]) for c in fall.ravel()])
    assert np.allclose(im.to_rgba(im.get_array()).reshape(-1, 4), want)
    im = _draw(_spec("extra_steps_map"), data).axes[0].get_images()[0]
    classes = np.array(step_classes(int(data[need].attrs["n_max"])))[np.asarray(im.get_array())]
    assert np.all((classes[..., 0] <= steps) & (steps <= classes[..., 1]))
    src = pathlib.Path(__file__).resolve().parents[1] / "pipeline" / "figures"
    users = sorted(p.name for p in src.glob("*.py") if "BoundaryNorm" in p.read_text())
    assert users == ["categorical.py"]


def test_categorical_map_refuses_an_index_without_a_colour():
    fig = matplotlib.figure.Figure()
    ax = fig.subplots()
    with pytest.raises(ValueError, match="index"):
        categorical_map(ax, np.array([[0, 2]]), ["white", "red"], extent=(0, 1, 0, 1))
    with pytest.raises(ValueError, match="extent or mesh"):
        categorical_map(ax, np.array([[0, 1]]), ["white", "red"])


def test_show_says_why_instead_of_nan():
    """A number or error bar the store does not hold (NaN) prints the declared reason, never 'nan'."""
    import xarray as xr

    need = Need("metrics", 0.011, "rotated")
    ds = xr.Dataset({"a": ((), 0.376), "a_err": ((), np.nan), "b": ((), np.nan)})
    with_err = Number("x", need, "var:a", "rad", error="var:a_err", no_error="no error: two points")
    got = show(with_err, {need: ds})
    assert got.text == "0.376 rad (no error: two points)" and got.reason == "no error: two points"
    bracket = Number("x", need, "var:a", "rad", lower="var:a_err", no_error="no lower end")
    assert show(bracket, {need: ds}).text == "0.376 [none, 0.376] rad (no lower end)"
    got = show(Number("x", need, "var:b", "rad", missing="no boundary"), {need: ds})
    assert got.text == "none (no boundary)" and got.reason == "no boundary"
    assert show(Number("x", need, "var:a", error="var:a"), {need: ds}).reason is None
    for spec in FIGURES:  # every declared reason is a phrase, not the default's "nan"
        for number in spec.numbers.values():
            assert "nan" not in (number.missing + number.no_error).lower().split()


def test_fig13_inset_has_ticks_and_a_scale_bar(data):
    """The contact inset is sized: ticks with labels on both axes and a scale bar whose drawn length
    is the length it prints, shorter than the inset is wide."""
    import re

    fig = _draw(_spec("fig13b_crisis_gamma0.01903"), data)
    fig.canvas.draw()
    (ins,) = fig.axes[0].child_axes
    for axis in (ins.xaxis, ins.yaxis):
        labels = [t.get_text() for t in axis.get_ticklabels() if t.get_text()]
        assert len(labels) >= 2
    texts = [t.get_text() for t in ins.texts if t.get_text().endswith(" rad")]
    assert len(texts) == 1
    printed = float(re.match(r"([0-9.e+-]+) rad", texts[0]).group(1))
    bar = next(ln for ln in ins.get_lines() if ln.get_linewidth() == 2.0)
    x = bar.get_xdata()
    assert abs(x[1] - x[0]) == pytest.approx(printed, rel=1e-2)
    assert abs(x[1] - x[0]) < abs(np.subtract(*ins.get_xlim()))


def test_bifurcation_legend_marker_is_the_dot_size(data):
    fig = _draw(_spec("crisis_bifurcation"), data)
    ax = fig.axes[0]
    (size,) = set(ax.collections[0].get_sizes())
    handle = ax.get_legend().legend_handles[0]
    assert handle.get_label() == "attractor"
    assert handle.get_markersize() == pytest.approx(np.sqrt(size))


def _overlaps(a, b):
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


@pytest.mark.parametrize("name", ["metrics_areas_alpha", "metrics_uncertainty", "metrics_widths"])
def test_metrics_legends_lie_over_no_axes(name, data):
    fig = _draw(_spec(name), data)
    fig.canvas.draw()
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    assert legends
    for leg in legends:
        for ax in fig.axes:
            assert not _overlaps(leg.get_window_extent(), ax.get_window_extent())


def test_metrics_areas_alpha_near_crisis_magnified_alpha_clipped(data):
    """The slopes from NEAR_CRISIS on have an axis of their own, on which they stand apart; alpha's
    error bars stay in its admissible (0, 1] even where the errors are larger than alpha."""
    spec = _spec("metrics_areas_alpha")
    mine = {n: data[n].copy() for n in spec.needs}
    for ds in mine.values():
        ds["alpha_grid_err"] = ((), 0.6)  # alpha +- 0.6 would reach below 0 and above 1
    fig = spec.draw(mine, {})
    fig.canvas.draw()
    assert sum(ax.get_legend() is not None for ax in fig.axes) == 3  # one a row, beside it
    assert len(fig.axes) == 6  # three rows, far from and near the crisis
    near = sorted(float(n.gamma) for n in spec.needs if n.gamma >= NEAR_CRISIS)
    lo, hi = fig.axes[1].get_xlim()
    assert lo < near[0] and near[-1] < hi
    assert min(np.diff(near)) / (hi - lo) > 0.05
    alpha_axes = fig.axes[2:4]
    for ax in alpha_axes:
        assert ax.get_ylim()[0] == ALPHA_RANGE[0]
        for coll in ax.collections:
            segs = np.concatenate([np.asarray(p) for p in coll.get_segments()])
            assert segs[:, 1].min() >= ALPHA_RANGE[0] - 1e-12 and segs[:, 1].max() <= ALPHA_RANGE[1] + 1e-12
    assert "clipped" in alpha_axes[0].get_ylabel()
    assert np.allclose(clipped_bar([0.1, 0.9], [0.3, 0.3]), [[0.1, 0.3], [0.3, 0.1]])


def test_terrain_map_draws_the_survival_probability_and_names_every_colour():
    """Panel B is the probability itself (one image, 0 to 1 on its colour bar), the cells where no
    walker survived white and named, D and B outlines named in its legend."""
    spec = _spec("terrain_map_gamma0.011", terrain_specs([0.011], [0.002], 0.002))
    data = build_data([spec], shape=(40, 40), n_max=20)
    fig = _draw(spec, data)
    ax2 = fig.axes[1]
    (im,) = ax2.get_images()
    p = grid_array(data[spec.needs[0]], "p_survive")
    shown = np.ma.masked_invalid(im.get_array())
    assert np.array_equal(shown.mask, p == 0) and np.allclose(shown.compressed(), p[p > 0])
    assert im.get_clim() == (0, 1)
    assert matplotlib.colors.to_hex(im.cmap(np.nan)) == "#ffffff"
    labels = {t.get_text() for t in ax2.get_legend().get_texts()}
    assert {"P = 0: every walker fell", "$D$ (deterministic)", "$B$ (deterministic)"} <= labels
