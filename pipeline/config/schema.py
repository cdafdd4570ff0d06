"""The configuration schema: one dataclass per section, every field with its documentation and check.

Hydra composes ``conf/config.yaml`` over :class:`Config` (registered as ``walkbasin_schema``), so
unknown keys and wrong types are refused while composing. Each field's ``metadata`` holds ``doc``
(what it is) and ``check`` (a :mod:`pipeline.config.checks` object: what values are allowed), and
each section's ``relations(section, cfg)`` checks what involves several fields (a window inside
T(H), a chunk dividing the grid); :func:`pipeline.config.validate` runs them all, and
``docs/configuration.md`` is generated from the same metadata.

Chunk rule: ``grid.chunk`` must divide ``grid.shape`` exactly in both directions, so that every tile
is exactly one zarr chunk and no two writers share a chunk.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from walker.paper import GAMMA_MAIN, ROTATED_WINDOW, SECTION_WINDOW

from .checks import Address, Choice, Flag, Integer, ListOf, Number, Pair, Root, Text, Window, fail
from .presets import known_grids

__all__ = [
    "TASKS",
    "BASIN_STAGES",
    "FRAMES",
    "MAX_POINTS",
    "MAX_TILES",
    "GridConf",
    "StepsConf",
    "IntegratorConf",
    "OutputConf",
    "DaskConf",
    "AttractorConf",
    "PreimageConf",
    "LinearizedConf",
    "ManifoldsConf",
    "ContactConf",
    "MetricsConf",
    "SweepConf",
    "TerrainConf",
    "FiguresConf",
    "ExperimentConf",
    "Config",
    "integrator_settings",
]

TASKS = ("basin", "crisis", "figures", "paper", "metrics-table", "terrain")
# Per-gamma data stages of task=basin, in order.
BASIN_STAGES = ("steps", "attractor", "manifolds", "preimage", "linearized", "contact", "metrics")
FRAMES = ("rotated", "section")
# Sizes beyond these are mistakes, not experiments: the 2-D coordinates alone of 8192^2 points take
# 1 GiB, and every tile is one dask task and one file per variable.
MAX_POINTS = 8192 * 8192
MAX_TILES = 65536
SLOPE = Number(0.0, 0.1, lo_open=True, hi_open=True, what="a finite slope")


def meta(doc: str, check) -> dict:
    """Field metadata: ``doc`` (what the key is) and ``check`` (what it allows)."""
    return {"doc": doc, "check": check}


def _tiling(prefix: str, shape, chunk) -> None:
    rows, cols = shape
    if rows * cols > MAX_POINTS:
        fail(f"{prefix}.shape", f"[rows, cols] of positive integers with rows * cols <= {MAX_POINTS}", shape)
    crow, ccol = chunk
    if crow > rows or ccol > cols or rows % crow or cols % ccol:
        fail(f"{prefix}.chunk", f"[rows, cols] dividing {prefix}.shape {[rows, cols]} exactly", [crow, ccol])
    if (rows // crow) * (cols // ccol) > MAX_TILES:
        fail(f"{prefix}.chunk", f"[rows, cols] giving at most {MAX_TILES} tiles", [crow, ccol])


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
        _tiling("grid", g["shape"], g["chunk"])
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
class AttractorConf:
    n_transient: int = field(
        default=2000, metadata=meta("strides dropped before sampling", Integer(0, 10**8))
    )
    n_samples: int = field(
        default=20000,
        metadata=meta("attractor samples (also early capture's at a chaotic one)", Integer(1, 10**7)),
    )
    seed: int = field(default=0, metadata=meta("seed of the start's perturbation", Integer(0, 2**63 - 1)))
    max_period: int = field(default=64, metadata=meta("longest period detected", Integer(1, 10**5)))


@dataclass
class PreimageConf:
    """Grid of heelstrike points (theta1-, theta1'-) on H for T^-1(D)."""

    theta1: list[float] = field(
        default_factory=lambda: [-0.45, -0.1],
        metadata=meta("theta1- range (H has theta1- < 0)", Window(hi_max=0.0)),
    )
    dtheta1: list[float] = field(
        default_factory=lambda: [-0.5, -0.1], metadata=meta("theta1'- range", Window())
    )
    shape: list[int] = field(default_factory=lambda: [256, 256], metadata=meta("cells [rows, cols]", Pair()))
    chunk: list[int] = field(default_factory=lambda: [128, 128], metadata=meta("tile [rows, cols]", Pair()))
    n_max: int = field(default=3, metadata=meta("steps counted from T(point)", Integer(1, 32767)))

    @staticmethod
    def relations(p: dict, cfg: dict) -> None:
        _tiling("preimage", p["shape"], p["chunk"])


@dataclass
class LinearizedConf:
    n: int = field(default=400, metadata=meta("points along PQ", Integer(2, 10**6)))


@dataclass
class ManifoldsConf:
    n: int = field(default=200, metadata=meta("points of W^cs cap T(H)", Integer(2, 10**6)))
    theta1: list[float] = field(
        default_factory=lambda: [0.05, 1.0],
        metadata=meta("theta1 range of W^cs cap T(H) (above gamma)", Window()),
    )
    bisect_tol: float = field(
        default=1e-12, metadata=meta("bisection tolerance (rad / sqrt(l/g))", Number(1e-300, 1.0))
    )
    branch_points: int = field(
        default=200, metadata=meta("points per saddle branch (Fig. 3)", Integer(2, 10**6))
    )
    branch_span: float = field(
        default=1.2, metadata=meta("|theta1 - gamma| of the branches (rad)", Number(1e-6, 3.0))
    )

    @staticmethod
    def relations(m: dict, cfg: dict) -> None:
        if m["theta1"][0] <= cfg["gamma"]:
            fail(
                "manifolds.theta1",
                "[low, high] with gamma < low < high (W^cs cap T(H) has theta1 > gamma)",
                m["theta1"],
            )


@dataclass
class ContactConf:
    """The closest approach of the attractor to the complement of B (walker.metrics.closest_approach)."""

    cells: int = field(default=48, metadata=meta("points per side of each local grid", Integer(4, 512)))
    levels: int = field(default=4, metadata=meta("local grids at most", Integer(1, 20)))
    rays: int = field(
        default=16, metadata=meta("segments bisected from the closest samples", Integer(1, 1000))
    )
    starts: int = field(
        default=3,
        metadata=meta(
            "candidate contacts refined (well-separated nearest cells of the grid)", Integer(1, 64)
        ),
    )
    rel_tol: float = field(
        default=1e-3,
        metadata=meta("bisection bracket relative to the distance", Number(1e-9, 0.1)),
    )


@dataclass
class MetricsConf:
    n_bins: int = field(default=40, metadata=meta("bins along W^cs for the widths", Integer(1, 10**5)))
    n_preimages: int = field(
        default=7,
        metadata=meta(
            "areas of S^-n(D) for n = 1..n_preimages",
            Integer(0, lambda c: c["steps"]["n_max"] - 1, bounds="[0, steps.n_max - 1]"),
        ),
    )
    n_classes: int = field(
        default=3,
        metadata=meta(
            "basin-entropy labels: falls after 0..K-1 steps, after >= K, in B",
            Integer(0, lambda c: c["steps"]["n_max"], bounds="[0, steps.n_max]"),
        ),
    )
    entropy_box: int = field(
        default=8,
        metadata=meta(
            "box side of the basin entropy (grid points)",
            Integer(2, lambda c: min(c["grid"]["shape"]), bounds="[2, min(grid.shape)]"),
        ),
    )
    alpha_fit: str = field(
        default="linear",
        metadata=meta(
            "shifts alpha is fitted on: the largest linear region of log f, or all", Choice(("linear", "all"))
        ),
    )
    alpha_tol: float = field(
        default=0.25,
        metadata=meta("relative tolerance of that region", Number(0.0, 1.0, lo_open=True, hi_open=True)),
    )


@dataclass
class SweepConf:
    """The crisis sweep (task=crisis): attractors over gamma, period doublings, gamma_c, lifetimes."""

    gamma: list[float] = field(
        default_factory=lambda: [0.009, 0.0195],
        metadata=meta("slopes of the bifurcation diagram", Window(lo_min=0.0, hi_max=0.1)),
    )
    n_gamma: int = field(default=200, metadata=meta("slopes in the diagram", Integer(2, 10**5)))
    n_transient: int = field(default=1000, metadata=meta("strides dropped per slope", Integer(0, 10**8)))
    n_samples: int = field(default=200, metadata=meta("samples per slope", Integer(1, 10**6)))
    n_doublings: int = field(default=3, metadata=meta("period doublings to locate", Integer(0, 8)))
    gamma_ref: float = field(default=0.019, metadata=meta("slope of the crisis criterion's starts", SLOPE))
    crisis_bracket: list[float] = field(
        default_factory=lambda: [0.0190, 0.0195],
        metadata=meta("bracket of the crisis bisection", Window(lo_min=0.0, hi_max=0.1)),
    )
    crisis_tol: float = field(
        default=1e-6, metadata=meta("width of the final bracket (rad)", Number(1e-15, 0.1))
    )
    crisis_steps: int = field(
        default=5000, metadata=meta("steps the criterion's starts must take", Integer(1, 32767))
    )
    crisis_seeds: int = field(
        default=20, metadata=meta("perturbed starts of the criterion", Integer(1, 10**5))
    )
    lifetime_offsets: list[float] = field(
        default_factory=lambda: [1e-5, 3e-5, 1e-4, 3e-4, 1e-3],
        metadata=meta(
            "slopes gamma_c + offset of the transient lifetimes",
            ListOf(Number(0.0, 0.1, lo_open=True, hi_open=True, what="a positive offset")),
        ),
    )
    n_lifetimes: int = field(default=100, metadata=meta("transients per offset", Integer(1, 10**6)))
    lifetime_n_max: int = field(default=20000, metadata=meta("cap on a transient (steps)", Integer(1, 32767)))
    distance_every: int = field(
        default=20,
        metadata=meta("distance to the complement of B at every k-th slope (0 = none)", Integer(0)),
    )
    distance_gammas: list[float] = field(
        default_factory=lambda: [0.0185, 0.0187, 0.0189, 0.019, 0.01902, 0.01903],
        metadata=meta("more slopes of those distances, near the crisis", ListOf(SLOPE)),
    )
    distance_grid: str = field(
        default="default",
        metadata=meta("grid preset of those distances", Choice(known_grids, prefix="a preset: ")),
    )

    @staticmethod
    def relations(s: dict, cfg: dict) -> None:
        room = 0.1 - s["crisis_bracket"][1]
        if any(off >= room for off in s["lifetime_offsets"]):
            fail(
                "sweep.lifetime_offsets",
                f"positive offsets below 0.1 - sweep.crisis_bracket[1] = {room:g} (gamma_c + offset < 0.1)",
                s["lifetime_offsets"],
            )


@dataclass
class TerrainConf:
    """Rough terrain (task=terrain): every step on its own slope N(gamma, sigma^2), truncated to
    (0, 0.1) (walker.terrain). Monte Carlo and the Markov chain at each sigma, from the attractor;
    a map of the steps to fall over a grid of the window at one sigma."""

    sigmas: list[float] = field(
        default_factory=lambda: [0.0007, 0.001, 0.0015, 0.002, 0.003],
        metadata=meta(
            "slope spreads sigma (rad)", ListOf(Number(0.0, 0.05, lo_open=True, what="a slope spread"))
        ),
    )
    walkers: int = field(
        default=2000,
        metadata=meta(
            "Monte Carlo walkers from the attractor per sigma (8 bytes each are kept)", Integer(1, 10**7)
        ),
    )
    n_max: int = field(default=32767, metadata=meta("steps per round of a walk", Integer(1, 32767)))
    rounds: int = field(
        default=16,
        metadata=meta("rounds a walk is continued for (survivors restart from their end)", Integer(1, 64)),
    )
    seed: int = field(
        default=0, metadata=meta("key of the slopes' counter-based stream (Philox)", Integer(0, 2**63 - 1))
    )
    chain_cells: int = field(
        default=256, metadata=meta("Markov chain: cells per axis of its box", Integer(8, 2048))
    )
    chain_samples: int = field(
        default=1, metadata=meta("Markov chain: sample points per cell edge", Integer(1, 8))
    )
    chain_slopes: int = field(
        default=64, metadata=meta("Markov chain: slope quadrature nodes", Integer(4, 1024))
    )
    map_sigma: float = field(
        default=0.001,
        metadata=meta("sigma of the map (rad)", Number(0.0, 0.05, lo_open=True, what="a slope spread")),
    )
    map_walkers: int = field(
        default=64, metadata=meta("walkers per grid point of the map", Integer(1, 10**5))
    )
    map_survive: int = field(
        default=100, metadata=meta("steps whose survival probability the map gives", Integer(0))
    )
    map_n_max: int = field(default=2000, metadata=meta("cap on a walk of the map (steps)", Integer(1, 32767)))
    map_shape: list[int] = field(
        default_factory=lambda: [256, 256],
        metadata=meta("map grid cells [rows, cols] (grid's window)", Pair()),
    )
    map_chunk: list[int] = field(
        default_factory=lambda: [64, 64], metadata=meta("map tile [rows, cols]", Pair())
    )

    @staticmethod
    def relations(t: dict, cfg: dict) -> None:
        if not t["sigmas"]:
            fail("terrain.sigmas", "a non-empty list of slope spreads", t["sigmas"])
        _tiling("terrain.map", t["map_shape"], t["map_chunk"])
        if t["map_survive"] > t["map_n_max"]:
            fail(
                "terrain.map_survive",
                f"an integer in [0, terrain.map_n_max] = [0, {t['map_n_max']}]",
                t["map_survive"],
            )
        if t["map_walkers"] * t["map_chunk"][0] * t["map_chunk"][1] > 2**31:
            fail(
                "terrain.map_walkers",
                "a number of walkers whose tile (map_walkers x map_chunk points) stays below 2^31",
                t["map_walkers"],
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


@dataclass
class Config:
    gamma: float = field(default=GAMMA_MAIN, metadata=meta("the slope (rad)", SLOPE))
    task: str = field(default="basin", metadata=meta("what to run", Choice(TASKS)))
    stages: list[str] = field(
        default_factory=list,
        metadata=meta("the stages of task=basin", ListOf(Choice(BASIN_STAGES), empty="empty = all")),
    )
    grid: GridConf = field(default_factory=GridConf)
    steps: StepsConf = field(default_factory=StepsConf)
    integrator: IntegratorConf = field(default_factory=IntegratorConf)
    output: OutputConf = field(default_factory=OutputConf)
    dask: DaskConf = field(default_factory=DaskConf)
    attractor: AttractorConf = field(default_factory=AttractorConf)
    preimage: PreimageConf = field(default_factory=PreimageConf)
    linearized: LinearizedConf = field(default_factory=LinearizedConf)
    manifolds: ManifoldsConf = field(default_factory=ManifoldsConf)
    contact: ContactConf = field(default_factory=ContactConf)
    metrics: MetricsConf = field(default_factory=MetricsConf)
    sweep: SweepConf = field(default_factory=SweepConf)
    terrain: TerrainConf = field(default_factory=TerrainConf)
    figures: FiguresConf = field(default_factory=FiguresConf)
    experiment: ExperimentConf = field(default_factory=ExperimentConf)
