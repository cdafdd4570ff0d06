"""The sections of the analysis stages: attractor, preimage, linearized, manifolds, contact, metrics,
the crisis sweep and rough terrain."""

from __future__ import annotations

from dataclasses import dataclass, field

from walker.limits import CELLS_MAX, CELLS_MIN
from walker.models import MODELS

from ..checks import Choice, Integer, ListOf, Number, Pair, Window, fail
from ..presets import known_grids
from .fields import SLOPE, check_tiling, meta

__all__ = [
    "AttractorConf",
    "PreimageConf",
    "LinearizedConf",
    "ManifoldsConf",
    "ContactConf",
    "MetricsConf",
    "SweepConf",
    "TerrainConf",
    "RobustnessConf",
]


# Every model's parameters (walker.models.MODELS): the axes a sweep may take besides gamma.
_MODEL_PARAMETERS = tuple(dict.fromkeys(p.name for ctor in MODELS.values() for p in ctor().parameters))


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
        check_tiling("preimage.", p["shape"], p["chunk"])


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
    parameter: str = field(
        default="gamma",
        metadata=meta(
            "the sweep's axis: gamma, or a parameter of the model (at the slope gamma)",
            Choice(("gamma", *_MODEL_PARAMETERS)),
        ),
    )
    values: list[float] = field(
        default_factory=lambda: [0.0, 2.0],
        metadata=meta("[lo, hi] of a model parameter's sweep", Window(hi_max=1e6)),
    )
    n_values: int = field(default=41, metadata=meta("values in a model parameter's sweep", Integer(2, 10**5)))
    parameter_bracket: list[float] = field(
        default_factory=list,
        metadata=meta(
            "bracket of a model parameter's crisis bisection ([] = none)", ListOf(Number(0.0, 1e6))
        ),
    )
    parameter_tol: float = field(
        default=1e-4, metadata=meta("width of a model parameter's final crisis bracket", Number(1e-15, 1e6))
    )

    @staticmethod
    def relations(s: dict, cfg: dict) -> None:
        if s["parameter"] != "gamma":
            from ..model import model_of

            model = model_of(cfg)
            if s["parameter"] not in model.params:
                fail(
                    "sweep.parameter",
                    f"gamma or a parameter of model {model.name} ({', '.join(model.params) or 'none'})",
                    s["parameter"],
                )
            pb = s["parameter_bracket"]
            if pb and not (len(pb) == 2 and pb[0] < pb[1]):
                fail("sweep.parameter_bracket", "[] or [lo, hi] with lo < hi", pb)
            for v in (*s["values"], *pb):
                try:
                    model.replace(**{s["parameter"]: v})
                except ValueError as exc:
                    fail(f"sweep.{s['parameter']}", str(exc), v)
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
        default=256,
        metadata=meta("Markov chain: cells per axis of its box", Integer(CELLS_MIN, CELLS_MAX)),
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
        check_tiling("terrain.map_", t["map_shape"], t["map_chunk"])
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


def _phases() -> list[float]:
    return [round(0.05 + 0.1 * k, 10) for k in range(10)]


@dataclass
class RobustnessConf:
    """How far each gait is from falling (task=robustness, walker.robustness): the three-outcome map
    and its Wada test over the steps store, the minimal fatal perturbation, the fatal push along the
    step, the gait sensitivity norm and local basin stability, from the stable gait (or from the
    attractor's points where the period-1 gait is unstable)."""

    n_max: int = field(
        default=200,
        metadata=meta("steps a perturbed walker must take not to count as fallen", Integer(1, 32767)),
    )
    resolution: float = field(
        default=1e-4, metadata=meta("bracket width of a fatal radius or push (rad)", Number(1e-9, 0.1))
    )
    r_max: float = field(
        default=0.5,
        metadata=meta(
            "largest perturbation searched (rad; larger: none found)", Number(0.0, 5.0, lo_open=True)
        ),
    )
    n_directions: int = field(
        default=64, metadata=meta("directions of the minimal fatal perturbation's scan", Integer(4, 4096))
    )
    phases: list[float] = field(
        default_factory=_phases,
        metadata=meta(
            "phases of the fatal push (fractions of the step time)",
            ListOf(Number(0.0, 1.0, hi_open=True, what="a fraction of the step time")),
        ),
    )
    gsn_steps: int = field(
        default=60,
        metadata=meta("steps of each indicator summed in the gait sensitivity norm", Integer(1, 10**5)),
    )
    lbs_radii: list[float] = field(
        default_factory=lambda: [0.0025, 0.005, 0.01, 0.02],
        metadata=meta(
            "radii of local basin stability (rad)",
            ListOf(Number(0.0, 5.0, lo_open=True, what="a radius")),
        ),
    )
    lbs_samples: int = field(
        default=1000,
        metadata=meta("Monte Carlo samples per radius of local basin stability", Integer(1, 10**7)),
    )
    seed: int = field(
        default=0, metadata=meta("key of local basin stability's samples (Philox)", Integer(0, 2**63 - 1))
    )
    wada_q: int = field(
        default=3, metadata=meta("refinement steps q of the Wada test (0: the grid alone)", Integer(0, 12))
    )
    entropy_box: int = field(
        default=8,
        metadata=meta(
            "box side of the three-outcome basin entropy (grid points)",
            Integer(2, lambda c: min(c["grid"]["shape"]), bounds="[2, min(grid.shape)]"),
        ),
    )
    max_points: int = field(
        default=16,
        metadata=meta(
            "attractor points the perturbations are measured from at a chaotic attractor (evenly spaced)",
            Integer(1, 10**4),
        ),
    )
    sigma: float = field(
        default=0.001,
        metadata=meta(
            "slope spread of the mean steps to fall on rough terrain (rad; the terrain store at it)",
            Number(0.0, 0.05, lo_open=True, what="a slope spread"),
        ),
    )

    @staticmethod
    def relations(r: dict, cfg: dict) -> None:
        if not r["phases"]:
            fail("robustness.phases", "a non-empty list of fractions of the step time in [0, 1)", r["phases"])
        if not r["lbs_radii"]:
            fail("robustness.lbs_radii", "a non-empty list of positive radii", r["lbs_radii"])
        if r["resolution"] >= r["r_max"]:
            fail(
                "robustness.resolution",
                f"a bracket width below robustness.r_max = {r['r_max']:g}",
                r["resolution"],
            )
