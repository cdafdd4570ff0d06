"""steps: steps taken before falling from every grid point of T(H), D, S^-n(D) and B (data contract).

Two options make it cheaper without changing ``steps``/``fall``/``in_basin`` where they are safe:

- ``steps.capture`` (default on): early capture near the attractor stage's attractor
  (:mod:`walker.capture`). At a stable periodic orbit, the measured regions of contraction of
  ``walker.orbit_regions`` (``steps.capture_region=ellipse``, the default) or a ball of radius
  ``walker.capture_radius(jacobian, steps.capture_scale)`` (``ball``) around each orbit point
  (both identical to the plain rule wherever measured); at an attractor that is not one (chaotic,
  or of a period above ``attractor.max_period``), balls of radius ``steps.capture_sample_radius``
  around the stored samples (a measured approximation; 0 turns it off); nothing when the attractor
  stage fell. ``steps.capture=false`` is the paper's plain rule.
- ``grid.refine > 1``: boundary refinement inside each tile (:mod:`pipeline.refine`);
  ``grid.refine_audit = p > 0`` adds its audit (variable ``refine_audit``, attr ``audit_rule``).
"""

from __future__ import annotations

import json

from .. import grids, refine
from .base import Stage, Tiling

CAPTURE_RULE = (
    "an orbit within capture_radius of a point of the stable periodic orbit (orbit_theta1, "
    "orbit_dtheta1) is counted as walking n_max steps; its end state is that orbit point at the phase "
    "of step n_max (walker.count_steps capture)"
)
ELLIPSE_CAPTURE_RULE = (
    "an orbit inside the capture region of a point k of the stable periodic orbit (orbit_theta1, "
    "orbit_dtheta1), |W_k (x - z_k)| < capture_region_radii[k] with W_k = capture_region_bases[k] "
    "(2x2, row-major; walker.orbit_regions: S^period maps it into itself, its quadratic remainder "
    "measured), with at least capture_horizon steps left, is counted as walking n_max steps; its end "
    "state is that orbit point at the phase of step n_max (within 1e-12)"
)
SAMPLE_CAPTURE_RULE = (
    "the attractor is not a stable periodic orbit: an orbit within capture_radius "
    "(steps.capture_sample_radius) of one of the first capture_samples - n_max + 1 samples of the "
    "attractor store (consecutive points of one orbit on it) is counted as walking n_max steps; its "
    "end state is the sample as many steps further along as the orbit had left (walker.capture). Not "
    "exact: right where the attractor's capture_radius-neighbourhood lies in B (measured against the "
    "plain rule by benchmarks/accuracy.py)"
)
_NO_CAPTURE = {"kind": "none", "points": [], "radius": 0.0, "period": 0, "index": None}


def capture_spec(cfg: dict, attractor_attrs: dict | None, samples=None) -> dict:
    """Early-capture parameters from the attractor store's attrs and, for an attractor that is not
    periodic, its ``samples`` ((n, 2) array of ``(theta1, theta1')``, consecutive along one orbit).

    **Returns** a dict: ``kind`` (``"orbit"``: a stable periodic orbit; ``"samples"``; ``"none"``:
    capture off, the attractor stage fell, an unstable orbit, no samples or a zero radius),
    ``points`` (the orbit's points as a (p, 2) list, or the samples array), ``radius`` (rad, in
    (theta1, theta1'): the ball's, or the largest Euclidean reach of the ellipses; 0 = no capture),
    ``period`` (the orbit's; 0 otherwise), ``index`` (the kernels' ``walker.CaptureIndex``; None
    without capture), and with ``steps.capture_region=ellipse`` ``regions``
    (``walker.OrbitRegions``)."""
    import numpy as np

    import walker

    s = cfg["steps"]
    if not s["capture"] or not attractor_attrs or bool(attractor_attrs.get("fell", True)):
        return dict(_NO_CAPTURE)
    a = attractor_attrs
    pts = np.column_stack([a.get("orbit_theta1", []), a.get("orbit_dtheta1", [])]).reshape(-1, 2)
    jac = np.asarray(a.get("orbit_jacobian", []), dtype=float)
    if int(a.get("period", 0)) > 0:  # a periodic orbit: capture only where it is stable
        if not bool(a.get("stable")) or jac.size != 4 or pts.shape[0] == 0:
            return dict(_NO_CAPTURE)
        orbit = {"kind": "orbit", "points": pts.tolist(), "period": int(pts.shape[0])}
        if s["capture_region"] == "ellipse":
            reg = walker.orbit_regions(
                cfg["gamma"], pts, pts.shape[0], settings=grids.settings(cfg["integrator"])
            )
            index = walker.capture_index(pts, 0.0, True, s["n_max"], regions=reg)
            if not index.geom[3] > 0:
                return dict(_NO_CAPTURE)
            return {**orbit, "radius": float(index.geom[3]), "regions": reg, "index": index}
        r = walker.capture_radius(jac.reshape(2, 2), float(s["capture_scale"]))
        if not r > 0:
            return dict(_NO_CAPTURE)
        return {**orbit, "radius": float(r), "index": walker.capture_index(pts, r, True, s["n_max"])}
    r = float(s["capture_sample_radius"])
    z = np.asarray(samples if samples is not None else np.empty((0, 2)), dtype=float).reshape(-1, 2)
    if not r > 0 or z.shape[0] <= int(s["n_max"]) or not np.all(np.isfinite(z)):
        return dict(_NO_CAPTURE)
    index = walker.capture_index(z, r, False, s["n_max"])
    return {"kind": "samples", "points": z, "radius": r, "period": 0, "index": index}


