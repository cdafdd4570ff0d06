"""Structured-config schema of the pipeline, with range checks that give one clear line per mistake.

Hydra composes ``conf/config.yaml`` on top of :class:`Config` (registered as ``walkbasin_schema``),
so unknown keys and wrong types are refused while composing; :func:`validate` then checks ranges
and relations (a reversed window, a chunk that does not divide the grid, ...). Every refusal is a
:class:`ConfigError` whose message names the key and the allowed values; the CLI prints that one
line and exits with status 2 before anything is written.

Chunk rule (decided here, documented in README): ``grid.chunk`` must divide ``grid.shape`` exactly
in both directions, so that every tile is exactly one zarr chunk and no two writers share a chunk.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any

from omegaconf import DictConfig, OmegaConf

__all__ = [
    "ConfigError",
    "GridConf",
    "StepsConf",
    "IntegratorConf",
    "OutputConf",
    "DaskConf",
    "AttractorConf",
    "PreimageConf",
    "LinearizedConf",
    "ManifoldsConf",
    "MetricsConf",
    "SweepConf",
    "FiguresConf",
    "ExperimentConf",
    "Config",
    "TASKS",
    "FRAMES",
    "register",
    "validate",
    "grid_axes",
    "known_keys",
    "unknown_key_message",
]

TASKS = ("basin", "crisis", "figures", "paper", "metrics-table")
FRAMES = ("rotated", "section")


class ConfigError(ValueError):
    """A configuration value outside its allowed range; the message is one line for the user."""


@dataclass
class GridConf:
    """Grid of starting points on T(H): a window of one frame, cell centres of ``shape`` cells."""

    frame: str = "rotated"
    u: list[float] = field(default_factory=lambda: [-0.04, 0.02])
    v: list[float] = field(default_factory=lambda: [0.2, 1.0])
    theta1: list[float] = field(default_factory=lambda: [0.1, 1.0])
    dtheta1: list[float] = field(default_factory=lambda: [-1.0, -0.1])
    shape: list[int] = field(default_factory=lambda: [512, 512])
    chunk: list[int] = field(default_factory=lambda: [128, 128])
    refine: int = 1  # boundary refinement: coarse lattice every refine-th point (1 = off)
    refine_margin: int = 1  # coarse cells around a cell that must agree too (coarsest level)
    refine_audit: float = 0.0  # probability of computing a filled point to measure refinement's errors


@dataclass
class StepsConf:
    n_max: int = 200
    basin_check: int = 50
    capture: bool = True  # decide B early near the attractor (needs the attractor stage)
    capture_region: str = "ellipse"  # stable periodic orbit: measured ellipses, or the ball (scale)
    capture_scale: float = 1e-6  # walker.capture_radius scale, in (0, 1e-3): the ball's
    capture_sample_radius: float = 1e-6  # ball around the attractor's samples, in [0, 1e-3): others


@dataclass
class IntegratorConf:
    order: int = 20
    tol: float = 1e-14
    h_max: float = 1.0
    t_max: float = 60.0
    dt_scan: float = 0.05


@dataclass
class OutputConf:
    root: str = "outputs"


@dataclass
class DaskConf:
    address: str = ""
    num_workers: int = 0


@dataclass
class AttractorConf:
    n_transient: int = 2000
    n_samples: int = 20000  # also steps.capture's samples at a chaotic attractor
    seed: int = 0
    max_period: int = 64


@dataclass
class PreimageConf:
    """Grid of heelstrike points (theta1-, theta1'-) on H for T^-1(D)."""

    theta1: list[float] = field(default_factory=lambda: [-0.45, -0.1])
    dtheta1: list[float] = field(default_factory=lambda: [-0.5, -0.1])
    shape: list[int] = field(default_factory=lambda: [256, 256])
    chunk: list[int] = field(default_factory=lambda: [128, 128])
    n_max: int = 3


@dataclass
class LinearizedConf:
    n: int = 400


@dataclass
class ManifoldsConf:
    n: int = 200
    theta1: list[float] = field(default_factory=lambda: [0.05, 1.0])
    bisect_tol: float = 1e-12
    branch_points: int = 200
    branch_span: float = 1.2


@dataclass
class MetricsConf:
    n_bins: int = 40
    n_preimages: int = 7  # areas of S^-n(D) for n = 1..n_preimages
    n_classes: int = 3  # basin entropy labels: falls after 0..K-1 steps, after >= K steps, in B
    entropy_box: int = 8  # box side (grid points) of the basin entropy
    alpha_fit: str = "linear"  # shifts alpha is fitted on: the largest linear region of log f, or all
    alpha_tol: float = 0.25  # relative tolerance of that region (walker.metrics.linear_region)


@dataclass
class SweepConf:
    """The crisis sweep (task=crisis): attractors over gamma, period doublings, gamma_c, lifetimes."""

    gamma: list[float] = field(default_factory=lambda: [0.009, 0.0195])
    n_gamma: int = 200
    n_transient: int = 1000
    n_samples: int = 200
    n_doublings: int = 3
    gamma_ref: float = 0.019
    crisis_bracket: list[float] = field(default_factory=lambda: [0.0190, 0.0195])
    crisis_tol: float = 1e-6
    crisis_steps: int = 5000
    crisis_seeds: int = 20
    lifetime_offsets: list[float] = field(default_factory=lambda: [1e-5, 3e-5, 1e-4, 3e-4, 1e-3])
    n_lifetimes: int = 100
    lifetime_n_max: int = 20000
    distance_every: int = 20
    distance_grid: str = "default"


@dataclass
class FiguresConf:
    dpi: int = 200
    formats: list[str] = field(default_factory=lambda: ["png", "pdf"])
    only: list[str] = field(default_factory=list)


@dataclass
class ExperimentConf:
    name: str = ""
    gammas: list[float] = field(default_factory=list)
    grids: list[str] = field(default_factory=list)
    grid_override: str = ""


@dataclass
class Config:
    gamma: float = 0.011
    task: str = "basin"
    stages: list[str] = field(default_factory=list)
    grid: GridConf = field(default_factory=GridConf)
    steps: StepsConf = field(default_factory=StepsConf)
    integrator: IntegratorConf = field(default_factory=IntegratorConf)
    output: OutputConf = field(default_factory=OutputConf)
    dask: DaskConf = field(default_factory=DaskConf)
    attractor: AttractorConf = field(default_factory=AttractorConf)
    preimage: PreimageConf = field(default_factory=PreimageConf)
    linearized: LinearizedConf = field(default_factory=LinearizedConf)
    manifolds: ManifoldsConf = field(default_factory=ManifoldsConf)
    metrics: MetricsConf = field(default_factory=MetricsConf)
    sweep: SweepConf = field(default_factory=SweepConf)
    figures: FiguresConf = field(default_factory=FiguresConf)
    experiment: ExperimentConf = field(default_factory=ExperimentConf)


_REGISTERED = False


def register() -> None:
    """Register :class:`Config` with Hydra's ConfigStore as ``walkbasin_schema`` (idempotent)."""
    global _REGISTERED
    if _REGISTERED:
        return
    from hydra.core.config_store import ConfigStore

    ConfigStore.instance().store(name="walkbasin_schema", node=Config)
    _REGISTERED = True


# ---- checks -----------------------------------------------------------------------------------


def _fail(key: str, allowed: str, got: Any) -> None:
    raise ConfigError(f"config error: {key} must be {allowed} (got {got!r})")


def _number(key, val, allowed="a finite number"):
    if isinstance(val, bool) or not isinstance(val, (int, float)) or not math.isfinite(val):
        _fail(key, allowed, val)
    return float(val)


def _integer(key, val, lo, hi=None):
    allowed = f"an integer >= {lo}" if hi is None else f"an integer in [{lo}, {hi}]"
    if isinstance(val, bool) or not isinstance(val, int) or val < lo or (hi is not None and val > hi):
        _fail(key, allowed, val)
    return val


def _positive(key, val):
    v = _number(key, val, "a positive finite number")
    if v <= 0:
        _fail(key, "a positive finite number", val)
    return v


def _range(key, val):
    allowed = "[low, high] with finite low < high"
    if not isinstance(val, (list, tuple)) or len(val) != 2:
        _fail(key, allowed, val)
    lo = _number(key, val[0], allowed)
    hi = _number(key, val[1], allowed)
    if not lo < hi:
        _fail(key, allowed, list(val))
    return lo, hi


def _pair(key, val):
    allowed = "[rows, cols] of positive integers"
    if not isinstance(val, (list, tuple)) or len(val) != 2:
        _fail(key, allowed, val)
    for x in val:
        if isinstance(x, bool) or not isinstance(x, int) or x < 1:
            _fail(key, allowed, list(val))
    return int(val[0]), int(val[1])


# Sizes beyond these are mistakes, not experiments: the 2-D coordinates alone of 8192^2 points take
# 1 GiB, and every tile is one dask task and one file per variable.
MAX_POINTS = 8192 * 8192
MAX_TILES = 65536


def _tiling(prefix, shape, chunk):
    rows, cols = _pair(f"{prefix}.shape", shape)
    if rows * cols > MAX_POINTS:
        _fail(f"{prefix}.shape", f"[rows, cols] of positive integers with rows * cols <= {MAX_POINTS}", shape)
    crow, ccol = _pair(f"{prefix}.chunk", chunk)
    if crow > rows or ccol > cols or rows % crow or cols % ccol:
        _fail(f"{prefix}.chunk", f"[rows, cols] dividing {prefix}.shape {[rows, cols]} exactly", [crow, ccol])
    if (rows // crow) * (cols // ccol) > MAX_TILES:
        _fail(f"{prefix}.chunk", f"[rows, cols] giving at most {MAX_TILES} tiles", [crow, ccol])


def _gamma(key, val):
    g = _number(key, val, "a finite slope in (0, 0.1)")
    if not 0.0 < g < 0.1:
        _fail(key, "a finite slope in (0, 0.1)", val)


def _writable_url(key, url):
    """An fsspec URL (s3://, gs://, memory://, ...): its protocol known and installed, and a probe
    object written and removed there."""
    import uuid

    try:
        import fsspec

        fs, root = fsspec.core.url_to_fs(url)
    except (ImportError, ValueError) as exc:
        _fail(key, f"a directory path or an fsspec URL whose protocol is installed ({exc})", url)
    probe = f"{root.rstrip('/')}/.walkbasin-probe-{uuid.uuid4().hex[:8]}"
    try:
        with fs.open(probe, "wb") as f:
            f.write(b"")
        fs.rm(probe)
    except Exception as exc:  # credentials, a missing bucket, no network: each backend its own type
        _fail(key, f"a URL this process can write to ({type(exc).__name__})", url)


def _writable(key, path):
    if not isinstance(path, str) or not path.strip() or "\0" in path:
        _fail(key, "a non-empty directory path", path)
    from .store import is_url, normalize_root

    absolute = normalize_root(path)  # an absolute path (file:// stripped) or a URL
    if is_url(absolute):
        _writable_url(key, path)
        return
    if len(absolute.encode(errors="replace")) > 3000 or any(
        len(part.encode(errors="replace")) > 200 for part in absolute.split(os.sep)
    ):
        # Room for store/<stage>/gamma=...-<hash8>.zarr.tmp-<pid>-<rand>/<var>/.zarray below it.
        _fail(key, "a directory path of at most 3000 bytes, each name at most 200 bytes", path)
    p = absolute
    while not os.path.exists(p):
        parent = os.path.dirname(p)
        if parent == p:
            break
        p = parent
    # Really try (access() says yes to root even on /proc): a temp dir in the nearest existing
    # ancestor, removed at once, so validation leaves nothing behind.
    import tempfile

    try:
        os.rmdir(tempfile.mkdtemp(prefix=".walkbasin-check-", dir=p))
    except (OSError, ValueError):
        _fail(key, "a writable directory (or one that can be created)", path)


def _reachable(key, address, timeout=3.0):
    import socket
    from urllib.parse import urlparse

    parsed = urlparse(address)
    if parsed.scheme not in ("tcp", "tls") or not parsed.hostname or not parsed.port:
        _fail(key, "empty (local threads) or tcp://host:port of a running dask scheduler", address)
    try:
        with socket.create_connection((parsed.hostname, parsed.port), timeout=timeout):
            pass
    except OSError:
        _fail(key, "empty (local threads) or tcp://host:port of a reachable dask scheduler", address)


def known_keys(prefix: str = "") -> list[str]:
    """The schema's keys under the dotted ``prefix`` ("" = top level), sorted."""
    node = OmegaConf.to_container(OmegaConf.structured(Config))
    for part in [p for p in prefix.split(".") if p]:
        node = node.get(part) if isinstance(node, dict) else None
    return sorted(node) if isinstance(node, dict) else []


def unknown_key_message(dotted: str) -> str:
    """One line for an unknown key: the key and the keys allowed next to it."""
    parent = dotted.rsplit(".", 1)[0] if "." in dotted else ""
    allowed = known_keys(parent)
    where = f"under {parent!r}" if parent else "at the top level"
    return f"config error: unknown key {dotted!r}; keys allowed {where}: {', '.join(allowed)}"


def _check_missing(c: dict, schema: dict, prefix: str = "") -> None:
    # "~key" deletes a key even from a struct config: every key of the schema must be there.
    for k, v in schema.items():
        dotted = f"{prefix}{k}"
        if k not in c:
            raise ConfigError(f"config error: {dotted} must be set (it cannot be deleted with ~{dotted})")
        if isinstance(v, dict):
            if not isinstance(c[k], dict):
                _fail(dotted, "a config group (a mapping of its keys)", c[k])
            _check_missing(c[k], v, dotted + ".")


def _check_unknown(c: dict, schema: dict, prefix: str = "") -> None:
    # Hydra's "+key=value" adds keys even to a struct config: refuse them here.
    for k, v in c.items():
        dotted = f"{prefix}{k}"
        if k not in schema:
            raise ConfigError(unknown_key_message(dotted))
        if isinstance(v, dict) and isinstance(schema[k], dict):
            _check_unknown(v, schema[k], dotted + ".")


def _refine_checks(g) -> None:
    r = _integer("grid.refine", g["refine"], 1, 64)
    _integer("grid.refine_margin", g["refine_margin"], 0, 64)
    a = _number("grid.refine_audit", g["refine_audit"], "a probability in [0, 1]")
    if not 0.0 <= a <= 1.0:
        _fail("grid.refine_audit", "a probability in [0, 1]", g["refine_audit"])
    crow, ccol = g["chunk"]
    if crow % r or ccol % r:
        _fail("grid.refine", f"an integer in [1, 64] dividing grid.chunk {[crow, ccol]}", r)


CAPTURE_REGIONS = ("ellipse", "ball")
ALPHA_FITS = ("linear", "all")


def _capture_checks(s) -> None:
    if not isinstance(s["capture"], bool):
        _fail("steps.capture", "true | false", s["capture"])
    if s["capture_region"] not in CAPTURE_REGIONS:
        _fail("steps.capture_region", " | ".join(CAPTURE_REGIONS), s["capture_region"])
    sc = _number("steps.capture_scale", s["capture_scale"], "a finite number in (0, 1e-3)")
    if not 0.0 < sc < 1e-3:
        _fail("steps.capture_scale", "a finite number in (0, 1e-3)", s["capture_scale"])
    sr = _number("steps.capture_sample_radius", s["capture_sample_radius"], "a finite number in [0, 1e-3)")
    if not 0.0 <= sr < 1e-3:
        _fail("steps.capture_sample_radius", "a finite number in [0, 1e-3)", s["capture_sample_radius"])


def validate(cfg: DictConfig | Config, *, check_dask: bool = True) -> None:
    """Check every value of a composed config; raise :class:`ConfigError` (one line) on the first bad one.

    ``check_dask`` opens a TCP connection to ``dask.address`` when it is set (so an unreachable
    cluster is refused up front, not after the stores' templates are written).
    """
    from omegaconf.errors import OmegaConfBaseException

    try:
        c = (
            OmegaConf.to_container(cfg, resolve=True)
            if isinstance(cfg, DictConfig)
            else OmegaConf.to_container(OmegaConf.structured(cfg), resolve=True)
        )
    except (OmegaConfBaseException, ValueError, OverflowError) as exc:  # ${...} that does not resolve
        key = getattr(exc, "full_key", None) or "an interpolation"
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise ConfigError(f"config error: {key} must resolve to a valid value ({first})") from None
    c.pop("hydra", None)
    _check_unknown(c, OmegaConf.to_container(OmegaConf.structured(Config)))
    _check_missing(c, OmegaConf.to_container(OmegaConf.structured(Config)))
    _gamma("gamma", c["gamma"])
    if c["task"] not in TASKS:
        _fail("task", " | ".join(TASKS), c["task"])
    from .tasks import BASIN_STAGES

    for name in c["stages"]:
        if name not in BASIN_STAGES:
            _fail("stages", "a list of " + " | ".join(BASIN_STAGES) + " (empty = all)", name)
    g = c["grid"]
    if g["frame"] not in FRAMES:
        _fail("grid.frame", " | ".join(FRAMES), g["frame"])
    if g["frame"] == "rotated":
        _range("grid.u", g["u"])
        _range("grid.v", g["v"])
    else:
        lo, hi = _range("grid.theta1", g["theta1"])
        if lo <= 0:
            _fail("grid.theta1", "[low, high] with 0 < low < high (T(H) has theta1 > 0)", g["theta1"])
        _range("grid.dtheta1", g["dtheta1"])
    _tiling("grid", g["shape"], g["chunk"])
    _refine_checks(g)
    n_max = _integer("steps.n_max", c["steps"]["n_max"], 1, 32767)
    bc = c["steps"]["basin_check"]
    if isinstance(bc, bool) or not isinstance(bc, int) or not 1 <= bc < n_max:
        _fail("steps.basin_check", f"an integer in [1, steps.n_max - 1] = [1, {n_max - 1}]", bc)
    _capture_checks(c["steps"])
    i = c["integrator"]
    _integer("integrator.order", i["order"], 2, 40)
    for k in ("tol", "h_max", "t_max", "dt_scan"):
        _positive(f"integrator.{k}", i[k])
    for k, hi in (("tol", 1e-3), ("h_max", 10.0), ("t_max", 1e4), ("dt_scan", 10.0)):
        if i[k] > hi:
            _fail(f"integrator.{k}", f"a positive finite number <= {hi:g}", i[k])
    a = c["attractor"]
    _integer("attractor.n_transient", a["n_transient"], 0, 10**8)
    _integer("attractor.n_samples", a["n_samples"], 1, 10**7)
    _integer("attractor.seed", a["seed"], 0, 2**63 - 1)
    _integer("attractor.max_period", a["max_period"], 1, 10**5)
    p = c["preimage"]
    lo, hi = _range("preimage.theta1", p["theta1"])
    if hi >= 0:
        _fail("preimage.theta1", "[low, high] with low < high < 0 (H has theta1- < 0)", p["theta1"])
    _range("preimage.dtheta1", p["dtheta1"])
    _tiling("preimage", p["shape"], p["chunk"])
    _integer("preimage.n_max", p["n_max"], 1, 32767)
    _integer("linearized.n", c["linearized"]["n"], 2, 10**6)
    m = c["manifolds"]
    _integer("manifolds.n", m["n"], 2, 10**6)
    lo, _ = _range("manifolds.theta1", m["theta1"])
    if lo <= c["gamma"]:
        _fail(
            "manifolds.theta1",
            "[low, high] with gamma < low < high (W^cs cap T(H) has theta1 > gamma)",
            m["theta1"],
        )
    _positive("manifolds.bisect_tol", m["bisect_tol"])
    _integer("manifolds.branch_points", m["branch_points"], 2, 10**6)
    _positive("manifolds.branch_span", m["branch_span"])
    s = c["sweep"]
    lo, hi = _range("sweep.gamma", s["gamma"])
    if lo <= 0 or hi >= 0.1:
        _fail("sweep.gamma", "[low, high] with 0 < low < high < 0.1", s["gamma"])
    _integer("sweep.n_gamma", s["n_gamma"], 2, 10**5)
    _integer("sweep.n_transient", s["n_transient"], 0, 10**8)
    _integer("sweep.n_samples", s["n_samples"], 1, 10**6)
    lo, hi = _range("sweep.crisis_bracket", s["crisis_bracket"])
    if lo <= 0 or hi >= 0.1:
        _fail("sweep.crisis_bracket", "[low, high] with 0 < low < high < 0.1", s["crisis_bracket"])
    _positive("sweep.crisis_tol", s["crisis_tol"])
    _integer("sweep.n_doublings", s["n_doublings"], 0, 8)
    _gamma("sweep.gamma_ref", s["gamma_ref"])
    _integer("sweep.crisis_steps", s["crisis_steps"], 1, 32767)
    _integer("sweep.crisis_seeds", s["crisis_seeds"], 1, 10**5)
    room = 0.1 - s["crisis_bracket"][1]
    for off in s["lifetime_offsets"]:
        if _positive("sweep.lifetime_offsets", off) >= room:
            _fail(
                "sweep.lifetime_offsets",
                f"positive offsets below 0.1 - sweep.crisis_bracket[1] = {room:g} (gamma_c + offset < 0.1)",
                s["lifetime_offsets"],
            )
    _integer("sweep.n_lifetimes", s["n_lifetimes"], 1, 10**6)
    _integer("sweep.lifetime_n_max", s["lifetime_n_max"], 1, 32767)
    _integer("sweep.distance_every", s["distance_every"], 0)
    from .grids import known_grids as _kg

    if s["distance_grid"] not in _kg():
        _fail(
            "sweep.distance_grid", "a name of a file in conf/grid: " + " | ".join(_kg()), s["distance_grid"]
        )
    _integer("metrics.n_bins", c["metrics"]["n_bins"], 1, 10**5)
    _integer("metrics.n_preimages", c["metrics"]["n_preimages"], 0, n_max - 1)
    _integer("metrics.n_classes", c["metrics"]["n_classes"], 0, n_max)
    _integer("metrics.entropy_box", c["metrics"]["entropy_box"], 2)
    if c["metrics"]["alpha_fit"] not in ALPHA_FITS:
        _fail("metrics.alpha_fit", " | ".join(ALPHA_FITS), c["metrics"]["alpha_fit"])
    tol = _number("metrics.alpha_tol", c["metrics"]["alpha_tol"], "a number in (0, 1)")
    if not 0 < tol < 1:
        _fail("metrics.alpha_tol", "a number in (0, 1)", c["metrics"]["alpha_tol"])
    f = c["figures"]
    _integer("figures.dpi", f["dpi"], 10, 2400)
    for fmt in f["formats"]:
        if fmt not in ("png", "pdf", "svg"):
            _fail("figures.formats", "a list of png | pdf | svg", f["formats"])
    if f["only"]:
        from .figures import FIGURES

        figure_names = [spec.name for spec in FIGURES]
        for name in f["only"]:
            if name not in figure_names:
                _fail("figures.only", "names of pipeline.figures.FIGURES: " + " | ".join(figure_names), name)
    e = c["experiment"]
    for gam in e["gammas"]:
        _gamma("experiment.gammas", gam)
    from .grids import known_grids

    names = known_grids()
    for name in list(e["grids"]) + ([e["grid_override"]] if e["grid_override"] else []):
        if name not in names:
            _fail("experiment.grids", "names of files in conf/grid: " + " | ".join(names), name)
    _integer("dask.num_workers", c["dask"]["num_workers"], 0, 4096)
    _writable("output.root", c["output"]["root"])
    if check_dask and c["dask"]["address"]:
        _reachable("dask.address", c["dask"]["address"])


def grid_axes(grid) -> dict:
    """Cell-centre axes of a grid config: ``{"frame", "x", "y", "x_name", "y_name"}`` (numpy arrays).

    Rows run along y, columns along x; x = u (rotated) or theta1 (section), y = v or theta1'.
    """
    import numpy as np

    g = grid if isinstance(grid, dict) else OmegaConf.to_container(grid, resolve=True)
    rows, cols = g["shape"]
    if g["frame"] == "rotated":
        (x0, x1), (y0, y1), xn, yn = g["u"], g["v"], "u", "v"
    else:
        (x0, x1), (y0, y1), xn, yn = g["theta1"], g["dtheta1"], "theta1", "dtheta1"
    x = x0 + (np.arange(cols) + 0.5) * ((x1 - x0) / cols)
    y = y0 + (np.arange(rows) + 0.5) * ((y1 - y0) / rows)
    return {"frame": g["frame"], "x": x, "y": y, "x_name": xn, "y_name": yn}
