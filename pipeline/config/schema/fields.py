"""What every schema section shares: field metadata, the slope check and the size limits of a tiling."""

from __future__ import annotations

from dataclasses import dataclass

from ..checks import Check, fail, number

__all__ = ["MAX_POINTS", "MAX_TILES", "SLOPE", "Slope", "meta", "check_tiling"]

# Sizes beyond these are mistakes, not experiments: the 2-D coordinates alone of 8192^2 points take
# 1 GiB, and every tile is one dask task and one file per variable.
MAX_POINTS = 8192 * 8192
MAX_TILES = 65536


@dataclass(frozen=True)
class Slope(Check):
    """A slope (rad) in the selected model's range (``walker.models.Model.check_gamma``): (0, 0.1) for
    the paper's passive walker, [0, 0.1) for one that walks on level ground (model=controlled)."""

    text: str = "a finite slope in (0, 0.1) for model=simplest, [0, 0.1) for model=controlled"

    def __call__(self, key, value, cfg):
        from walker.models import MODELS, simplest

        name = (cfg.get("model") or {}).get("name") if isinstance(cfg, dict) else None
        model = MODELS[name]() if name in MODELS else simplest()
        lo = "(" if model.slope_open_below else "["
        allowed = f"a finite slope in {lo}0, 0.1) for model {model.name}"
        number(key, value, allowed)
        try:
            model.check_gamma(value)
        except ValueError:
            fail(key, allowed, value)


SLOPE = Slope()


def meta(doc: str, check) -> dict:
    """Field metadata: ``doc`` (what the key is) and ``check`` (what it allows)."""
    return {"doc": doc, "check": check}


def check_tiling(prefix: str, shape, chunk) -> None:
    """Refuse a ``<prefix>shape`` of more than :data:`MAX_POINTS` points, or a ``<prefix>chunk`` that
    does not divide it exactly or gives more than :data:`MAX_TILES` tiles (raises ``ConfigError``);
    ``prefix`` ends with its separator: ``"grid."``, ``"terrain.map_"``."""
    shape_key, chunk_key = f"{prefix}shape", f"{prefix}chunk"
    rows, cols = shape
    if rows * cols > MAX_POINTS:
        fail(shape_key, f"[rows, cols] of positive integers with rows * cols <= {MAX_POINTS}", shape)
    crow, ccol = chunk
    if crow > rows or ccol > cols or rows % crow or cols % ccol:
        fail(chunk_key, f"[rows, cols] dividing {shape_key} {[rows, cols]} exactly", [crow, ccol])
    if (rows // crow) * (cols // ccol) > MAX_TILES:
        fail(chunk_key, f"[rows, cols] giving at most {MAX_TILES} tiles", [crow, ccol])