_ATTRS_CACHE: dict[str, dict] = {}


def _attractor_attrs(path: str | None) -> dict | None:
    # Read once per process and complete store (every tile of a run asks): a complete store does
    # not change, and one rebuilt at the same path has the same key, hence the same orbit.
    from .. import store

    if not path:
        return None
    if path not in _ATTRS_CACHE:
        attrs = store.read_attrs(path)
        if attrs is None or attrs.get("complete") is not True:
            return attrs
        _ATTRS_CACHE[path] = attrs
    return _ATTRS_CACHE[path]


def _attractor_samples(path: str):
    """The attractor store's samples, (n, 2) (None where they cannot be read)."""
    import numpy as np

    from .. import store

    th, dth = store.read_variable(path, "theta1"), store.read_variable(path, "dtheta1")
    if th is None or dth is None or th.shape != dth.shape:
        return None
    return np.column_stack([th, dth])


_SPEC_CACHE: dict[tuple, dict] = {}


def _capture(cfg: dict, path: str | None) -> dict:
    """:func:`capture_spec` of the attractor store at ``path`` (samples read only when needed), once
    per process, complete store and config."""
    attrs = _attractor_attrs(path)
    if not cfg["steps"]["capture"] or not attrs:
        return capture_spec(cfg, attrs)
    key = (path, json.dumps([cfg["gamma"], cfg["steps"], cfg["integrator"]], sort_keys=True, default=str))
    if key in _SPEC_CACHE:
        return _SPEC_CACHE[key]
    samples = None if int(attrs.get("period", 0)) > 0 else _attractor_samples(path)
    spec = capture_spec(cfg, attrs, samples)
    if attrs.get("complete") is True:
        _SPEC_CACHE[key] = spec
    return spec


def capture_for(cfg: dict, attractor_path: str | None):
    """The kernels' ``walker.CaptureIndex`` for this config and attractor store (None: no capture),
    built once per process (see :func:`capture_spec`)."""
    return _capture(cfg, attractor_path)["index"]


def _capture_inputs(cfg: dict) -> dict:
    # The attractor store is an input only when capture is on (so capture=false keys stay as before).
    return {"attractor": ("attractor", cfg)} if cfg["steps"]["capture"] else {}


REFINE_RULE = (
    "boundary refinement (pipeline.refine): the kernel ran on every refine-th row and column; then, "
    "halving the lattice spacing level by level, in every cell whose samples disagree in steps or "
    "fall: on its centre and on the midpoint of each side whose two ends disagree (bisection; a "
    "midpoint whose ends agree takes their label), or, at the coarsest level with refine_margin >= 1 "
    "(a cell any of whose block of (2 refine_margin + 2)^2 samples disagree) and on a last jump by "
    "more than 2, on all its new points; then on the tile's outermost rows and columns; then on every "
    "filled point 8-adjacent to a point of another label, until the tile has none (any two neighbours "
    "of different labels, within a tile or across a seam, were both computed). Other points "
    "(computed=False) carry the label of the samples around them; their end state is the start point "
    "(steps == 0), the samples' (steps == n_max, where the samples the label came from agree within "
    "1e-12) or NaN (any other case: not provable without the orbit)"
)
AUDIT_RULE = (
    "refine_audit: after refinement, each filled point was drawn with probability refine_audit "
    "(a generator seeded by its tile's origin) and computed; refine_audit = 1 where the label it had "
    "been given was right, 2 where it was wrong (growth then ran again from it), 0 not drawn; "
    "pipeline.refine.audit_summary(refine_audit, attrs['refine_audit']) estimates the fraction of the "
    "grid refinement alone got wrong, with a confidence bound"
)
BASIN_RULE = "in_basin = steps == n_max (walked n_max steps, hence also basin_check: the two counts agree)"


