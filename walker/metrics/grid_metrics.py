"""Every number of "thin and fractal-like" for one grid of step counts, in one call.

:func:`grid_metrics` measures, on a steps grid (``steps``, ``in_basin`` on cell-centre axes ``x``,
``y`` of a frame; ``docs/data.md``): the areas of D, B and S^-n(D) with their grid-convergence
errors, the uncertainty exponent of B's boundary (two fits and its grid-convergence error), the basin
entropies, and the widths of D and B across W^cs. The rules are in :data:`ERROR_RULE` and
:data:`CLASS_RULE`; each piece is the function of this package named in :class:`GridMetrics`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .. import _checks
from ..model import wcs
from ..models import check_model
from .areas import area_with_error
from .entropy import BasinEntropy, basin_entropy, step_classes
from .uncertainty import (
    LINEAR_REGION_TOL,
    UncertaintyFit,
    default_ks,
    fit_uncertainty,
    uncertainty_exponent,
    uncertainty_fraction,
)
from .widths import width_profile

__all__ = ["GridMetrics", "grid_metrics", "ERROR_RULE", "CLASS_RULE", "ALPHA_FITS"]

CLASS_RULE = (
    "step_classes(steps, in_basin, K): label k = falls after k steps (k = 0..K-1), K = falls after "
    ">= K steps, K + 1 = in B"
)
ERROR_RULE = (
    "area error = |A_h - A_2h|, alpha_grid_err = |alpha_h - alpha_2h|: the 2h values from the "
    "every-2nd-point subgrid of the same grid (alpha: same fit rule, shifts of 1 to min(shape)/16 points)"
)
ALPHA_FITS = ("linear", "all")


class GridMetrics(NamedTuple):
    """What :func:`grid_metrics` measured. Areas in section units (rad^2 / sqrt(l/g)), each with its
    grid-convergence error ``|A_h - A_2h|`` (``*_err``); ``n`` (1..n_preimages) with ``area_S``,
    ``area_S_err`` of S^-n(D) (steps >= n + 1); ``fit``: the uncertainty exponent of B's boundary
    (:class:`~walker.metrics.UncertaintyFit`, on the largest linear region or every shift, as asked),
    ``fit_all``: the fit over every shift, ``alpha_grid_err`` = ``|alpha_h - alpha_2h|``, ``fit_k``:
    the shifts (grid points) fitted, ``f_prefactor``: f = f_prefactor eps^alpha on the fitted range;
    ``entropy``: :class:`~walker.metrics.BasinEntropy`; ``width_D``, ``width_B``: the dicts of
    :func:`~walker.metrics.width_profile`; ``v``: v = theta1 - theta1' on W^cs at the width bins."""

    area_D: float
    area_D_err: float
    area_B: float
    area_B_err: float
    n: np.ndarray
    area_S: np.ndarray
    area_S_err: np.ndarray
    fit: UncertaintyFit
    fit_all: UncertaintyFit
    alpha_grid_err: float
    fit_k: tuple[int, int]
    f_prefactor: float
    entropy: BasinEntropy
    width_D: dict
    width_B: dict
    v: np.ndarray


