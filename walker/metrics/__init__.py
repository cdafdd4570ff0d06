"""Numbers for "thin and fractal-like": areas, uncertainty exponents, basin entropy, widths, distances.

Pure functions over gridded arrays (no IO). Grid layout follows ``docs/data.md``: 2-D arrays have
dims ``("y", "x")``, i.e. ``array[j, i]`` sits at the cell centre ``(x[i], y[j])`` of a uniform grid;
``frame = "section"`` means ``x = theta1``, ``y = theta1'``; ``frame = "rotated"`` means
``x = u = theta1 + theta1'``, ``y = v = theta1 - theta1'``. Areas, widths and distances are always
returned in *section* units (rad^2, rad, Euclidean in ``(theta1, theta1')``), whatever the frame.

Labels for walker grids (``docs/data.md`` ``steps`` stores): the two-colour picture ``in_basin``
(B against everything else) for the uncertainty exponent of the boundary of B, ``steps >= 1`` for
D (whose boundary is smooth: alpha ~ 1), and :func:`step_classes` (falls after 0..K-1 steps, after
>= K steps, in B) for the basin entropy, whose fractal test needs more than two colours to exceed
ln 2.
"""

from ._grid import FRAMES
from .areas import area, area_with_error
from .contact import (
    Contact,
    ContactConvergence,
    closest_approach,
    contact_candidates,
    contact_convergence,
    measure_contact,
)
from .distance import NearestComplement, distance_to_complement
from .entropy import BasinEntropy, basin_entropy, step_classes
from .grid_metrics import GridMetrics, grid_metrics
from .resolution import boundary_mask, share_error
from .uncertainty import (
    LINEAR_REGION_TOL,
    UncertaintyFit,
    default_ks,
    fit_uncertainty,
    linear_region,
    uncertainty_exponent,
    uncertainty_fraction,
)
from .widths import width_profile

__all__ = [
    "boundary_mask",
    "share_error",
    "FRAMES",
    "UncertaintyFit",
    "BasinEntropy",
    "NearestComplement",
    "Contact",
    "ContactConvergence",
    "closest_approach",
    "contact_candidates",
    "measure_contact",
    "contact_convergence",
    "GridMetrics",
    "area",
    "area_with_error",
    "uncertainty_fraction",
    "uncertainty_exponent",
    "fit_uncertainty",
    "linear_region",
    "LINEAR_REGION_TOL",
    "basin_entropy",
    "step_classes",
    "default_ks",
    "width_profile",
    "distance_to_complement",
    "grid_metrics",
]
