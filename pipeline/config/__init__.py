"""The configuration: schema (with each field's check and documentation), presets, validation,
Hydra composition and the preflight probes.

Lowest layer of the pipeline: it imports only :mod:`walker` (for the paper's windows, the models'
parameter tables and the integrator settings) and Hydra/OmegaConf.
"""

from .checks import ConfigError, suggestion
from .compose import compose, compose_plain, register, shape_error
from .grids import (
    apply_grid_choice,
    load_grid,
    relevant_grid,
    terrain_grid,
    with_overrides,
    with_terrain_grid,
)
from .keys import known_keys, unknown_key_message
from .model import MODEL_KEYS, model_of, model_overrides, model_params, model_record
from .presets import CONF_DIR, known_grids, known_presets
from .schema import (
    BASIN_STAGES,
    FRAMES,
    TASKS,
    AttractorConf,
    Config,
    ContactConf,
    DaskConf,
    DesignConf,
    ExperimentConf,
    FiguresConf,
    GridConf,
    IntegratorConf,
    LinearizedConf,
    ManifoldsConf,
    MetricsConf,
    ModelConf,
    OutputConf,
    PreimageConf,
    StepsConf,
    SweepConf,
    TerrainConf,
    integrator_settings,
)
from .validate import schema_fields, to_plain, validate

__all__ = [
    "ConfigError",
    "CONF_DIR",
    "TASKS",
    "BASIN_STAGES",
    "FRAMES",
    "Config",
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
    "FiguresConf",
    "ExperimentConf",
    "ModelConf",
    "DesignConf",
    "MODEL_KEYS",
    "model_of",
    "model_overrides",
    "model_params",
    "model_record",
    "compose",
    "compose_plain",
    "register",
    "shape_error",
    "apply_grid_choice",
    "load_grid",
    "relevant_grid",
    "with_overrides",
    "terrain_grid",
    "with_terrain_grid",
    "known_keys",
    "known_grids",
    "known_presets",
    "suggestion",
    "unknown_key_message",
    "integrator_settings",
    "schema_fields",
    "to_plain",
    "validate",
]
