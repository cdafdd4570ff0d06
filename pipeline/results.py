"""Finding and opening stored results from a configuration (the way users and figures reopen data).

>>> import pipeline.results as results                                    # doctest: +SKIP
>>> ds = results.open("steps", gamma=0.016, overrides=["grid=smoke"])      # doctest: +SKIP

The config is composed with Hydra's compose API exactly as ``python -m pipeline <overrides>``
would, the stage's key is computed from it, and the store with that key is opened. Incomplete
stores (a run still going, or killed) are refused with a message saying how to finish them.
"""

from __future__ import annotations

import contextlib
import shlex

from omegaconf import OmegaConf

__all__ = ["IncompleteStore", "DamagedStore", "compose", "command", "path", "open", "open_path"]

_open_builtin = open


class IncompleteStore(RuntimeError):
    """The store for this config does not exist or is not complete."""


class DamagedStore(IncompleteStore):
    """The store is complete but its data no longer match its checksums, or it has another schema."""


def compose(overrides=(), gamma: float | None = None) -> dict:
    """The resolved, validated config (plain dict) for CLI-style ``overrides`` (and ``gamma``)."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    from .cli import _CONF
    from .config import register, validate

    register()
    ov = list(overrides) + ([f"gamma={float(gamma)!r}"] if gamma is not None else [])
    ctx = (
        contextlib.nullcontext()
        if GlobalHydra.instance().is_initialized()
        else initialize_config_dir(config_dir=_CONF, version_base=None)
    )
    with ctx:
        cfg = hydra_compose(config_name="config", overrides=ov)
    validate(cfg, check_dask=False)
    out = OmegaConf.to_container(cfg, resolve=True)
    out.pop("hydra", None)
    return out


def path(stage: str, gamma: float | None = None, overrides=()) -> str:
    """Path of the store of ``stage`` for this config (whether or not it exists)."""
    from .run import stage_path

    return stage_path(stage, compose(overrides, gamma))


def open_path(store_path: str, *, verify: bool = True):
    """Open a store with ``xarray.open_zarr``, refusing one that is not complete, was written under
    another schema version, or (``verify``: every array re-hashed) whose data no longer match the
    checksums recorded when it was completed (a truncated, garbled or deleted chunk)."""

    import xarray as xr

    from .cache import SCHEMA_VERSION
    from .store import damage, exists, read_attrs

    attrs = read_attrs(store_path)
    if attrs is None or not exists(store_path):
        raise IncompleteStore(
            f"no store at {store_path}: run `python -m pipeline` with the same overrides first"
        )
    if attrs.get("complete") is not True:
        raise IncompleteStore(
            f"store {store_path} is incomplete (a run is going on or was interrupted): rerun the same "
            "`python -m pipeline` command to finish it"
        )
    if attrs.get("schema_version") != SCHEMA_VERSION:
        raise DamagedStore(
            f"store {store_path} has schema version {attrs.get('schema_version')!r}, this code reads "
            f"{SCHEMA_VERSION}: rerun the `python -m pipeline` command that made it to rebuild it"
        )
    why = damage(store_path) if verify else None
    if why is not None:
        raise DamagedStore(
            f"store {store_path} is damaged ({why}): rerun the same `python -m pipeline` command "
            "to recompute it"
        )
    return xr.open_zarr(store_path)


def command(stage: str, gamma: float | None = None, overrides=()) -> str:
    """The ``python -m pipeline`` command that makes (or finishes) the store of ``stage`` for this
    config: the same overrides and gamma, and the task or stage list that runs it, each quoted for a
    POSIX shell where needed (``'stages=[steps]'``)."""
    from .tasks import BASIN_STAGES

    ov = list(overrides) + ([f"gamma={float(gamma)!r}"] if gamma is not None else [])
    keys = {o.lstrip("+~").split("=", 1)[0] for o in ov}
    if stage in BASIN_STAGES and not keys & {"task", "stages"}:
        ov.append(f"stages=[{stage}]")
    elif stage == "sweep" and "task" not in keys:
        ov.append("task=crisis")
    # quoted where a shell would expand: zsh (macOS's default) refuses an unmatched `[steps]` glob
    return " ".join(["python -m pipeline", *(shlex.quote(o) for o in ov)])


def open(stage: str, gamma: float | None = None, overrides=()):  # noqa: A001 - the natural name here
    """Open the complete store of ``stage`` for the config given by ``overrides`` and ``gamma``;
    :class:`IncompleteStore` (or :class:`DamagedStore`) naming the command that makes it."""
    try:
        return open_path(path(stage, gamma, overrides))
    except IncompleteStore as exc:
        raise type(exc)(f"{exc} (`{command(stage, gamma, overrides)}`)") from None
