"""manifolds: W^cs cap T(H) (analytic and checked by bisection); for Fig. 3 the saddle's W^s and W^u,
other stance orbits, and one walking motion (the period-1 gait's U and T)."""

from __future__ import annotations

from walker.frames import to_rotated

from ..config import integrator_settings, model_of
from .base import Stage

GAIT_RULE = (
    "the period-1 gait (walker.periodic_orbit): from its point on T(H) (gait_post) along its stance "
    "orbit (U) to the heelstrike on H (gait_pre); the jump T maps gait_pre back to gait_post"
)


def build(cfg: dict, inputs: dict):
    import numpy as np
    import xarray as xr

    import walker
    from walker.separatrix import BRANCHES, ORBIT_LEVELS, bisect_separatrix, saddle_branches, stance_orbits

    m, gamma = cfg["manifolds"], cfg["gamma"]
    th = np.linspace(m["theta1"][0], m["theta1"][1], m["n"])
    exact = walker.wcs(th, gamma)
    settings, model = integrator_settings(cfg["integrator"]), model_of(cfg)
    numeric = bisect_separatrix(th, gamma, tol=m["bisect_tol"], settings=settings, model=model)
    bt, bd = saddle_branches(gamma, m["branch_points"], m["branch_span"], model=model)
    ot, od = stance_orbits(gamma, m["branch_points"], m["branch_span"], model=model)
    post, gt, gd, pre = _gait(gamma, m["branch_points"], settings, model)
    u, v = to_rotated(th, exact)
    omega = "rad / sqrt(l/g)"
    return xr.Dataset(
        {
            "dtheta1": ("s", exact, {"units": omega, "long_name": "theta1' on W^cs cap T(H) (analytic)"}),
            "dtheta1_numeric": (
                "s",
                numeric,
                {"units": omega, "long_name": "theta1' on W^cs cap T(H) (bisection on walker's fall causes)"},
            ),
            "u": ("s", u, {"units": "rad", "long_name": "u = theta1 + theta1' of W^cs cap T(H)"}),
            "v": ("s", v, {"units": "rad", "long_name": "v = theta1 - theta1' of W^cs cap T(H)"}),
            "branch_theta1": (("branch", "p"), bt, {"units": "rad", "long_name": "theta1 on the branch"}),
            "branch_dtheta1": (("branch", "p"), bd, {"units": omega, "long_name": "theta1' on the branch"}),
            "orbit_theta1": (("orbit", "p"), ot, {"units": "rad", "long_name": "theta1 on a stance orbit"}),
            "orbit_dtheta1": (("orbit", "p"), od, {"units": omega, "long_name": "theta1' on a stance orbit"}),
            "gait_theta1": (
                "gait_p",
                gt,
                {"units": "rad", "long_name": "theta1 along U of the period-1 gait"},
            ),
            "gait_dtheta1": (
                "gait_p",
                gd,
                {"units": omega, "long_name": "theta1' along U of the period-1 gait"},
            ),
        },
        coords={
            "theta1": ("s", th, {"units": "rad", "long_name": "stance angle theta1 on T(H)"}),
            "branch": ("branch", list(BRANCHES), {"long_name": "W^s / W^u branch of the stance saddle"}),
            "orbit_level": (
                "orbit",
                np.repeat(ORBIT_LEVELS, 2),
                {"units": "1", "long_name": "stance energy minus the saddle's, E - 1 (two branches each)"},
            ),
        },
        attrs={
            "max_abs_deviation": float(np.nanmax(np.abs(numeric - exact))),
            "n_failed_brackets": int(np.isnan(numeric).sum()),
            "bisect_tol": m["bisect_tol"],
            "gait_post": [float(x) for x in post],
            "gait_pre": [float(x) for x in pre],
            "gait_rule": GAIT_RULE,
        },
    )


def _gait(gamma: float, n: int, settings, model):
    """The period-1 gait's point on T(H), its stance arc and its point on H (NaN where there is none)."""
    import numpy as np

    from walker import periodic_orbit
    from walker.separatrix import gait_arc

    try:
        z = periodic_orbit(gamma, 1, settings=settings, model=model).points[0]
    except (ValueError, RuntimeError):  # no period-1 orbit found at this slope
        nan = np.full(n, np.nan)
        return (np.nan, np.nan), nan, nan.copy(), (np.nan, np.nan)
    gt, gd, pre = gait_arc(z[0], z[1], gamma, n, settings=settings, model=model)
    return (float(z[0]), float(z[1])), gt, gd, pre


STAGE = Stage(
    name="manifolds",
    module_file=__file__,
    reads=("gamma", "manifolds", "integrator"),
    build=build,
)

__all__ = ["STAGE", "build"]
