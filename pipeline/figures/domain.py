"""Figures of the domain D, the basin B and the inverse images S^-n(D) on T(H) (paper Figs. 5-8, 13).

All read a ``steps`` store (D = steps >= 1, S^-n(D) = steps >= n + 1, B = in_basin); some add the
W^cs curve of a ``manifolds`` store, the samples of an ``attractor`` store, a finer ``zoom`` steps store
for the magnified panel, or the measured closest approach of a ``contact`` store (on the same grid as
the picture). Axes limits are the drawn store's own window; every number printed is a :class:`Shown`.
"""

from __future__ import annotations

import numpy as np
from matplotlib.patches import FancyArrowPatch
from matplotlib.ticker import MaxNLocator

from walker.frames import to_frame
from walker.paper import GAMMA_MAIN

from .base import FigureSpec, Need, Number, new_figure
from .categorical import categorical_map, draw_regions, steps_layers
from .panels import draw_attractor, draw_wcs, letter, scale_bar, set_window, zoom_box, zoom_panel
from .stores import frame_of, grid_window
from .style import COLOR_B, COLOR_BOX, COLOR_CONTACT, COLOR_D

FIG08_GAMMAS = (0.016, 0.0178, 0.019)
FIG13_GAMMAS = (0.0187, 0.01903)


def _gamma(need: Need) -> Number:
    return Number("slope gamma", need, "attr:gamma", "rad", fmt="g")


def _panel(ax, data, main, which, *, manifolds=None, attractor=None, shown=None, key="gamma"):
    """One panel of nested regions of the ``main`` steps store in its own window, with W^cs and the
    attractor when asked, titled with the slope; returns the legend handles."""
    ds = data[main]
    frame = frame_of(ds)
    handles = draw_regions(ax, ds, steps_layers(ds, which))
    if manifolds is not None:
        handles.append(draw_wcs(ax, data[manifolds], frame))
    if attractor is not None:
        handles.append(draw_attractor(ax, data[attractor], frame))
    set_window(ax, grid_window(ds), frame)
    if shown is not None:
        ax.set_title(rf"$\gamma = {shown[key].text.replace(' rad', '')}$", fontsize=10)
    return handles


def _regions_figure(
    data, shown, main, which, *, zoom=None, manifolds=None, attractor=None, box_color=COLOR_BOX
):
    """Main panel (the store's window) and, with ``zoom``, the magnified panel from its own grid."""
    if zoom is not None:
        fig = new_figure(10.5, 5.0)
        ax, zax = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.15, 1.0]})
    else:
        fig = new_figure(6.4, 5.0)
        ax, zax = fig.subplots(), None
    handles = _panel(ax, data, main, which, manifolds=manifolds, attractor=attractor, shown=shown)
    if zax is not None:
        zds = data[zoom]
        zoom_box(ax, zds, frame_of(data[main]), box_color)
        zoom_panel(zax, zds, steps_layers(zds, which), data[manifolds] if manifolds else None, box_color)
        letter(ax, "A")
        letter(zax, "B")
    ax.legend(handles=handles, loc="lower left", fontsize=9, framealpha=0.9)
    return fig


def _basin_spec(name, caption, gamma, grid, zoom_grid=None, with_attractor=False):
    main = Need("steps", gamma, grid)
    man = Need("manifolds", gamma, None)
    zoom = Need("steps", gamma, zoom_grid) if zoom_grid else None
    att = Need("attractor", gamma, None) if with_attractor else None
    needs = [n for n in (main, zoom, man, att) if n is not None]

    def draw(data, shown):
        return _regions_figure(data, shown, main, ("D", "B"), zoom=zoom, manifolds=man, attractor=att)

    return FigureSpec(name, caption, tuple(needs), draw, {"gamma": _gamma(main)})


def _preimage_spec(name, caption, gamma, grid, which, zoom_grid=None, box_color=COLOR_BOX):
    main = Need("steps", gamma, grid)
    zoom = Need("steps", gamma, zoom_grid) if zoom_grid else None
    needs = [n for n in (main, zoom) if n is not None]

    def draw(data, shown):
        return _regions_figure(data, shown, main, which, zoom=zoom, box_color=box_color)

    return FigureSpec(name, caption, tuple(needs), draw, {"gamma": _gamma(main)})