def template(cfg: dict) -> Tiling:
    import xarray as xr

    import walker

    g, s = cfg["grid"], cfg["steps"]
    shape, chunk = g["shape"], g["chunk"]
    audit = _audit(g)

    def var(dtype, units, long_name, **extra):
        return (
            ("y", "x"),
            grids.lazy(shape, chunk, dtype),
            {"units": units, "long_name": long_name, **extra},
        )

    cap = dict(_NO_CAPTURE)
    if s["capture"]:
        from ..run import stage_path  # the runner has made the attractor store before this template

        cap = _capture(cfg, stage_path("attractor", cfg))
    pts = cap["points"] if cap["kind"] == "orbit" else []
    reg = cap.get("regions")
    rule = {"orbit": ELLIPSE_CAPTURE_RULE if reg else CAPTURE_RULE, "samples": SAMPLE_CAPTURE_RULE}.get(
        cap["kind"], "no capture (plain rule)"
    )
    ds = xr.Dataset(
        {
            "steps": var("int16", "1", "steps taken before falling, capped at n_max"),
            "fall": var(
                "int8", "1", "cause code of the fall (0 = still walking)", flag_meanings="see fall_codes"
            ),
            "theta1_end": var("float64", "rad", "theta1 where the orbit stopped or was capped"),
            "dtheta1_end": var("float64", "rad / sqrt(l/g)", "theta1' where the orbit stopped or was capped"),
            "in_basin": var("bool", "1", "in the basin B (paper's rule, see basin_rule)"),
            "survived_check": var("bool", "1", "walked at least basin_check steps"),
            "computed": var(
                "bool",
                "1",
                "the kernel ran for this point (False: filled by boundary refinement, see refine_rule)",
            ),
        },
        coords=grids.coords(g),
        attrs={
            "frame": g["frame"],
            "n_max": s["n_max"],
            "basin_check": s["basin_check"],
            "basin_rule": BASIN_RULE,
            "fall_codes": json.dumps({str(k): v for k, v in walker.FALL_CAUSES.items()}),
            "integrator": json.dumps(cfg["integrator"], sort_keys=True),
            "t_max": cfg["integrator"]["t_max"],
            "capture": bool(s["capture"]),
            "capture_scale": float(s["capture_scale"]),
            "capture_sample_radius": float(s["capture_sample_radius"]),
            "capture_kind": cap["kind"],
            "capture_region": s["capture_region"] if cap["kind"] == "orbit" else "",
            "capture_region_radii": [float(x) for x in reg.radii] if reg else [],
            "capture_region_bases": [float(x) for x in reg.bases.ravel()] if reg else [],
            "capture_horizon": int(reg.horizon) if reg else 0,
            "capture_radius": cap["radius"],
            "capture_period": cap["period"],
            "capture_samples": len(cap["points"]) if cap["kind"] == "samples" else 0,
            "capture_orbit_theta1": [p[0] for p in pts],
            "capture_orbit_dtheta1": [p[1] for p in pts],
            "capture_rule": rule,
            "refine": int(g["refine"]),
            "refine_margin": int(g["refine_margin"]) if g["refine"] > 1 else 0,
            "refine_rule": REFINE_RULE if g["refine"] > 1 else "off: every point computed",
            "refine_audit": audit,
            **({"audit_rule": AUDIT_RULE} if audit else {}),
        },
    )
    if audit:
        ds["refine_audit"] = var(
            "int8", "1", "refinement audit: 0 = not drawn, 1 = filled label right, 2 = wrong (audit_rule)"
        )
    return Tiling(ds, ("y", "x"), tuple(chunk))


