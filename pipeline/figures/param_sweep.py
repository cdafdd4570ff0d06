"""The bifurcation diagram along a model parameter (task=crisis with ``sweep.parameter``): the
attractor's theta1 samples against the parameter, the flips and the crisis bracket marked, and the
largest Lyapunov exponent below. Draws a ``param_sweep`` store."""

from __future__ import annotations

import math

import numpy as np

from .base import new_figure, save
from .panels import letter

__all__ = ["draw_param_sweep"]

SYMBOLS = {"hip_stiffness": "k", "push_off": "P", "push_off_gain": r"\kappa", "gamma": r"\gamma"}


def draw_param_sweep(ds, gamma: float, outdir) -> list:
    """Write ``param_sweep_<parameter>_gamma<gamma>.png/.pdf`` into ``outdir``; returns the paths."""
    name = str(ds.attrs["parameter"])
    v = np.asarray(ds["value"].values, dtype=float)
    th = np.asarray(ds["theta1"].values, dtype=float)
    lyap = np.asarray(ds["lyapunov"].values, dtype=float)
    fig = new_figure(6.6, 5.6)
    ax, bx = fig.subplots(2, 1, sharex=True, height_ratios=[3, 1.3])
    xs = np.repeat(v, th.shape[1])
    ax.plot(xs, th.ravel(), ",", color="k", alpha=0.6, rasterized=True)
    sym = SYMBOLS.get(name, name)
    for f, p, side in zip(
        ds.attrs["flips"], ds.attrs["flip_periods"], ds.attrs["flip_stable_sides"], strict=True
    ):
        ax.axvline(f, color="tab:blue", ls="--", lw=0.9)
        ax.text(
            f,
            1.01,
            f"{p}:{2 * p}" if side == "below" else f"{2 * p}:{p}",
            color="tab:blue",
            transform=ax.get_xaxis_transform(),
            ha="center",
            va="bottom",
            fontsize=7,
        )
    lo, hi = float(ds.attrs["crisis_lo"]), float(ds.attrs["crisis_hi"])
    if math.isfinite(lo) and math.isfinite(hi):
        ax.axvspan(lo, hi, color="tab:red", alpha=0.25, lw=0)
        ax.axvline(
            0.5 * (lo + hi), color="tab:red", lw=1.0, label=rf"crisis ${sym}_c \in [{lo:.4g}, {hi:.4g}]$"
        )
        ax.legend(loc="best", fontsize=8)
    ax.set_ylabel(r"attractor $\theta_1$ on T(H) (rad)")
    bx.plot(v, lyap, "o-", ms=2.5, lw=0.8, color="0.2")
    bx.axhline(0.0, color="0.6", lw=0.8)
    bx.set_ylabel("Lyapunov\nexponent (1/step)")
    bx.set_xlabel(f"${sym}$")
    letter(ax, "A")
    letter(bx, "B")
    label = ds.attrs.get("model_label", "")
    fig.suptitle(
        rf"bifurcation diagram along ${sym}$ at $\gamma={gamma:g}$" + (f" ({label})" if label else ""),
        fontsize=10,
    )
    return save(fig, outdir, f"param_sweep_{name}_gamma{gamma:g}")
