"""The stage registry: name -> :class:`~pipeline.stages.base.Stage`.

Adding a stage = one module defining ``STAGE`` + one line below.
"""

from __future__ import annotations

from . import (
    attractor,
    contact,
    linearized,
    manifolds,
    metrics,
    param_sweep,
    preimage,
    robustness,
    steps,
    sweep,
    terrain,
    terrain_map,
)
from .base import Stage, Tiling

STAGES: dict[str, Stage] = {
    s.STAGE.name: s.STAGE
    for s in (
        steps,
        attractor,
        manifolds,
        preimage,
        linearized,
        contact,
        metrics,
        sweep,
        param_sweep,
        terrain,
        terrain_map,
        robustness,
    )
}

__all__ = ["STAGES", "Stage", "Tiling"]
