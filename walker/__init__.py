"""walker: the simplest walking model (Garcia et al. 1998, beta -> 0) as fast, verified numerics."""

import numpy as _np

from ._cache_guard import invalidate_stale_kernels as _invalidate_stale_kernels
from ._cache_guard import source_hash as source_version

_invalidate_stale_kernels()

from . import linearized, metrics, terrain
from .attractor import Attractor, attractor, detect_period, lyapunov_exponent, perturbed_starts
from .bifurcation import (
    AttractorSweep,
    Crisis,
    EscapePaths,
    LifetimeFit,
    attractor_survives,
    bisect_crisis,
    escape_paths,
    escape_times,
    fit_lifetime_exponent,
    follow_attractor,
    locate_crisis,
    logistic_step,
    survives_all,
    transient_lifetimes,
    walker_step,
)
from .capture import CaptureIndex, capture_index, capture_radius
from .capture_regions import OrbitRegions, orbit_regions
from .integrate import (
    FALL_BACKWARD,
    FALL_CAUSES,
    FALL_CONTACT_AWAY,
    FALL_HIP_GROUND,
    FALL_INVALID,
    FALL_NONE,
    FALL_TIMEOUT,
)
from .model import (
    energy_excess,
    from_rotated,
    jump,
    rhs,
    section_state,
    stance_energy,
    to_rotated,
    wcu,
)
from .noise import noisy_count_steps, noisy_count_steps_serial, noisy_slopes
from .orbits import (
    Cascade,
    OrbitBranch,
    PeriodDoubling,
    PeriodicOrbit,
    continue_orbits,
    flip_function,
    iterate_map,
    map_jacobian,
    period_doubling,
    period_doubling_cascade,
    periodic_orbit,
    short_period_orbit,
)
from .stride import (
    COUNTING_SETTINGS,
    DEFAULT_SETTINGS,
    IntegratorSettings,
    count_steps,
    count_steps_serial,
    heelstrike,
    orbit,
    stride,
)
from .terrain import (
    AttractorLifetime,
    LifetimeMap,
    TerrainChain,
    attractor_lifetime,
    lifetime_map,
    terrain_chain,
)


def wcs(theta1, gamma):
    """theta1' on W^cs cap T(H) (the exact separatrix ``-2 sin((theta1 - gamma)/2)``), array in/out."""
    return -2.0 * _np.sin(0.5 * (_np.asarray(theta1, dtype=float) - float(gamma)))


__all__ = [
    "source_version",
    "linearized",
    "metrics",
    "FALL_BACKWARD",
    "FALL_CAUSES",
    "FALL_CONTACT_AWAY",
    "FALL_HIP_GROUND",
    "FALL_INVALID",
    "FALL_NONE",
    "FALL_TIMEOUT",
    "DEFAULT_SETTINGS",
    "COUNTING_SETTINGS",
    "IntegratorSettings",
    "capture_radius",
    "capture_index",
    "CaptureIndex",
    "orbit_regions",
    "OrbitRegions",
    "count_steps",
    "count_steps_serial",
    "noisy_count_steps",
    "noisy_count_steps_serial",
    "noisy_slopes",
    "energy_excess",
    "from_rotated",
    "heelstrike",
    "jump",
    "orbit",
    "rhs",
    "section_state",
    "stance_energy",
    "stride",
    "to_rotated",
    "wcs",
    "wcu",
    "Attractor",
    "attractor",
    "detect_period",
    "lyapunov_exponent",
    "perturbed_starts",
    "AttractorSweep",
    "Crisis",
    "EscapePaths",
    "LifetimeFit",
    "attractor_survives",
    "bisect_crisis",
    "escape_paths",
    "escape_times",
    "fit_lifetime_exponent",
    "follow_attractor",
    "locate_crisis",
    "logistic_step",
    "survives_all",
    "transient_lifetimes",
    "walker_step",
    "Cascade",
    "OrbitBranch",
    "PeriodDoubling",
    "PeriodicOrbit",
    "continue_orbits",
    "flip_function",
    "iterate_map",
    "map_jacobian",
    "period_doubling",
    "period_doubling_cascade",
    "periodic_orbit",
    "short_period_orbit",
    "terrain",
    "AttractorLifetime",
    "LifetimeMap",
    "TerrainChain",
    "attractor_lifetime",
    "lifetime_map",
    "terrain_chain",
]