def _parameters_spec():
    """Paper Fig. 8 as one figure: for each slope, D, B, W^cs and the attractor (left) and D,
    S^-1(D), S^-2(D) (right); panels A-F."""
    mains = [Need("steps", g, "rotated") for g in FIG08_GAMMAS]
    mans = [Need("manifolds", g, None) for g in FIG08_GAMMAS]
    atts = [Need("attractor", g, None) for g in FIG08_GAMMAS]

    def draw(data, shown):
        fig = new_figure(10.0, 13.5)
        axes = fig.subplots(3, 2)
        for row, (main, man, att) in enumerate(zip(mains, mans, atts, strict=True)):
            key = f"gamma_{row}"
            left = _panel(
                axes[row, 0], data, main, ("D", "B"), manifolds=man, attractor=att, shown=shown, key=key
            )
            right = _panel(axes[row, 1], data, main, ("D", 1, 2), shown=shown, key=key)
            letter(axes[row, 0], "ACE"[row])
            letter(axes[row, 1], "BDF"[row])
            if row == 0:
                axes[row, 0].legend(handles=left, loc="lower left", fontsize=8, framealpha=0.9)
                axes[row, 1].legend(handles=right, loc="lower left", fontsize=8, framealpha=0.9)
        return fig

    numbers = {f"gamma_{i}": _gamma(m) for i, m in enumerate(mains)}
    numbers |= {
        f"cells_{i}": Number("cells [rows, cols] of the steps store drawn", m, "shape:steps", "1")
        for i, m in enumerate(mains)
    }
    caption = (
        "Fig. 8. Dependence on the slope: gamma = 0.016 for A and B, 0.0178 for C and D, 0.019 for E and F. "
        "A, C, E: the domain D (light red), the basin B (dark red), W^cs cap T(H) (green) and the attractor "
        "(black: its periodic points, or fine translucent dots of the chaotic attractor at 0.019 so that B "
        "shows under them). B, D, F: D and the inverse images S^-1(D) (orange) and S^-2(D) (blue). Rotated "
        "frame, each from its own steps store (the report lists its cells)."
    )
    return FigureSpec("fig08_parameters", caption, (*mains, *mans, *atts), draw, numbers)


def _contact_spec(name, gamma, letter_, caption):
    main, att = Need("steps", gamma, "rotated"), Need("attractor", gamma, None)
    con, man = Need("contact", gamma, "rotated"), Need("manifolds", gamma, None)
    numbers = {
        "gamma": _gamma(main),
        "distance": Number(
            "closest approach of the attractor samples to the complement of B",
            con,
            "var:min_distance",
            "rad",
            lower="var:min_distance_lower",
            note="measured by local refinement (walker.metrics.closest_approach); error bar: the finest "
            "local grid's resolution below, the bisection bracket above",
            fmt=".3g",
        ),
        "resolution": Number("spacing of the finest local grid", con, "attr:resolution", "rad", fmt=".2g"),
    }

    def draw(data, shown):
        fig = _regions_figure(data, shown, main, ("D", "B"), manifolds=man, attractor=att)
        ax = fig.axes[0]
        c = data[con]
        cx, cy = to_frame(float(c["contact_theta1"]), float(c["contact_dtheta1"]), "rotated")
        bx, by = to_frame(float(c["boundary_theta1"]), float(c["boundary_dtheta1"]), "rotated")
        (x0, x1), (y0, y1) = grid_window(data[main])
        arrow = FancyArrowPatch(
            (float(cx) - 0.2 * (x1 - x0), float(cy) + 0.1 * (y1 - y0)),
            (float(cx), float(cy)),
            arrowstyle="-|>",
            mutation_scale=14,
            color=COLOR_CONTACT,
            lw=1.6,
            zorder=8,
        )
        ax.add_patch(arrow)
        _contact_inset(ax, c, data[att], (float(cx), float(cy)), (float(bx), float(by)))
        ax.set_title(
            rf"$\gamma = {shown['gamma'].text.replace(' rad', '')}$: closest approach of the attractor "
            f"to the complement of $B$\n= {shown['distance'].text} (measured; finest local grid "
            f"{shown['resolution'].text})",
            fontsize=8.5,
        )
        ax.set_title(letter_, loc="left", fontsize=12, fontweight="bold")
        return fig

    return FigureSpec(name, caption, (main, att, con, man), draw, numbers)


