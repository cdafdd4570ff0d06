"""Figures of the domain D, the basin B and the inverse images S^-n(D) on T(H) (paper Figs. 5-8, 13).

All read a ``steps`` store (D = steps >= 1, S^-n(D) = steps >= n + 1, B = in_basin); some add the
W^cs curve of a ``manifolds`` store, the samples of an ``attractor`` store, a finer ``zoom`` steps store
for the magnified panel, or the contact point of a ``contact`` store.
"""

from __future__ import annotations

from matplotlib.patches import FancyArrowPatch

from walker.paper import GAMMA_MAIN, ROTATED_WINDOW, SECTION_WINDOW

from .base import (
    COLOR_BOX,
    FigureSpec,
    Need,
    draw_attractor,
    draw_regions,
    draw_wcs,
    frame_of,
    grid_window,
    new_figure,
    scalar,
    set_window,
    steps_layers,
    to_frame,
    zoom_box,
    zoom_panel,
)

FIG08_GAMMAS = (0.016, 0.0178, 0.019)
FIG13_GAMMAS = (0.0187, 0.01903)


def _check_frame(ds, frame, what):
    if frame_of(ds) != frame:
        raise ValueError(f"{what}: expected a steps store in the {frame!r} frame, got {frame_of(ds)!r}")


def _regions_figure(
    data, main, window, frame, which, *, zoom=None, manifolds=None, attractor=None, box_color=COLOR_BOX
):
    """Main panel (paper window) of nested regions, optional W^cs and attractor, optional zoom panel."""
    ds = data[main]
    _check_frame(ds, frame, main)
    window = grid_window(ds) if window is None else window
    if zoom is not None:
        fig = new_figure(10.5, 5.0)
        ax, zax = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.15, 1.0]})
    else:
        fig = new_figure(6.4, 5.0)
        ax, zax = fig.subplots(), None
    handles = draw_regions(ax, ds, steps_layers(ds, which))
    if manifolds is not None:
        handles.append(draw_wcs(ax, data[manifolds], frame))
    if attractor is not None:
        handles.append(draw_attractor(ax, data[attractor], frame))
    set_window(ax, window, frame)
    ax.set_title(rf"$\gamma = {float(ds.attrs.get('gamma', main.gamma)):g}$", fontsize=10)
    if zax is not None:
        zds = data[zoom]
        zoom_box(ax, zds, frame, box_color)
        zoom_panel(zax, zds, steps_layers(zds, which), data[manifolds] if manifolds else None, box_color)
    ax.legend(handles=handles, loc="lower left", fontsize=9, framealpha=0.9)
    return fig


def _spec(name, caption, needs, draw):
    return FigureSpec(name=name, caption=caption, needs=tuple(needs), draw=draw)


def _basin_spec(name, caption, gamma, grid, window, frame, zoom_grid=None, with_attractor=False):
    main = Need("steps", gamma, grid)
    man = Need("manifolds", gamma, None)
    zoom = Need("steps", gamma, zoom_grid) if zoom_grid else None
    att = Need("attractor", gamma, None) if with_attractor else None
    needs = [n for n in (main, zoom, man, att) if n is not None]

    def draw(data):
        return _regions_figure(data, main, window, frame, ("D", "B"), zoom=zoom, manifolds=man, attractor=att)

    return _spec(name, caption, needs, draw)


def _preimage_spec(name, caption, gamma, grid, window, which, zoom_grid=None, box_color=COLOR_BOX):
    main = Need("steps", gamma, grid)
    zoom = Need("steps", gamma, zoom_grid) if zoom_grid else None
    needs = [n for n in (main, zoom) if n is not None]

    def draw(data):
        return _regions_figure(data, main, window, "rotated", which, zoom=zoom, box_color=box_color)

    return _spec(name, caption, needs, draw)


