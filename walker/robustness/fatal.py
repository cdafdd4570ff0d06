"""How far the walker is from falling: the minimal fatal perturbation of a point of T(H) and the
smallest fatal push of the stance leg during a step.

**Minimal fatal perturbation** (Halekotte & Feudel, "Minimal fatal shocks in multistable complex
networks", Sci. Rep. 10, 11783, 2020; Attractors.jl's ``minimal_critical_shock``): the smallest
Euclidean perturbation, in ``(theta1, theta1')`` (rad, rad per sqrt(l/g)), of the post-impact state
on T(H) after which the walker falls within ``n_max`` steps, and its direction; by the radial scan and
bisection of :mod:`walker.robustness.radial`. From the stable gait, or from every point of a given
set (an attractor): then the worst (smallest) and the mean.

**Fatal push**: the smallest change of the stance leg's rate ``theta1'`` applied at a phase of the
step (a fraction of the gait's step time) after which the walker falls (in the pushed step or within
``n_max`` steps after it), forward (``Delta theta1' < 0``: the stance leg rotates faster in the
walking direction) and backward (``Delta theta1' > 0``) separately; the state is otherwise unchanged
(an impulse on the stance leg alone). Found by the same scan and bisection, along one line.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _checks
from ..stride import _settings, count_steps, kernel_model
from .radial import first_fatal_radius, minimal_fatal_radius

__all__ = ["FatalPerturbation", "FatalPush", "minimal_fatal_perturbation", "fatal_push", "gait_point"]


def gait_point(gamma, model, settings):
    """The stable period-1 gait's point (rad, rad per sqrt(l/g)) and step time; ValueError when it
    is not stable (a perturbation measure of an unstable orbit measures nothing)."""
    from ..orbits import periodic_orbit

    orb = periodic_orbit(gamma, 1, settings=settings, model=model)
    if not orb.stable:
        raise ValueError(
            f"the period-1 gait at gamma={gamma:g} is unstable (multipliers of modulus "
            f"{np.abs(orb.multipliers).max():.3g}): give the point(s) to measure from"
        )
    return orb.points[0].copy(), float(orb.step_times[0])


@dataclass(frozen=True)
class FatalPerturbation:
    """``radius``: the smallest fatal perturbation (rad-like Euclidean norm in ``(theta1,
    theta1')``; ``inf`` when none up to ``r_max``), ``direction`` (unit vector), ``point`` (where it
    was measured: the worst of ``points``), ``resolution``; ``radii``: per point of ``points``
    (``(m,)``), ``mean_radius`` their mean; ``fan_phis``, ``fan_radii``: the coarse fan of the worst
    point (angles in rad from the theta1 axis)."""

    radius: float
    direction: np.ndarray
    point: np.ndarray
    resolution: float
    points: np.ndarray
    radii: np.ndarray
    mean_radius: float
    fan_phis: np.ndarray
    fan_radii: np.ndarray
    n_max: int


def _fatal(gamma, n_max, model, settings):
    def fatal(z):
        z = np.asarray(z, dtype=float).reshape(-1, 2)
        ok = z[:, 0] > 0.0  # off T(H) (theta1 <= 0) is not a post-impact state: fatal
        out = np.ones(z.shape[0], dtype=bool)
        if ok.any():
            steps, _, _, _ = count_steps(z[ok, 0], z[ok, 1], gamma, n_max, settings=settings, model=model)
            out[ok] = steps < n_max
        return out

    return fatal


def minimal_fatal_perturbation(
    gamma,
    *,
    n_max=200,
    point=None,
    model=None,
    resolution=1e-4,
    scan_step=None,
    r_max=0.5,
    n_directions=64,
    settings=None,
):
    """The minimal fatal perturbation (module docstring) at slope ``gamma`` from ``point`` (a point
    ``(theta1, theta1')`` or an ``(m, 2)`` array of them, e.g. an attractor's samples; None: the
    stable period-1 gait). ``resolution``: the radius's bracket width (rad); ``scan_step``: the radial
    scan's step (default ``8 * resolution``). Returns :class:`FatalPerturbation`."""
    model, gamma, _ = kernel_model(model, gamma, _settings(settings, None))
    n_max = _checks.n_max(n_max)
    pts = gait_point(gamma, model, settings)[0][None, :] if point is None else _checks.points("point", point)
    if pts.shape[0] == 0:
        raise ValueError("point must hold at least one point")
    fatal = _fatal(gamma, n_max, model, settings)
    best = None
    radii = np.empty(pts.shape[0])
    for i, z in enumerate(pts):
        r, d, fan_r, phis = minimal_fatal_radius(
            fatal, z, r_max=r_max, resolution=resolution, scan_step=scan_step, n_directions=n_directions
        )
        radii[i] = r
        if best is None or r < best[0]:
            best = (r, d, z, fan_r, phis)
    r, d, z, fan_r, phis = best
    return FatalPerturbation(
        float(r), d, z.copy(), float(resolution), pts, radii, float(np.mean(radii)), phis, fan_r, n_max
    )


@dataclass(frozen=True)
class FatalPush:
    """``phase`` (fractions of the gait's step time ``step_time``), ``forward`` and ``backward``: the
    smallest fatal change of ``theta1'`` (rad per sqrt(l/g), magnitudes; ``inf`` when none up to
    ``d_max``) at each phase; ``point``: the gait's point the step starts from; ``resolution``."""

    phase: np.ndarray
    forward: np.ndarray
    backward: np.ndarray
    point: np.ndarray
    step_time: float
    resolution: float
    n_max: int


def fatal_push(
    gamma,
    phase,
    *,
    model=None,
    n_max=200,
    point=None,
    resolution=1e-4,
    scan_step=None,
    d_max=1.0,
    settings=None,
):
    """The smallest fatal push (module docstring) at each of ``phase`` (fractions in ``[0, 1)`` of the
    step time of the stable period-1 gait, or of the step from ``point``) at slope ``gamma``. Returns
    :class:`FatalPush`."""
    from ..integrate import FALL_NONE
    from .push_kernel import pushed_strides

    s = _settings(settings, None)
    model, gamma, mp = kernel_model(model, gamma, s)
    n_max = _checks.n_max(n_max)
    phase = _checks.real_array("phase", phase, "fractions of the step time in [0, 1)").ravel()
    if phase.size == 0 or not np.all((phase >= 0.0) & (phase < 1.0)):
        raise ValueError("phase must be fractions of the step time in [0, 1)")
    resolution = _checks.positive("resolution", resolution, d_max)
    scan_step = 8.0 * resolution if scan_step is None else _checks.positive("scan_step", scan_step, d_max)
    if point is None:
        z, tau = gait_point(gamma, model, settings)
    else:
        from ..stride import stride

        z = _checks.point("point", point)
        tau = stride(z[0], z[1], gamma, settings=settings, model=model)[2]
    cfg = s.args()
    out = {1.0: np.empty(phase.size), -1.0: np.empty(phase.size)}
    for i, ph in enumerate(phase):
        t_push = float(ph) * tau

        def fatal(p, t_push=t_push, sign=1.0):
            d = np.ascontiguousarray(sign * np.asarray(p, dtype=float)[:, 0])
            th, dth, f = np.empty(d.size), np.empty(d.size), np.empty(d.size, np.int8)
            pushed_strides(z[0], z[1], gamma, mp, cfg, t_push, d, th, dth, f)
            bad = f != FALL_NONE
            ok = ~bad
            if ok.any():
                steps, _, _, _ = count_steps(th[ok], dth[ok], gamma, n_max, settings=settings, model=model)
                bad[np.nonzero(ok)[0]] = steps < n_max
            return bad

        for sign in (1.0, -1.0):
            # the "radius" along the single direction (1, 0) of a 1-D point: |Delta theta1'|
            r = first_fatal_radius(
                lambda p, sign=sign, fatal=fatal: fatal(p, sign=-sign),
                np.zeros(2),
                np.zeros(1),
                d_max,
                scan_step,
                resolution,
            )
            out[sign][i] = r[0]
    return FatalPush(phase, out[1.0], out[-1.0], z.copy(), float(tau), float(resolution), n_max)
