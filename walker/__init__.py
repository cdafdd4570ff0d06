"""walker: passive and controlled bipedal walkers (the simplest walking model, Garcia et al. 1998, and
its controlled variant) as fast, verified numerics.

Pure numerics on arrays (numpy, scipy, numba; no IO, no dask, no plotting), in floors that import
downwards only (an import-linter contract in pyproject.toml keeps them):

1. **models** -- what a walker is: :mod:`~walker.models` (parameters, ranges, the equations every
   kernel uses: swing recurrence, jump with push-off, falls).
2. **kernels** -- strides of any model: :mod:`~walker.integrate` (Taylor integrator and its settings),
   :mod:`~walker.events` (heelstrike location), :mod:`~walker.simd` and :mod:`~walker.lanes` (the
   lane engine), :mod:`~walker.stride_kernels` (one stride, the one step-counting driver for
   deterministic and rough slopes, orbits), :mod:`~walker.capture`, :mod:`~walker.philox`.
3. **drivers** -- the public functions on arrays: :mod:`~walker.stride` (S, step counting),
   :mod:`~walker.noise` (rough slopes), :mod:`~walker.variational` (the stride's Jacobian),
   :mod:`~walker.feedback` (the push-off feedback's target gait).
4. **analyses** -- :mod:`~walker.orbits`, :mod:`~walker.doubling`, :mod:`~walker.attractor`,
   :mod:`~walker.bifurcation`, :mod:`~walker.sweep` and :mod:`~walker.parameter_sweep` (crisis sweeps
   along the slope or a model parameter), :mod:`~walker.separatrix`, :mod:`~walker.linearized`,
   :mod:`~walker.metrics`, :mod:`~walker.refine`, :mod:`~walker.capture_plan`,
   :mod:`~walker.capture_regions`, :mod:`~walker.terrain`, :mod:`~walker.robustness`,
   :mod:`~walker.model` (the paper model's functions on arrays: W^cs, W^cu, the jump).

Below them: :mod:`~walker.frames` (section and rotated coordinates), :mod:`~walker.paper` (the paper's
windows), :mod:`~walker.limits` (ranges the config layer checks too). Every public function takes
``model=`` (None: the paper's model).

Every name of ``__all__`` is loaded on first use: ``import walker`` imports neither numba nor scipy,
and numba's kernel cache is prepared (:mod:`walker._jit`) when the first kernel module is imported.
"""

import importlib

from ._cache_guard import source_hash as source_version

# Loaded on first use (PEP 562): ``import walker`` (and the config layer's ``walker.paper``) costs
# no numba and no scipy; a kernel module is imported, and numba's cache prepared, when a name from it
# is first asked for.
_SUBMODULES = (
    "frames",
    "grid",
    "linearized",
    "metrics",
    "models",
    "paper",
    "refine",
    "separatrix",
    "terrain",
)
_EXPORTS_BY_MODULE = {
    "attractor": ("Attractor", "attractor", "detect_period", "lyapunov_exponent", "perturbed_starts"),
    "bifurcation": (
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
    ),
    "capture": ("CaptureIndex", "capture_index", "capture_radius"),
    "capture_plan": ("CapturePlan", "plan_capture"),
    "capture_regions": ("OrbitRegions", "orbit_regions"),
    "doubling": ("Cascade", "PeriodDoubling", "flip_function", "period_doubling", "period_doubling_cascade"),
    "frames": ("from_frame", "from_rotated", "to_frame", "to_rotated"),
    "integrate": (
        "COUNTING_SETTINGS",
        "DEFAULT_SETTINGS",
        "IntegratorSettings",
        "FALL_BACKWARD",
        "FALL_CAUSES",
        "FALL_CONTACT_AWAY",
        "FALL_HIP_GROUND",
        "FALL_INVALID",
        "FALL_NONE",
        "FALL_TIMEOUT",
    ),
    "model": ("energy_excess", "jump", "jump_points", "rhs", "section_state", "stance_energy", "wcs", "wcu"),
    "noise": ("noisy_count_steps", "noisy_count_steps_serial", "noisy_slopes"),
    "orbits": (
        "OrbitBranch",
        "PeriodicOrbit",
        "continue_orbits",
        "iterate_map",
        "map_jacobian",
        "periodic_orbit",
        "short_period_orbit",
    ),
    "parameter_sweep": (
        "ParameterCrisis",
        "ParameterFlip",
        "ParameterSweep",
        "follow_parameter",
        "model_at",
        "parameter_crisis",
        "parameter_flips",
        "parameter_sweep",
    ),
    "feedback": ("energy_target", "find_gait"),
    "robustness": (
        "fatal_push",
        "gait_sensitivity_norm",
        "local_basin_stability",
        "minimal_fatal_perturbation",
        "outcome_labels",
        "wada_test",
    ),
    "refine": ("AuditSummary", "TileResult", "audit_summary", "refine_tile"),
    "separatrix": ("bisect_separatrix", "saddle_branches"),
    "stride": (
        "count_steps",
        "count_steps_serial",
        "heelstrike",
        "orbit",
        "stride",
    ),
    "sweep": ("CrisisSweep", "crisis_sweep"),
    "variational": ("stride_jacobian",),
    "terrain": (
        "AttractorLifetime",
        "LifetimeMap",
        "TerrainChain",
        "attractor_lifetime",
        "lifetime_map",
        "terrain_chain",
    ),
}
_EXPORTS = {name: module for module, names in _EXPORTS_BY_MODULE.items() for name in names}


def __getattr__(name: str):
    """A submodule or an exported name, imported on first use and kept."""
    if name in _EXPORTS:
        value = getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    elif name in _SUBMODULES:
        value = importlib.import_module(f".{name}", __name__)
    else:
        raise AttributeError(f"module 'walker' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


class _Package(type(importlib)):
    """walker's module type: importing a submodule whose name is also an exported function
    (``walker.attractor``, ``walker.stride``) must not replace the function by the module, as
    Python's import system does when it binds a loaded submodule on its package."""

    def __setattr__(self, name, value):
        if name in _EXPORTS and isinstance(value, type(importlib)) and name not in _SUBMODULES:
            return
        super().__setattr__(name, value)


import sys as _sys  # noqa: E402

_sys.modules[__name__].__class__ = _Package

# The public API: the submodules and every exported name of the table above.
__all__ = ["source_version", *_SUBMODULES, *_EXPORTS]
