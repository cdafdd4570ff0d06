"""The report's key numbers, declared like a figure's: per slope (its attractor, metrics, B fraction
and closest approach, each from the store of the grid the figures draw) and the crisis."""

from __future__ import annotations

from ..figures import Need, Number
from ..figures.metrics import METRICS_GAMMAS, alpha_number

__all__ = ["REPORT_GAMMAS", "per_gamma_numbers", "crisis_numbers"]

REPORT_GAMMAS = METRICS_GAMMAS  # every slope a figure of the paper draws


def per_gamma_numbers(gamma: float) -> dict:
    """``{key: Number}`` of one slope's row of the report."""
    steps, metrics = Need("steps", gamma, "rotated"), Need("metrics", gamma, "rotated")
    att, con = Need("attractor", gamma, None), Need("contact", gamma, "rotated")
    return {
        "grid": Number("steps grid (rows, cols) of the rotated window", steps, "shape:steps", fmt="d"),
        "B fraction": Number("fraction of the rotated window in B", steps, "mean:in_basin", "1", fmt=".4g"),
        "area D": Number(
            "area of D",
            metrics,
            "var:area_D",
            "rad^2/sqrt(l/g)",
            error="var:area_D_err",
            note="+- |A_h - A_2h|",
        ),
        "area B": Number(
            "area of B",
            metrics,
            "var:area_B",
            "rad^2/sqrt(l/g)",
            error="var:area_B_err",
            note="+- |A_h - A_2h|",
        ),
        "alpha": alpha_number(metrics),
        "period": Number("period of the attractor (0: not periodic)", att, "attr:period", "1", fmt="d"),
        "Lyapunov": Number("largest Lyapunov exponent", att, "attr:lyapunov", "1/step", fmt=".3g"),
        "multipliers": Number("multipliers of the periodic orbit", att, "complex:multipliers", fmt=".4g"),
        "closest approach": Number(
            "closest approach of the attractor to the complement of B",
            con,
            "var:min_distance",
            "rad",
            lower="var:min_distance_lower",
            note="walker.metrics.closest_approach; lower end: the finest local grid's resolution",
            fmt=".3g",
        ),
    }


SWEEP = Need("sweep", None, None)


def crisis_numbers() -> dict:
    """``{key: Number}`` of the crisis section of the report."""
    return {
        "gamma_c": Number(
            "boundary-crisis slope",
            SWEEP,
            "attr:gamma_c",
            "rad",
            lower="attr:gamma_c_lo",
            upper="attr:gamma_c_hi",
            fmt=".7g",
        ),
        "period doublings": Number(
            "period-doubling slopes", SWEEP, "attr:period_doublings", "rad", fmt=".6g"
        ),
        "Feigenbaum ratios": Number(
            "ratios of successive doubling intervals", SWEEP, "attr:feigenbaum_ratios", "1", fmt=".3g"
        ),
        "lifetime exponent": Number(
            "exponent of the transient lifetime beyond gamma_c",
            SWEEP,
            "attr:lifetime_exponent",
            "1",
            error="attr:lifetime_exponent_err",
            fmt=".3g",
        ),
    }