def grid_metrics(
    steps,
    in_basin,
    x,
    y,
    frame: str,
    gamma: float,
    *,
    n_preimages: int,
    n_classes: int,
    entropy_box: int,
    n_bins: int,
    alpha_fit: str = "linear",
    alpha_tol: float = LINEAR_REGION_TOL,
    n_max: int | None = None,
    model=None,
) -> GridMetrics:
    """Every number of :class:`GridMetrics` from one steps grid (``steps``: integer counts >= 0,
    ``in_basin``: boolean; 2-D ``(len(y), len(x))`` arrays on the uniform cell-centre axes ``x``,
    ``y`` of ``frame``) at slope ``gamma`` (rad). ``alpha_fit``: ``"linear"`` (fit on the largest
    linear region of log f, relative tolerance ``alpha_tol``) or ``"all"`` (every shift with f > 0).
    ``n_max``: the grid's step cap; ``None``: the largest count, where B is not empty (its points
    walked ``n_max`` steps), else unknown. Counts above it, ``n_preimages > n_max - 1`` (S^-n(D) is
    ``steps >= n + 1``) and ``n_classes > n_max`` are refused. ``model``: a
    :class:`walker.models.Model` (None: the paper's model); it sets the range of ``gamma`` (nothing
    here runs a kernel, and W^cs is the same for every model)."""
    if alpha_fit not in ALPHA_FITS:
        raise ValueError(f"alpha_fit must be one of {ALPHA_FITS}, got {alpha_fit!r}")
    steps, in_b = _checks.step_counts(steps, in_basin, ndim=2)
    check_model(model).check_gamma(gamma)
    if n_max is not None:
        n_max = _checks.n_max(n_max)
        if steps.size and steps.max() > n_max:
            raise ValueError(f"steps must be at most n_max = {n_max}, got a count of {steps.max()}")
    elif in_b.any():
        n_max = int(steps.max())
    cap = _checks.N_MAX if n_max is None else n_max
    n_pre = _checks.integer("n_preimages", n_preimages, 0, cap - 1)
    n_classes = _checks.integer("n_classes", n_classes, 0, cap)
    entropy_box = _checks.integer("entropy_box", entropy_box, 2)
    n_bins = _checks.integer("n_bins", n_bins, 1)

    def area(mask):
        return area_with_error(mask, x, y, mask[::2, ::2], x[::2], y[::2], frame)

    a_d, e_d = area(steps >= 1)
    a_b, e_b = area(in_b)
    pre = [area(steps >= n + 1) for n in range(1, n_pre + 1)]
    ks = default_ks(in_b.shape)
    dx = float(x[1] - x[0])
    rule = "linear" if alpha_fit == "linear" else None  # uncertainty_exponent's fit_range
    tol = float(alpha_tol)

    f = uncertainty_fraction(in_b, ks)  # measured once, fitted twice

    def exponent(fit_range):
        try:
            return fit_uncertainty(ks, dx, f, fit_range=fit_range, tol=tol)
        except ValueError:  # B empty or without boundary on this grid: no exponent
            return UncertaintyFit(math.nan, math.nan, ks * dx, f, (math.nan, math.nan))

    fit_all = exponent(None)
    fit = exponent(rule) if rule else fit_all
    try:  # the same fit on the every-2nd-point subgrid (spacing 2 dx, the same largest eps)
        alpha_2h = uncertainty_exponent(in_b[::2, ::2], 2 * dx, fit_range=rule, tol=tol).alpha
    except ValueError:  # too small, or no boundary there
        alpha_2h = math.nan
    # the fitted line through the points it was fitted on
    ok = (fit.eps >= fit.fit_range[0]) & (fit.eps <= fit.fit_range[1])
    pref = (
        float(np.exp(np.mean(np.log(fit.f[ok]) - fit.alpha * np.log(fit.eps[ok]))))
        if ok.any() and math.isfinite(fit.alpha)
        else math.nan
    )
    k_used = ks[ok] if ok.any() else np.array([0])
    ent = basin_entropy(step_classes(steps, in_b, int(n_classes)), int(entropy_box))
    wd = width_profile(steps >= 1, x, y, frame, gamma, int(n_bins), model=model)
    wb = width_profile(in_b, x, y, frame, gamma, int(n_bins), model=model)
    return GridMetrics(
        area_D=a_d,
        area_D_err=e_d,
        area_B=a_b,
        area_B_err=e_b,
        n=np.arange(1, n_pre + 1),
        area_S=np.array([p[0] for p in pre], dtype=float),
        area_S_err=np.array([p[1] for p in pre], dtype=float),
        fit=fit,
        fit_all=fit_all,
        alpha_grid_err=abs(fit.alpha - alpha_2h),
        fit_k=(int(k_used.min()), int(k_used.max())),
        f_prefactor=pref,
        entropy=ent,
        width_D=wd,
        width_B=wb,
        v=wd["theta1"] - wcs(wd["theta1"], gamma),
    )