def _contact_inset(ax, c, attractor, contact, outside):
    """A magnified view of the contact point (upper left): B on the finest local grid of the
    measurement, the attractor samples there, the closest sample and the point found outside B;
    ticks in the main panel's coordinates and a scale bar give its size."""
    ins = ax.inset_axes([0.04, 0.58, 0.38, 0.38])
    lx, ly = np.asarray(c["local_x"].values), np.asarray(c["local_y"].values)
    if lx.size > 1:
        hx, hy = 0.5 * (lx[1] - lx[0]), 0.5 * (ly[1] - ly[0])
        ex, ey = np.r_[lx - hx, lx[-1] + hx], np.r_[ly - hy, ly[-1] + hy]
        # the local grid is uniform in the section frame: its cells are quadrilaterals here
        u, v = to_frame(*np.meshgrid(ex, ey), "rotated")
        inside_b = np.asarray(c["local_in_basin"].values, dtype=bool)
        categorical_map(ins, inside_b.astype(np.int8), [COLOR_D, COLOR_B], mesh=(u, v))
        ins.set_xlim(float(u.min()), float(u.max()))
        ins.set_ylim(float(v.min()), float(v.max()))
    au, av = to_frame(attractor["theta1"].values, attractor["dtheta1"].values, "rotated")
    lo_u, hi_u = ins.get_xlim()
    lo_v, hi_v = ins.get_ylim()
    inside = (au >= lo_u) & (au <= hi_u) & (av >= lo_v) & (av <= hi_v)
    ins.scatter(au[inside], av[inside], s=6, c="k", linewidths=0, zorder=5)
    ins.plot(*contact, "o", mfc="none", mec=COLOR_CONTACT, ms=7, mew=1.5, zorder=6)
    ins.plot(*outside, "x", color=COLOR_CONTACT, ms=7, mew=1.8, zorder=7)
    ins.plot([contact[0], outside[0]], [contact[1], outside[1]], color=COLOR_CONTACT, lw=1.0, zorder=6)
    for axis, prune in ((ins.xaxis, None), (ins.yaxis, "lower")):  # clear of each other at the corner
        axis.set_major_locator(MaxNLocator(3, prune=prune))
        axis.get_major_formatter().set_useOffset(False)
    ins.tick_params(labelsize=5.5, length=2, pad=1, direction="in")
    scale_bar(ins, "rad")
    ins.set_title("contact, magnified (finest local grid)", fontsize=6.5, pad=2)
    for sp in ins.spines.values():
        sp.set_edgecolor(COLOR_CONTACT)
    ax.indicate_inset_zoom(ins, edgecolor=COLOR_CONTACT)


def _g(g):
    return f"{g:g}"


SPECS = [
    _basin_spec(
        "fig05a_domain_basin_section",
        "Fig. 5A. Domain D (light red) and basin of attraction B (dark red) on T(H) in (theta1, theta1') "
        "for gamma = 0.011, with the intersection of W^cs and T(H) (green); panel A: the paper's window, "
        "panel B: the region in the blue box, magnified from its own finer grid.",
        GAMMA_MAIN,
        "section",
        zoom_grid="zoom_fig05a",
    ),
    _basin_spec(
        "fig05b_domain_basin_rotated",
        "Fig. 5B. D, B and W^cs cap T(H) for gamma = 0.011 in the rotated frame (theta1 + theta1', "
        "theta1 - theta1'); D is long and thin with one boundary close to W^cs, B is V-shaped with slits and "
        "stripes at the cusp. Panel B: the blue box, magnified from its own finer grid.",
        GAMMA_MAIN,
        "rotated",
        zoom_grid="zoom_fig05b",
    ),
    _preimage_spec(
        "fig06_preimages",
        "Fig. 6. Domain D (light red) and the inverse images S^-1(D) (orange, at least 2 steps) and "
        "S^-2(D) (blue, at least 3 steps) for gamma = 0.011 in the rotated frame.",
        GAMMA_MAIN,
        "rotated",
        ("D", 1, 2),
    ),
    _preimage_spec(
        "fig07_preimage7",
        "Fig. 7. Inverse image S^-7(D) (purple, at least 8 steps) inside D (light red) for gamma = 0.011 "
        "in the window of the paper's Fig. 7; panel B: the region in the red box, magnified from its own "
        "finer grid.",
        GAMMA_MAIN,
        "fig07",
        ("D", 7),
        zoom_grid="zoom_fig07",
        box_color="red",
    ),
    _parameters_spec(),
]

for _letter, _gamma_ in zip("ace", FIG08_GAMMAS, strict=True):
    _next = chr(ord(_letter) + 1)
    SPECS.append(
        _basin_spec(
            f"fig08{_letter}_gamma{_g(_gamma_)}_basin",
            f"Fig. 8{_letter.upper()} alone. gamma = {_g(_gamma_)}: domain D, basin B, W^cs cap T(H) (green) "
            "and the attractor's points (black) in the rotated frame.",
            _gamma_,
            "rotated",
            with_attractor=True,
        )
    )
    SPECS.append(
        _preimage_spec(
            f"fig08{_next}_gamma{_g(_gamma_)}_preimages",
            f"Fig. 8{_next.upper()} alone. gamma = {_g(_gamma_)}: domain D and the inverse images S^-1(D), "
            "S^-2(D) in the rotated frame.",
            _gamma_,
            "rotated",
            ("D", 1, 2),
        )
    )

for _letter, _gamma_ in zip("AB", FIG13_GAMMAS, strict=True):
    SPECS.append(
        _contact_spec(
            f"fig13{_letter.lower()}_crisis_gamma{_g(_gamma_)}",
            _gamma_,
            _letter,
            f"Fig. 13{_letter}. Chaotic attractor (black) against the basin B (dark red) and the domain D "
            f"for gamma = {_g(_gamma_)}, before the boundary crisis. The red arrow marks the attractor "
            "sample closest to the complement of B; the inset magnifies it on the measurement's finest "
            "local grid (ticks in the panel's coordinates, scale bar in rad), with the nearest point found "
            "outside B (red cross). The distance in the title is "
            "measured, not gridded (walker.metrics.closest_approach: local grids of the plain rule, then "
            "bisection), over the attractor store's samples, with its error bar.",
        )
    )
