"""walker: the simplest walking model (Garcia et al. 1998, beta -> 0) as fast, verified numerics.

Pure numerics on arrays (numpy, scipy, numba; no IO, no dask, no plotting). One module per concept:
:mod:`~walker.model` (equations, jump T, energy, W^cs), :mod:`~walker.frames` (section and rotated
coordinates), :mod:`~walker.grid` (grids of starting points), :mod:`~walker.integrate` (Taylor
integrator, heelstrike location), :mod:`~walker.events` (heelstrike location on one integrator step),
:mod:`~walker.stride` (S and step counting), :mod:`~walker.lanes` and :mod:`~walker.simd` (the
stride kernel across SIMD lanes), :mod:`~walker.noise` and :mod:`~walker.philox` (strides on a
rough slope, counter-based random slopes), :mod:`~walker.capture`,
:mod:`~walker.capture_regions`, :mod:`~walker.capture_plan` (early capture), :mod:`~walker.refine`
(boundary refinement of a tile), :mod:`~walker.orbits`, :mod:`~walker.doubling`,
:mod:`~walker.attractor`, :mod:`~walker.bifurcation`, :mod:`~walker.sweep` (the crisis sweep),
:mod:`~walker.separatrix`, :mod:`~walker.linearized`, :mod:`~walker.metrics` (areas, uncertainty
exponent, entropies, widths, distances, contact), :mod:`~walker.terrain` (lifetimes on rough
terrain: Monte Carlo and the cell Markov chain), :mod:`~walker.paper` (the paper's windows).
"""

from ._cache_guard import invalidate_stale_kernels as _invalidate_stale_kernels
from ._cache_guard import source_hash as source_version

_invalidate_stale_kernels()

from . import frames, grid, linearized, metrics, paper, refine, separatrix, terrain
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
from .capture_plan import CapturePlan, plan_capture
from .capture_regions import OrbitRegions, orbit_regions
from .doubling import Cascade, PeriodDoubling, flip_function, period_doubling, period_doubling_cascade
from .frames import from_frame, from_rotated, to_frame, to_rotated
from .integrate import (
    FALL_BACKWARD,
    FALL_CAUSES,
    FALL_CONTACT_AWAY,
    FALL_HIP_GROUND,
    FALL_INVALID,
    FALL_NONE,
    FALL_TIMEOUT,
)
from .model import energy_excess, jump, jump_points, rhs, section_state, stance_energy, wcs, wcu
from .noise import noisy_count_steps, noisy_count_steps_serial, noisy_slopes
from .orbits import (
    OrbitBranch,
    PeriodicOrbit,
    continue_orbits,
    iterate_map,
    map_jacobian,
    periodic_orbit,
    short_period_orbit,
)
from .refine import AuditSummary, TileResult, audit_summary, refine_tile
from .separatrix import bisect_separatrix, saddle_branches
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
from .sweep import CrisisSweep, crisis_sweep
from .terrain import (
    AttractorLifetime,
    LifetimeMap,
    TerrainChain,
    attractor_lifetime,
    lifetime_map,
    terrain_chain,
)

__all__ = [
    "source_version",
    "frames",
    "grid",
    "linearized",
    "metrics",
    "paper",
    "refine",
    "separatrix",
    "to_frame",
    "from_frame",
    "jump_points",
    "CapturePlan",
    "plan_capture",
    "AuditSummary",
    "TileResult",
    "audit_summary",
    "refine_tile",
    "bisect_separatrix",
    "saddle_branches",
    "CrisisSweep",
    "crisis_sweep",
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