def _audit(grid: dict) -> float:
    """The audit's probability: ``grid.refine_audit`` when refinement is on, else 0."""
    return float(grid["refine_audit"]) if grid["refine"] > 1 else 0.0


def _kernel(cfg: dict, inputs: dict):
    import walker

    n_max = cfg["steps"]["n_max"]
    capture = capture_for(cfg, inputs.get("attractor"))
    settings = grids.settings(cfg["integrator"])

    def kernel(th, dth):
        return walker.count_steps_serial(th, dth, cfg["gamma"], n_max, settings=settings, capture=capture)

    return kernel


COST_SAMPLE = 16  # tile_cost runs every COST_SAMPLE-th row and column: 1/256 of a tile's points
COST_SAMPLE_REFINED = 32  # 1/1024: a refined tile costs about a fifth of a full one


def tile_cost(cfg: dict, inputs: dict, window: dict) -> float:
    """The runner's estimate of a tile's cost, to start the costly ones first, from the kernel on
    every 16th row and column of the tile (32nd when refined; about 0.4 % of the tile's work either
    way). Full grids: the seconds it took (tiles with much of B and long transients cost most).
    Refined grids: how many pairs of neighbouring samples differ in label (steps, fall) -- the
    boundary the tile has to follow, which is what a refined tile costs (Spearman correlation with
    measured tile times 0.93-0.96 at 1024^2 in 256^2 tiles, against 0.71-0.89 for seconds, which at
    a refined sample's 1-3 ms are mostly timer noise)."""
    import time

    import numpy as np

    refined = cfg["grid"]["refine"] > 1
    k = COST_SAMPLE_REFINED if refined else COST_SAMPLE
    ys, xs = window["y"], window["x"]
    rows = np.arange(ys.start + min(k // 2, ys.stop - ys.start - 1), ys.stop, k)
    cols = np.arange(xs.start + min(k // 2, xs.stop - xs.start - 1), xs.stop, k)
    th, dth = grids.points_at(cfg["grid"], *np.meshgrid(rows, cols, indexing="ij"))
    kernel = _kernel(cfg, inputs)
    if not refined:
        t0 = time.perf_counter()
        kernel(th, dth)
        return time.perf_counter() - t0
    steps, _, _, fall = kernel(th, dth)
    lab = refine.labels(steps, fall)
    return float(np.count_nonzero(lab[1:] != lab[:-1]) + np.count_nonzero(lab[:, 1:] != lab[:, :-1]))


def tile(cfg: dict, inputs: dict, window: dict):
    import numpy as np
    import xarray as xr

    g, n_max = cfg["grid"], cfg["steps"]["n_max"]
    kernel = _kernel(cfg, inputs)

    if g["refine"] > 1:
        ys, xs = window["y"], window["x"]
        res = refine.refine_tile(
            lambda j, i: kernel(*grids.points_at(g, j, i)),
            lambda j, i: grids.points_at(g, j, i),
            (ys.start, ys.stop),
            (xs.start, xs.stop),
            g["refine"],
            g["refine_margin"],
            n_max,
            audit=_audit(g),
        )
        steps, fall, computed = res.steps, res.fall, res.computed
        audit = res.audit
        th_end, dth_end = res.theta1_end, res.dtheta1_end
    else:
        steps, th_end, dth_end, fall = kernel(*grids.points(g, window))
        computed = np.ones(steps.shape, dtype=bool)
        audit = None
    dims = ("y", "x")
    out = xr.Dataset(
        {
            "steps": (dims, steps),
            "fall": (dims, fall),
            "theta1_end": (dims, th_end),
            "dtheta1_end": (dims, dth_end),
            "in_basin": (dims, steps >= n_max),
            "survived_check": (dims, steps >= cfg["steps"]["basin_check"]),
            "computed": (dims, computed),
        }
    )
    if audit is not None and _audit(g):
        out["refine_audit"] = (dims, audit)
    return out


STAGE = Stage(
    name="steps",
    module_file=__file__,
    reads=("gamma", "grid", "steps", "integrator"),
    template=template,
    tile=tile,
    extra_inputs=_capture_inputs,
    tile_cost=tile_cost,
    code_files=(refine.__file__,),
)

__all__ = [
    "STAGE",
    "AUDIT_RULE",
    "BASIN_RULE",
    "CAPTURE_RULE",
    "REFINE_RULE",
    "capture_spec",
    "capture_for",
    "template",
    "tile",
    "tile_cost",
]
