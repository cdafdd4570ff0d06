"""metrics: areas of D and B, uncertainty exponent of the boundary of B, widths across W^cs."""

from __future__ import annotations

from .base import Stage


def _available() -> bool:
    try:
        import walker.metrics  # noqa: F401
    except ImportError:
        return False
    return True


def build(cfg: dict, inputs: dict):
    import numpy as np
    import xarray as xr

    import walker
    from walker import metrics as wm

    from ..results import open_path

    ds = open_path(inputs["steps"])
    x, y, frame = ds["x"].values, ds["y"].values, ds.attrs["frame"]
    in_d = ds["steps"].values >= 1
    in_b = ds["in_basin"].values.astype(bool)
    fit = wm.uncertainty_exponent(in_b, float(x[1] - x[0]))
    n_bins = cfg["metrics"]["n_bins"]
    wd = wm.width_profile(in_d, x, y, frame, cfg["gamma"], n_bins)
    wb = wm.width_profile(in_b, x, y, frame, cfg["gamma"], n_bins)
    # Position along W^cs as v = theta1 - theta1' on the curve (what the figures plot against).
    v = wd["theta1"] - walker.wcs(wd["theta1"], cfg["gamma"])
    pref = float(np.exp(np.mean(np.log(fit.f[fit.f > 0]) - fit.alpha * np.log(fit.eps[fit.f > 0]))))
    return xr.Dataset(
        {
            "area_D": (
                (),
                wm.area(in_d, x, y, frame),
                {"units": "rad^2 / sqrt(l/g)", "long_name": "area of D"},
            ),
            "area_B": (
                (),
                wm.area(in_b, x, y, frame),
                {"units": "rad^2 / sqrt(l/g)", "long_name": "area of B"},
            ),
            "alpha": (
                (),
                fit.alpha,
                {"units": "1", "long_name": "uncertainty exponent of the boundary of B"},
            ),
            "alpha_stderr": ((), fit.stderr, {"units": "1", "long_name": "standard error of alpha"}),
            "f_prefactor": ((), pref, {"units": "1", "long_name": "prefactor of f = prefactor eps^alpha"}),
            "f_eps": ("eps", fit.f, {"units": "1", "long_name": "fraction of eps-uncertain points of B"}),
            "width_D": ("v", wd["width"], {"units": "rad", "long_name": "width of D across W^cs"}),
            "width_B": ("v", wb["width"], {"units": "rad", "long_name": "width of B across W^cs"}),
        },
        coords={
            "eps": ("eps", fit.eps, {"units": "rad", "long_name": "shift eps (grid x units)"}),
            "v": ("v", v, {"units": "rad", "long_name": "v = theta1 - theta1' along W^cs"}),
            "theta1_bin": ("v", wd["theta1"], {"units": "rad", "long_name": "theta1 of the bin centre"}),
        },
        attrs={"fit_range": list(fit.fit_range), "frame": frame},
    )


STAGE = Stage(
    name="metrics",
    module_file=__file__,
    reads=("gamma", "metrics"),
    needs=("steps",),
    build=build,
    available=_available,
)

__all__ = ["STAGE", "build"]
