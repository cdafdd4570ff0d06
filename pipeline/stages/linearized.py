"""linearized: the paper's linearized U^-1 along the segment PQ (C1, C2, Delta, phi, K, d; Figs. 11-13)."""

from __future__ import annotations

from .base import Stage

_ATTRS = {
    "theta1_h": ("rad", "theta1- of the point of PQ on H"),
    "dtheta1_h": ("rad / sqrt(l/g)", "theta1'- of the point of PQ on H"),
    "C1": ("rad", "coefficient of exp(t) (eq. c1_c2)"),
    "C2": ("rad", "coefficient of exp(-t) (eq. c1_c2)"),
    "delta": ("sqrt(l/g)", "step duration Delta"),
    "phi": ("rad", "swing-leg phase phi (unwrapped)"),
    "K": ("rad", "swing-leg amplitude K"),
    "theta1_start": ("rad", "theta1(-Delta) on T(H)"),
    "dtheta1_start": ("rad / sqrt(l/g)", "theta1'(-Delta) on T(H)"),
    "d": ("rad", "distance of Theta(-Delta) to E^cu"),
    "ratio": ("1", "-theta1'(-Delta) / (theta1(-Delta) + gamma/3)"),
    "on_branch": ("1", "on the branch continued from the large-C2 end (before the fold near C2 ~ 0.005)"),
}

# How walker.linearized.segment_pq reads the paper's line (the literal reading is inconsistent with the
# paper's own C1, C2 ranges; evidence in segment_pq's docstring and benchmarks/linearized_check.py).
_SEGMENT = (
    "PQ: the paper's line y = 0.86 x - 0.037, -0.364 < x < -0.199, read with its symbols swapped: "
    "x = theta1'+ (post-impact rate), y = theta1- (reading='swapped' of walker.linearized.segment_pq)"
)


def build(cfg: dict, inputs: dict):
    import numpy as np
    import xarray as xr

    from walker.linearized import along_segment

    out = along_segment(cfg["gamma"], cfg["linearized"]["n"])
    data = {}
    for name, arr in out.items():
        units, long_name = _ATTRS.get(name, ("1", name))
        dtype = bool if name == "on_branch" else float
        data[name] = ("sample", np.asarray(arr, dtype=dtype), {"units": units, "long_name": long_name})
    return xr.Dataset(data, attrs={"segment": _SEGMENT, "segment_reading": "swapped"})


def applies(cfg: dict) -> bool:
    """The paper defines the segment PQ at one slope only (``walker.linearized.PQ_GAMMA``)."""
    from walker.linearized import PQ_GAMMA

    return abs(cfg["gamma"] - PQ_GAMMA) < 1e-12


STAGE = Stage(
    name="linearized",
    module_file=__file__,
    reads=("gamma", "linearized"),
    build=build,
    applies=applies,
)

__all__ = ["STAGE", "applies", "build"]
