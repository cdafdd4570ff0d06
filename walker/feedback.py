"""The push-off feedback's target: the stance energy E* of the period-1 gait without feedback.

The controlled walker's feedback (``walker.models.controlled``) pushes off with
``P_n = max(0, P + kappa (E* - E_n))``; ``E*`` is the stance energy just before heelstrike on the
period-1 gait of the same ``(gamma, k, P)`` without feedback, so that gait is kept (there
``E_n = E*`` and ``P_n = P``) and only what happens off it changes. This module finds that gait in the
kernel floor (the analyses' :func:`walker.periodic_orbit` sits above the drivers that need ``E*``):
a multistart over the model's search box (strides from a grid of starts, the walking end point with
the smallest ``|S(z) - z|``), then Newton on ``S(z) - z`` with a central-difference Jacobian.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from .capture import NO_CAPTURE
from .integrate import DEFAULT_SETTINGS, FALL_NONE
from .models.base import GAIT_BOX
from .models.equations import stance_energy
from .stride_kernels import count_serial, heelstrike_many, stride_points

__all__ = ["GAIT_BOX", "find_gait", "energy_target"]

_GRID = 24
_TRANSIENT = 300
_NEWTON_TOL = 1e-13
_FD = 1e-7


def _strides(z, gamma, mp, cfg):
    nz, _, fell = stride_points(z, gamma, mp, cfg)
    return nz, fell


def _newton(z, gamma, mp, cfg):
    for _ in range(40):
        fz, fell = _strides(z, gamma, mp, cfg)
        if fell[0] != FALL_NONE:
            return None
        F = fz[0] - z
        if np.max(np.abs(F)) <= _NEWTON_TOL:
            return z
        pts = np.array([z + [_FD, 0], z - [_FD, 0], z + [0, _FD], z - [0, _FD]])
        img, f = _strides(pts, gamma, mp, cfg)
        if np.any(f != FALL_NONE):
            return None
        jac = np.column_stack([(img[0] - img[1]) / (2 * _FD), (img[2] - img[3]) / (2 * _FD)])
        try:
            dz = np.linalg.solve(jac - np.eye(2), -F)
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(dz)):
            return None
        if np.max(np.abs(dz)) <= 1e-15 and np.max(np.abs(F)) <= 1e-11:
            return z
        z = z + dz
    return None


def _stable(z, gamma, mp, cfg):
    """Whether the fixed point ``z`` is stable (central-difference multipliers inside the unit
    circle)."""
    pts = np.array([z + [_FD, 0], z - [_FD, 0], z + [0, _FD], z - [0, _FD]])
    img, f = _strides(pts, gamma, mp, cfg)
    if np.any(f != FALL_NONE):
        return False
    jac = np.column_stack([(img[0] - img[1]) / (2 * _FD), (img[2] - img[3]) / (2 * _FD)])
    return bool(np.all(np.abs(np.linalg.eigvals(jac)) < 1.0))


def find_gait(gamma, mp, cfg=None, box=GAIT_BOX):
    """A period-1 gait of the model with kernel parameters ``mp`` at slope ``gamma``: the point
    ``(theta1, theta1')`` of T(H) (rad, rad per sqrt(l/g)), or None when the multistart finds none.

    The starts of a 24 x 24 grid over ``box`` take 300 strides; the walking end points and the grid
    points themselves, ordered by ``|S(z) - z|``, seed Newton (the best 24); the first stable fixed
    point found is returned, else the first unstable one."""
    cfg = DEFAULT_SETTINGS.args() if cfg is None else cfg
    th, dth = np.meshgrid(np.linspace(*box[0], _GRID), np.linspace(*box[1], _GRID))
    grid = np.stack([th.ravel(), dth.ravel()], axis=-1)
    th, dth = np.ascontiguousarray(grid[:, 0]), np.ascontiguousarray(grid[:, 1])
    o = (np.empty(th.size, np.int16), np.empty(th.size), np.empty(th.size), np.empty(th.size, np.int8))
    count_serial(
        th, dth, np.zeros(0, np.uint64), gamma, 0.0, np.uint64(0), _TRANSIENT, mp, cfg, NO_CAPTURE, *o
    )
    ends = np.stack([o[1], o[2]], axis=-1)[o[0] == _TRANSIENT]
    # Seeds: the ends of long walks (a stable gait attracts them) and the grid's own points (a gait
    # whose basin the grid misses, or a walk of another period beside it), each by |S(z) - z|.
    seeds = np.concatenate([ends, grid])
    img, fell = _strides(seeds, gamma, mp, cfg)
    res = np.where(fell == FALL_NONE, np.max(np.abs(img - seeds), axis=1), np.inf)
    found = []
    for i in np.argsort(res, kind="stable")[:24]:
        if not math.isfinite(res[i]):
            break
        z = _newton(seeds[i].copy(), gamma, mp, cfg)
        if z is not None and z[0] > 0.0:
            if _stable(z, gamma, mp, cfg):
                return z
            found.append(z)
    return found[0] if found else None


@functools.lru_cache(maxsize=256)
def _energy_target(gamma, mp0, cfg, box):
    z = find_gait(gamma, mp0, cfg, box)
    if z is None:
        return None
    out = np.empty((1, 4))
    ot, of = np.empty(1), np.empty(1, np.int8)
    heelstrike_many(z[:1].copy(), z[1:].copy(), gamma, mp0, cfg, out, ot, of)
    return float(stance_energy(out[0, 0], out[0, 1], gamma))


def energy_target(model, gamma, settings=None):
    """``E*`` (units m g l): the stance energy just before heelstrike on the period-1 gait of
    ``model`` without its feedback at slope ``gamma``. ValueError (one line) when no such gait is
    found: the feedback has nothing to hold."""
    cfg = (DEFAULT_SETTINGS if settings is None else settings).args()
    base = model.without_feedback()
    e = _energy_target(float(gamma), base.kernel_params(), cfg, model.gait_box)
    if e is None:
        raise ValueError(
            f"{model.label()}: push_off_gain > 0 needs the period-1 gait of {base.label()} at "
            f"gamma={gamma:g}, and there is none (no start of a 24x24 grid over "
            f"{model.describe_box()} converges to one)"
        )
    return e
