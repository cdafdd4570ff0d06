"""Which early capture a grid of step counts uses, from what is known of the attractor at gamma.

:func:`plan_capture` turns an attractor (a stable periodic orbit with its Jacobian, or samples of one
orbit on a chaotic attractor, or nothing) and the capture options into a :class:`CapturePlan`: the
:class:`walker.capture.CaptureIndex` that :func:`walker.count_steps` takes, plus what a store records
of it. The ``*_RULE`` strings say in words what each kind of capture decides (stored with the grid).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import _checks
from .capture import CaptureIndex, capture_index, capture_radius
from .capture_regions import OrbitRegions, orbit_regions
from .stride import _check_gamma
from .stride import check_settings as _check_settings

__all__ = [
    "CapturePlan",
    "NO_PLAN",
    "plan_capture",
    "BALL_RULE",
    "ELLIPSE_RULE",
    "SAMPLE_RULE",
    "NO_CAPTURE_RULE",
]

BALL_RULE = (
    "an orbit within capture_radius of a point of the stable periodic orbit (orbit_theta1, "
    "orbit_dtheta1) is counted as walking n_max steps; its end state is that orbit point at the phase "
    "of step n_max (walker.count_steps capture)"
)
ELLIPSE_RULE = (
    "an orbit inside the capture region of a point k of the stable periodic orbit (orbit_theta1, "
    "orbit_dtheta1), |W_k (x - z_k)| < capture_region_radii[k] with W_k = capture_region_bases[k] "
    "(2x2, row-major; walker.orbit_regions: S^period maps it into itself, its quadratic remainder "
    "measured), with at least capture_horizon steps left, is counted as walking n_max steps; its end "
    "state is that orbit point at the phase of step n_max (within 1e-12)"
)
SAMPLE_RULE = (
    "the attractor is not a stable periodic orbit: an orbit within capture_radius "
    "(steps.capture_sample_radius) of one of the first capture_samples - n_max + 1 samples of the "
    "attractor store (consecutive points of one orbit on it) is counted as walking n_max steps; its "
    "end state is the sample as many steps further along as the orbit had left (walker.capture). Not "
    "exact: right where the attractor's capture_radius-neighbourhood lies in B (measured against the "
    "plain rule by benchmarks/accuracy.py)"
)
NO_CAPTURE_RULE = "no capture (plain rule)"
REGIONS = ("ellipse", "ball")


class CapturePlan(NamedTuple):
    """Early capture for one grid: ``kind`` (``"orbit"``: a stable periodic orbit; ``"samples"``:
    samples of an attractor that is not one; ``"none"``), ``points`` ((n, 2) float array of
    ``(theta1, theta1')``: the orbit's points or the samples; empty for none), ``radius`` (rad, in
    ``(theta1, theta1')``: the ball's, or the largest Euclidean reach of the ellipses; 0 = no
    capture), ``period`` (the orbit's; 0 otherwise), ``index`` (the kernels'
    :class:`~walker.capture.CaptureIndex`, None without capture), ``regions`` (the
    :class:`~walker.capture_regions.OrbitRegions` of the ellipses, or None) and ``rule`` (one of the
    ``*_RULE`` texts)."""

    kind: str
    points: np.ndarray
    radius: float
    period: int
    index: CaptureIndex | None
    regions: OrbitRegions | None
    rule: str


NO_PLAN = CapturePlan("none", np.empty((0, 2)), 0.0, 0, None, None, NO_CAPTURE_RULE)


def plan_capture(
    gamma: float,
    n_max: int,
    *,
    period: int,
    stable: bool,
    orbit_points=(),
    orbit_jacobian=(),
    samples=None,
    region: str = "ellipse",
    scale: float = 1e-6,
    sample_radius: float = 1e-6,
    settings=None,
    model=None,
) -> CapturePlan:
    """The early capture for step counts capped at ``n_max`` at slope ``gamma`` (rad).

    **Arguments**: what is known of the attractor -- ``period`` (> 0: a periodic orbit was found;
    0: not periodic), ``stable``, ``orbit_points`` ((p, 2) ``(theta1, theta1')``), ``orbit_jacobian``
    (the 2x2 Jacobian of S^p at the first point, any shape of 4 values), ``samples`` ((n, 2),
    consecutive along one orbit; used when the attractor is not periodic); and the options:
    ``region`` (``"ellipse"``: :func:`walker.orbit_regions`, or ``"ball"``: a ball of
    :func:`walker.capture_radius` with ``scale``), ``sample_radius`` (rad; the ball around each sample;
    0 = none), ``settings`` (integrator, for the ellipses' measured remainder), ``model`` (a
    :class:`walker.models.Model`, None: the paper's model; the ellipses are of its S^p).

    **Returns** a :class:`CapturePlan`; :data:`NO_PLAN` for an unstable orbit, no usable samples (at
    most ``n_max`` of them, or non-finite), a zero radius, or an empty region.
    """
    if region not in REGIONS:
        raise ValueError(f"region must be one of {REGIONS}, got {region!r}")
    _check_gamma(gamma, model)
    n_max = _checks.n_max(n_max)
    period = _checks.integer("period", period, 0)
    _check_settings(settings)
    scale = _checks.positive("scale", scale)
    if _checks.real("sample_radius", sample_radius) < 0:
        raise ValueError(f"sample_radius must be a finite number >= 0, got {sample_radius!r}")
    pts = _checks.points("orbit_points", orbit_points) if np.size(orbit_points) else np.empty((0, 2))
    jac = _checks.real_array("orbit_jacobian", orbit_jacobian, "a 2x2 matrix (4 real numbers) or empty")
    if jac.size not in (0, 4):
        raise ValueError(
            f"orbit_jacobian must be a 2x2 matrix (4 real numbers) or empty, got shape {jac.shape}"
        )
    if period > 0 and pts.shape[0] and pts.shape[0] != period:
        raise ValueError(f"orbit_points must hold the period's {period} points, got {pts.shape[0]}")
    if period > 0:  # a periodic orbit: capture only where it is stable
        if not stable or jac.size != 4 or pts.shape[0] == 0:
            return NO_PLAN
        p = int(pts.shape[0])
        if region == "ellipse":
            reg = orbit_regions(gamma, pts, p, settings=settings, model=model)
            index = capture_index(pts, 0.0, True, n_max, regions=reg)
            if not index.geom[3] > 0:
                return NO_PLAN
            return CapturePlan("orbit", pts, float(index.geom[3]), p, index, reg, ELLIPSE_RULE)
        r = capture_radius(jac.reshape(2, 2), float(scale))
        if not r > 0:
            return NO_PLAN
        return CapturePlan("orbit", pts, float(r), p, capture_index(pts, r, True, n_max), None, BALL_RULE)
    r = float(sample_radius)
    z = _checks.points("samples", samples if samples is not None else np.empty((0, 2)), finite=False)
    if not r > 0 or z.shape[0] <= int(n_max) or not np.all(np.isfinite(z)):
        return NO_PLAN
    return CapturePlan("samples", z, r, 0, capture_index(z, r, False, n_max), None, SAMPLE_RULE)
