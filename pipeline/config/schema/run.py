"""The sections that say how to run: the grid, the step count, the integrator, where the stores go,
dask, the figures and the experiment."""

from __future__ import annotations

from dataclasses import dataclass, field

from walker.paper import ROTATED_WINDOW, SECTION_WINDOW

from ..checks import Address, Choice, Flag, Integer, ListOf, Number, Pair, Root, Text, Window, fail
from ..presets import known_grids
from .fields import SLOPE, check_tiling, meta

__all__ = [
    "FRAMES",
    "GridConf",
    "StepsConf",
    "IntegratorConf",
    "OutputConf",
    "DaskConf",
    "FiguresConf",
    "ExperimentConf",
    "integrator_settings",
]

FRAMES = ("rotated", "section")


@dataclass
class GridConf:
    """Grid of starting points on T(H): a window of one frame, cell centres of ``shape`` cells."""

    frame: str = field(default="rotated", metadata=meta("the frame of the window", Choice(FRAMES)))
    u: list[float] = field(
        default_factory=lambda: list(ROTATED_WINDOW[0]),
        metadata=meta("u = theta1 + theta1' range of the window (rotated frame)", Window()),
    )
    v: list[float] = field(
        default_factory=lambda: list(ROTATED_WINDOW[1]),
        metadata=meta("v = theta1 - theta1' range of the window (rotated frame)", Window()),
    )
    theta1: list[float] = field(
        default_factory=lambda: list(SECTION_WINDOW[0]),
        metadata=meta(
            "theta1 range of the window (section frame)", Window(lo_min=0.0, note="T(H) has theta1 > 0")
        ),
    )
    dtheta1: list[float] = field(
        default_factory=lambda: list(SECTION_WINDOW[1]),
        metadata=meta("theta1' range of the window (section frame)", Window()),
    )
    shape: list[int] = field(default_factory=lambda: [512, 512], metadata=meta("cells [rows, cols]", Pair()))
    chunk: list[int] = field(
        default_factory=lambda: [128, 128],
        metadata=meta("tile [rows, cols]: one zarr chunk, one dask task; divides grid.shape", Pair()),
    )
    refine: int = field(
        default=1,
        metadata=meta("boundary refinement: coarse lattice every refine-th point (1 = off)", Integer(1, 64)),
    )
    refine_margin: int = field(
        default=1,
        metadata=meta("coarse cells around a cell that must agree too (refine > 1)", Integer(0, 64)),
    )
    refine_audit: float = field(
        default=0.0,
        metadata=meta(
            "probability of computing a filled point to measure refinement's errors (refine > 1)",
            Number(0.0, 1.0, what="a probability"),
        ),
    )

    @staticmethod
    def relations(g: dict, cfg: dict) -> None:
        # the other frame's window is not used, but must still be well formed (it is checked above)
        check_tiling("grid.", g["shape"], g["chunk"])
        crow, ccol = g["chunk"]
        if crow % g["refine"] or ccol % g["refine"]:
            fail("grid.refine", f"an integer in [1, 64] dividing grid.chunk {[crow, ccol]}", g["refine"])


@dataclass
class StepsConf:
    n_max: int = field(default=200, metadata=meta("the cap on the steps counted", Integer(1, 32767)))
    basin_check: int = field(
        default=50,
        metadata=meta(
            "the paper's second count; B = points that walked n_max (so both counts agree)",
            Integer(1, lambda c: c["steps"]["n_max"] - 1, bounds="[1, steps.n_max - 1]"),
        ),
    )
    capture: bool = field(
        default=True,
        metadata=meta(
            "decide B early near the attractor (needs the attractor stage); false = plain rule", Flag()
        ),
    )
    capture_region: str = field(
        default="ellipse",
        metadata=meta(
            "stable periodic orbit: measured ellipses, or the ball of capture_scale",
            Choice(("ellipse", "ball")),
        ),
    )
    capture_scale: float = field(
        default=1e-6,
        metadata=meta(
            "walker.capture_radius scale of the ball", Number(0.0, 1e-3, lo_open=True, hi_open=True)
        ),
    )
    capture_sample_radius: float = field(
        default=1e-6,
        metadata=meta(
            "ball around the attractor's samples when it is not a stable periodic orbit (0 = off)",
            Number(0.0, 1e-3, hi_open=True),
        ),
    )


@dataclass
class IntegratorConf:
    order: int = field(default=20, metadata=meta("Taylor order", Integer(2, 40)))
    tol: float = field(
        default=1e-14, metadata=meta("absolute bound on the last Taylor terms of a step", Number(1e-30, 1e-3))
    )
    h_max: float = field(default=1.0, metadata=meta("largest step (sqrt(l/g))", Number(1e-3, 10.0)))
    t_max: float = field(
        default=60.0,
        metadata=meta("a step without heelstrike by then is a fall (sqrt(l/g))", Number(1e-3, 1e4)),
    )
    dt_scan: float = field(
        default=0.05,
        metadata=meta("longest sub-interval scanned for heelstrikes (sqrt(l/g))", Number(1e-4, 10.0)),
    )


def integrator_settings(integrator: dict):
    """``walker.IntegratorSettings`` of the ``integrator`` config section (a plain dict)."""
    from walker import IntegratorSettings

    return IntegratorSettings(
        order=int(integrator["order"]),
        tol=float(integrator["tol"]),
        h_max=float(integrator["h_max"]),
        t_max=float(integrator["t_max"]),
        dt_scan=float(integrator["dt_scan"]),
    )


@dataclass
class OutputConf:
    root: str = field(
        default="outputs",
        metadata=meta(
            "where stores go: a writable directory (created if needed) or an fsspec URL (s3://...)",
            Root(),
        ),
    )


@dataclass
class DaskConf:
    address: str = field(
        default="",
        metadata=meta(
            "empty = in-process threads; tcp://host:port = a dask.distributed scheduler", Address()
        ),
    )
    num_workers: int = field(
        default=0,
        metadata=meta("threads of the local scheduler; 0 = one per core plus one", Integer(0, 4096)),
    )


@dataclass
class FiguresConf:
    dpi: int = field(default=200, metadata=meta("resolution of the PNGs", Integer(10, 2400)))
    formats: list[str] = field(
        default_factory=lambda: ["png", "pdf"],
        metadata=meta("files per figure", ListOf(Choice(("png", "pdf", "svg")))),
    )
    only: list[str] = field(
        default_factory=list,
        metadata=meta("names of the figures to draw (empty = all)", ListOf(Text(nonempty=True))),
    )


@dataclass
class ExperimentConf:
    name: str = field(default="", metadata=meta("set by +experiment=NAME", Text()))
    gammas: list[float] = field(
        default_factory=list, metadata=meta("the slopes of task=paper / metrics-table", ListOf(SLOPE))
    )
    grids: list[str] = field(
        default_factory=list,
        metadata=meta("extra grid presets of task=paper", ListOf(Choice(known_grids, prefix="a preset: "))),
    )
    grid_override: str = field(
        default="",
        metadata=meta(
            "a preset whose shape and chunk replace every grid's (each keeps its window)",
            Choice(lambda: ("", *known_grids()), prefix="empty or a preset: "),
        ),
    )