def _contact_spec(name, gamma, caption):
    main, att, con = (
        Need("steps", gamma, "rotated"),
        Need("attractor", gamma, None),
        Need("contact", gamma, None),
    )
    man = Need("manifolds", gamma, None)

    def draw(data):
        fig = _regions_figure(data, main, ROTATED_WINDOW, "rotated", ("D", "B"), manifolds=man, attractor=att)
        ax = fig.axes[0]
        c = data[con]
        cx, cy = to_frame(scalar(c, "contact_theta1"), scalar(c, "contact_dtheta1"), "rotated")
        bx, by = to_frame(scalar(c, "boundary_theta1"), scalar(c, "boundary_dtheta1"), "rotated")
        dist = scalar(c, "min_distance")
        ax.plot([bx], [by], marker="x", color="red", ms=7, mew=1.8, ls="none", zorder=7)
        arrow = FancyArrowPatch(
            (float(cx) - 0.012, float(cy) + 0.08),
            (float(cx), float(cy)),
            arrowstyle="-|>",
            mutation_scale=14,
            color="red",
            lw=1.6,
            zorder=8,
        )
        ax.add_patch(arrow)
        ax.set_title(
            rf"$\gamma = {float(c.attrs.get('gamma', gamma)):g}$: closest approach of the attractor to the "
            rf"complement of $B$ = {dist:.3g}",
            fontsize=9,
        )
        return fig

    return _spec(name, caption, (main, att, con, man), draw)


def _g(g):
    return f"{g:g}"


SPECS = [
    _basin_spec(
        "fig05a_domain_basin_section",
        "Fig. 5A. Domain D (light red) and basin of attraction B (dark red) on T(H) in "
        r"(theta1, theta1') for gamma = 0.011, with the intersection of W^cs and T(H) (green). "
        "The region in the blue box is magnified in the right panel, drawn from its own finer grid.",
        GAMMA_MAIN,
        "section",
        SECTION_WINDOW,
        "section",
        zoom_grid="zoom_fig05a",
    ),
    _basin_spec(
        "fig05b_domain_basin_rotated",
        "Fig. 5B. D, B and W^cs cap T(H) for gamma = 0.011 in the rotated frame "
        "(theta1 + theta1', theta1 - theta1'); D is long and thin with one boundary close to W^cs, B is "
        "V-shaped with slits and stripes at the cusp. The blue box is magnified from its own finer grid.",
        GAMMA_MAIN,
        "rotated",
        ROTATED_WINDOW,
        "rotated",
        zoom_grid="zoom_fig05b",
    ),
    _preimage_spec(
        "fig06_preimages",
        "Fig. 6. Domain D (light red) and the inverse images S^-1(D) (orange, at least 2 steps) and "
        "S^-2(D) (blue, at least 3 steps) for gamma = 0.011 in the rotated frame.",
        GAMMA_MAIN,
        "rotated",
        ROTATED_WINDOW,
        ("D", 1, 2),
    ),
    _preimage_spec(
        "fig07_preimage7",
        "Fig. 7. Inverse image S^-7(D) (purple, at least 8 steps) inside D (light red) for gamma = 0.011; "
        "the region in the red box is magnified in the right panel from its own finer grid.",
        GAMMA_MAIN,
        "fig07",
        None,  # the fig07 grid's own window
        ("D", 7),
        zoom_grid="zoom_fig07",
        box_color="red",
    ),
]

for _letter, _gamma in zip("ace", FIG08_GAMMAS, strict=True):
    _next = chr(ord(_letter) + 1)
    SPECS.append(
        _basin_spec(
            f"fig08{_letter}_gamma{_g(_gamma)}_basin",
            f"Fig. 8{_letter.upper()}. gamma = {_g(_gamma)}: domain D, basin B, W^cs cap T(H) (green) "
            "and the attractor's points (black) in the rotated frame.",
            _gamma,
            "rotated",
            ROTATED_WINDOW,
            "rotated",
            with_attractor=True,
        )
    )
    SPECS.append(
        _preimage_spec(
            f"fig08{_next}_gamma{_g(_gamma)}_preimages",
            f"Fig. 8{_next.upper()}. gamma = {_g(_gamma)}: domain D and the inverse images S^-1(D), "
            "S^-2(D) in the rotated frame.",
            _gamma,
            "rotated",
            ROTATED_WINDOW,
            ("D", 1, 2),
        )
    )

for _letter, _gamma in zip("ab", FIG13_GAMMAS, strict=True):
    SPECS.append(
        _contact_spec(
            f"fig13{_letter}_crisis_gamma{_g(_gamma)}",
            _gamma,
            f"Fig. 13{_letter.upper()}. Chaotic attractor (black) against the basin B (dark red) and the "
            f"domain D for gamma = {_g(_gamma)}, before the boundary crisis; the red arrow marks the "
            "attractor point closest to the complement of B and the red cross the nearest point outside B.",
        )
    )
