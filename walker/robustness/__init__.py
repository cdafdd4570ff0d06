"""How far each gait is from falling, measured the ways the field measures it.

:mod:`~walker.robustness.outcomes` (three outcomes: walks, falls forward, falls backward),
:mod:`~walker.robustness.wada` (the Wada grid test of Daza et al. 2015),
:mod:`~walker.robustness.fatal` (minimal fatal perturbation, Halekotte & Feudel 2020, and the fatal
push along the step), :mod:`~walker.robustness.sensitivity` (the gait sensitivity norm of Hobbelen &
Wisse 2007), :mod:`~walker.robustness.basin_stability` (local basin stability, Menck et al. 2013).
Every walker function takes ``model=`` (None: the paper's model).
"""

from __future__ import annotations

from .basin_stability import (
    BasinStability,
    basin_stability_mc,
    disc_samples,
    grid_basin_stability,
    local_basin_stability,
)
from .fatal import FatalPerturbation, FatalPush, fatal_push, gait_point, minimal_fatal_perturbation
from .outcomes import (
    OUTCOME_BACKWARD,
    OUTCOME_FORWARD,
    OUTCOME_NONE,
    OUTCOME_WALKS,
    OUTCOMES,
    outcome_labels,
    outcome_shares,
)
from .radial import first_fatal_radius, minimal_fatal_radius
from .sensitivity import GaitSensitivity, gait_sensitivity_norm, linear_gsn
from .wada import WadaResult, wada_test

__all__ = [
    "OUTCOMES",
    "OUTCOME_WALKS",
    "OUTCOME_FORWARD",
    "OUTCOME_BACKWARD",
    "OUTCOME_NONE",
    "outcome_labels",
    "outcome_shares",
    "WadaResult",
    "wada_test",
    "first_fatal_radius",
    "minimal_fatal_radius",
    "FatalPerturbation",
    "FatalPush",
    "minimal_fatal_perturbation",
    "fatal_push",
    "gait_point",
    "GaitSensitivity",
    "gait_sensitivity_norm",
    "linear_gsn",
    "BasinStability",
    "disc_samples",
    "basin_stability_mc",
    "local_basin_stability",
    "grid_basin_stability",
]
