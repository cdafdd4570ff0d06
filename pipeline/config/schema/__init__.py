"""The configuration schema: one dataclass per section, every field with its documentation and check.

Hydra composes ``conf/config.yaml`` over :class:`Config` (registered as ``walkbasin_schema``), so
unknown keys and wrong types are refused while composing. Each field's ``metadata`` holds ``doc``
(what it is) and ``check`` (a :mod:`pipeline.config.checks` object: what values are allowed), and
each section's ``relations(section, cfg)`` checks what involves several fields (a window inside
T(H), a chunk dividing the grid); :func:`pipeline.config.validate` runs them all, and
``docs/configuration.md`` is generated from the same metadata.

Chunk rule: ``grid.chunk`` must divide ``grid.shape`` exactly in both directions, so that every tile
is exactly one zarr chunk and no two writers share a chunk.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from walker.paper import GAMMA_MAIN

from ..checks import Choice, ListOf
from .analysis import (
    AttractorConf,
    ContactConf,
    LinearizedConf,
    ManifoldsConf,
    MetricsConf,
    PreimageConf,
    RobustnessConf,
    SweepConf,
    TerrainConf,
)
from .fields import MAX_POINTS, MAX_TILES, SLOPE, meta
from .model import DesignConf, ModelConf
from .run import (
    FRAMES,
    DaskConf,
    ExperimentConf,
    FiguresConf,
    GridConf,
    IntegratorConf,
    OutputConf,
    StepsConf,
    integrator_settings,
)

__all__ = [
    "TASKS",
    "BASIN_STAGES",
    "FRAMES",
    "MAX_POINTS",
    "MAX_TILES",
    "GridConf",
    "StepsConf",
    "IntegratorConf",
    "OutputConf",
    "DaskConf",
    "AttractorConf",
    "PreimageConf",
    "LinearizedConf",
    "ManifoldsConf",
    "ContactConf",
    "MetricsConf",
    "SweepConf",
    "TerrainConf",
    "RobustnessConf",
    "FiguresConf",
    "ExperimentConf",
    "ModelConf",
    "DesignConf",
    "Config",
    "integrator_settings",
]

TASKS = ("basin", "crisis", "figures", "paper", "metrics-table", "terrain", "design", "robustness")
# Per-gamma data stages of task=basin, in order.
BASIN_STAGES = ("steps", "attractor", "manifolds", "preimage", "linearized", "contact", "metrics")


@dataclass
class Config:
    gamma: float = field(default=GAMMA_MAIN, metadata=meta("the slope (rad)", SLOPE))
    task: str = field(default="basin", metadata=meta("what to run", Choice(TASKS)))
    stages: list[str] = field(
        default_factory=list,
        metadata=meta("the stages of task=basin", ListOf(Choice(BASIN_STAGES), empty="empty = all")),
    )
    model: ModelConf = field(default_factory=ModelConf)
    grid: GridConf = field(default_factory=GridConf)
    steps: StepsConf = field(default_factory=StepsConf)
    integrator: IntegratorConf = field(default_factory=IntegratorConf)
    output: OutputConf = field(default_factory=OutputConf)
    dask: DaskConf = field(default_factory=DaskConf)
    attractor: AttractorConf = field(default_factory=AttractorConf)
    preimage: PreimageConf = field(default_factory=PreimageConf)
    linearized: LinearizedConf = field(default_factory=LinearizedConf)
    manifolds: ManifoldsConf = field(default_factory=ManifoldsConf)
    contact: ContactConf = field(default_factory=ContactConf)
    metrics: MetricsConf = field(default_factory=MetricsConf)
    sweep: SweepConf = field(default_factory=SweepConf)
    terrain: TerrainConf = field(default_factory=TerrainConf)
    robustness: RobustnessConf = field(default_factory=RobustnessConf)
    figures: FiguresConf = field(default_factory=FiguresConf)
    experiment: ExperimentConf = field(default_factory=ExperimentConf)
    design: DesignConf = field(default_factory=DesignConf)
