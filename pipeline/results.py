"""Finding and opening stored results from a configuration (the way users and figures reopen data).

>>> import pipeline.results as results                                    # doctest: +SKIP
>>> ds = results.open("steps", gamma=0.016, overrides=["grid=smoke"])      # doctest: +SKIP
>>> ds = results.open("steps", overrides=["grid=smoke"], model="controlled")  # doctest: +SKIP

``model`` selects the walker model as ``model=...`` on the command line would: None (the default,
the paper's ``simplest`` or what ``overrides`` select), a model's name, or a
``walker.models.Model`` (its parameters too).

The config is composed with Hydra's compose API exactly as ``python -m pipeline <overrides>``
would, the stage's key is computed from it, and the store with that key is opened. Incomplete
stores (a run still going, or killed) are refused with a message saying how to finish them.
"""

from __future__ import annotations

import shlex

from .config import BASIN_STAGES, compose_plain, model_overrides
from .engine import stage_code, stage_key, stage_path
from .store import DamagedStore, IncompleteStore, open_checked

__all__ = ["IncompleteStore", "DamagedStore", "compose", "command", "path", "open", "open_path"]


def compose(overrides=(), gamma: float | None = None) -> dict:
    """The resolved, validated config (plain dict) for CLI-style ``overrides`` (and ``gamma``)."""
    return compose_plain(overrides, gamma)


def _known(stage: str) -> str:
    """``stage`` if it is a stage's name, else ValueError naming the stages (and the closest one)."""
    from .config import suggestion
    from .stages import STAGES

    if stage not in STAGES:
        raise ValueError(f"unknown stage {stage!r}{suggestion(stage, STAGES)}; stages: {', '.join(STAGES)}")
    return stage


def _with_model(overrides, model) -> list[str]:
    return [*model_overrides(model), *overrides]


def path(stage: str, gamma: float | None = None, overrides=(), *, model=None) -> str:
    """Path of the store of ``stage`` for this config (whether or not it exists)."""
    return stage_path(_known(stage), compose(_with_model(overrides, model), gamma))


def open_path(store_path: str, *, verify: bool = True):
    """Open the store at ``store_path`` with ``xarray.open_zarr``, refusing one that is not complete,
    was written under another schema version, or (``verify``) whose data, metadata or attrs no
    longer match what it recorded when it was completed (:func:`pipeline.store.open_checked`; no
    key to check it against: :func:`open` has one)."""
    return open_checked(store_path, verify=verify)


def command(stage: str, gamma: float | None = None, overrides=(), *, model=None) -> str:
    """The ``python -m pipeline`` command that makes (or finishes) the store of ``stage`` for this
    config: the same overrides and gamma, and the task or stage list that runs it, each quoted for a
    POSIX shell where needed (``'stages=[steps]'``)."""
    ov = _with_model(overrides, model) + ([f"gamma={float(gamma)!r}"] if gamma is not None else [])
    keys = {o.lstrip("+~").split("=", 1)[0] for o in ov}
    if stage in BASIN_STAGES and not keys & {"task", "stages"}:
        ov.append(f"stages=[{stage}]")
    elif stage == "sweep" and "task" not in keys:
        ov.append("task=crisis")
    elif stage in ("terrain", "terrain_map") and "task" not in keys:
        ov.append("task=terrain")
    # quoted where a shell would expand: zsh (macOS's default) refuses an unmatched `[steps]` glob
    return " ".join(["python -m pipeline", *(shlex.quote(o) for o in ov)])


def open(stage: str, gamma: float | None = None, overrides=(), *, model=None):  # noqa: A001
    """Open the complete store of ``stage`` for the config given by ``overrides``, ``gamma`` and
    ``model``; :class:`IncompleteStore` (or :class:`DamagedStore`) naming the command that makes it."""
    _known(stage)
    cfg = compose(_with_model(overrides, model), gamma)
    try:
        # the runner's own check: this config's key and this code's version, complete, digests
        return open_checked(stage_path(stage, cfg), stage_key(stage, cfg), stage_code(stage))
    except IncompleteStore as exc:
        raise type(exc)(f"{exc} (`{command(stage, gamma, overrides, model=model)}`)") from None
