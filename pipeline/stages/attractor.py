"""attractor: samples of the attractor of S at gamma, its period, Lyapunov exponent, periodic orbit."""

from __future__ import annotations

from ..config import integrator_settings, model_of
from .base import Stage


def build(cfg: dict, inputs: dict):
    import numpy as np
    import xarray as xr

    from walker.attractor import attractor

    a = cfg["attractor"]
    res = attractor(
        cfg["gamma"],
        a["n_transient"],
        a["n_samples"],
        a["seed"],
        max_period=a["max_period"],
        settings=integrator_settings(cfg["integrator"]),
        model=model_of(cfg),
    )
    pts = np.asarray(res.points, dtype=float).reshape(-1, 2)
    times = np.asarray(res.step_times, dtype=float)[: pts.shape[0]]
    orb = res.orbit
    mult = np.asarray(orb.multipliers if orb is not None else [], dtype=complex)
    opts = np.asarray(orb.points if orb is not None else np.empty((0, 2)), dtype=float)
    jac = np.asarray(orb.jacobian if orb is not None else np.empty((0, 0)), dtype=float)
    return xr.Dataset(
        {
            "theta1": ("sample", pts[:, 0], {"units": "rad", "long_name": "theta1 of the attractor sample"}),
            "dtheta1": (
                "sample",
                pts[:, 1],
                {"units": "rad / sqrt(l/g)", "long_name": "theta1' of the attractor sample"},
            ),
            "step_time": (
                "sample",
                times,
                {"units": "sqrt(l/g)", "long_name": "duration of the step from the sample"},
            ),
        },
        attrs={
            "period": int(res.period),
            "lyapunov": float(res.lyapunov),
            "fell": bool(res.fell),
            "multipliers_real": mult.real.tolist(),
            "multipliers_imag": mult.imag.tolist(),
            "orbit_theta1": opts[:, 0].tolist(),
            "orbit_dtheta1": opts[:, 1].tolist(),
            # 2x2 Jacobian of S^period at the first orbit point, row-major ([] when not periodic)
            "orbit_jacobian": jac.ravel().tolist(),
            "stable": bool(orb.stable) if orb is not None else False,
            "n_transient": a["n_transient"],
            "seed": a["seed"],
        },
    )


STAGE = Stage(
    name="attractor",
    module_file=__file__,
    reads=("gamma", "attractor", "integrator"),
    build=build,
)

__all__ = ["STAGE", "build"]
