"""manifolds: W^cs cap T(H) (analytic and checked by bisection) and the saddle's W^s, W^u (Fig. 3)."""

from __future__ import annotations

from walker.separatrix import BRANCHES, bisect_separatrix, saddle_branches

from ..config import integrator_settings
from .base import Stage


def build(cfg: dict, inputs: dict):
    import numpy as np
    import xarray as xr

    import walker

    m, gamma = cfg["manifolds"], cfg["gamma"]
    th = np.linspace(m["theta1"][0], m["theta1"][1], m["n"])
    exact = walker.wcs(th, gamma)
    numeric = bisect_separatrix(
        th, gamma, tol=m["bisect_tol"], settings=integrator_settings(cfg["integrator"])
    )
    bt, bd = saddle_branches(gamma, m["branch_points"], m["branch_span"])
    omega = "rad / sqrt(l/g)"
    return xr.Dataset(
        {
            "dtheta1": ("s", exact, {"units": omega, "long_name": "theta1' on W^cs cap T(H) (analytic)"}),
            "dtheta1_numeric": (
                "s",
                numeric,
                {"units": omega, "long_name": "theta1' on W^cs cap T(H) (bisection on walker's fall causes)"},
            ),
            "u": ("s", th + exact, {"units": "rad", "long_name": "u = theta1 + theta1' of W^cs cap T(H)"}),
            "v": ("s", th - exact, {"units": "rad", "long_name": "v = theta1 - theta1' of W^cs cap T(H)"}),
            "branch_theta1": (("branch", "p"), bt, {"units": "rad", "long_name": "theta1 on the branch"}),
            "branch_dtheta1": (("branch", "p"), bd, {"units": omega, "long_name": "theta1' on the branch"}),
        },
        coords={
            "theta1": ("s", th, {"units": "rad", "long_name": "stance angle theta1 on T(H)"}),
            "branch": ("branch", list(BRANCHES), {"long_name": "W^s / W^u branch of the stance saddle"}),
        },
        attrs={
            "max_abs_deviation": float(np.nanmax(np.abs(numeric - exact))),
            "n_failed_brackets": int(np.isnan(numeric).sum()),
            "bisect_tol": m["bisect_tol"],
        },
    )


STAGE = Stage(
    name="manifolds",
    module_file=__file__,
    reads=("gamma", "manifolds", "integrator"),
    build=build,
)

__all__ = ["STAGE", "build"]
