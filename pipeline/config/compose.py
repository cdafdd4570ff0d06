"""Composing a config with Hydra's compose API exactly as the CLI does, and one line for what
composition refuses (Hydra and OmegaConf errors turned into :class:`ConfigError`)."""

from __future__ import annotations

import contextlib
import os
import re

from .checks import ConfigError, suggestion
from .keys import GROUPS_NEEDING_PLUS, group_message, unknown_key_message
from .presets import CONF_DIR, known_presets
from .validate import to_plain, validate

__all__ = ["register", "compose", "compose_plain", "shape_error"]

_REGISTERED = False


def register() -> None:
    """Register :class:`~pipeline.config.schema.Config` with Hydra's ConfigStore as
    ``walkbasin_schema`` (idempotent)."""
    global _REGISTERED
    if _REGISTERED:
        return
    from hydra.core.config_store import ConfigStore

    from .schema import Config

    ConfigStore.instance().store(name="walkbasin_schema", node=Config)
    _REGISTERED = True


def shape_error(exc: BaseException) -> str:
    """One line for a Hydra/OmegaConf composition error: the key and what is allowed."""
    texts = [str(exc)] + [str(e) for e in (exc.__cause__, exc.__context__) if e is not None]
    text = "\n".join(texts)
    key = None
    for pat in (
        r"full_key: ([\w.\[\]]+)",
        r"Could not override '([^']+)'",
        r"Key '([\w.]+)' is not in struct",
    ):
        m = re.search(pat, text)
        if m:
            key = m.group(1)
            break
    m = re.search(r"Value '([^']*)' (?:of type '\w+' )?could not be converted to (\w+)", text)
    if m:
        return f"config error: {key} must be of type {m.group(2)} (got {m.group(1)!r})"
    m = re.search(r"Could not find '([^']+)'", text)
    if m:
        group, _, name = m.group(1).partition("/")
        avail = known_presets(group) if os.path.isdir(CONF_DIR / group) else []
        return (
            f"config error: {m.group(1)} is not a known preset{suggestion(name, avail)}; "
            f"{group} must be one of {' | '.join(avail)}"
        )
    m = re.search(r"Error merging override ([\w.]+)=", text)
    if m:
        cause = next((t for t in texts[1:] if t.strip()), "wrong type").strip().splitlines()[0]
        return f"config error: {m.group(1)} must match the schema's type ({cause})"
    m = re.search(r"Could not override '(\w+)'\. No match in the defaults list", text)
    if m and m.group(1) in GROUPS_NEEDING_PLUS:  # group=NAME for +group=NAME
        name = re.search(rf"use \+{m.group(1)}=(\S+)", text)
        return group_message(m.group(1), name.group(1) if name else "NAME")
    if key and ("not in struct" in text or "Could not override" in text or "Could not append" in text):
        return unknown_key_message(key)
    first = text.strip().splitlines()[0] if text.strip() else type(exc).__name__
    if _PARSE_ERROR.search(text):
        first += (
            "; quote a value with spaces or special characters for Hydra, and the whole override "
            "for the shell: 'key=\"a value\"' or 'grid.u=[-0.04,0.02]'"
        )
    if key:
        return f"config error: {key} is not valid ({first})"
    return f"config error: {first}"


# Hydra's override grammar (ANTLR) reports unparsable overrides with these words.
_PARSE_ERROR = re.compile(
    r"Error parsing override|no viable alternative|mismatched input|extraneous input|token recognition|"
    r"missing '|LexerNoViableAlt"
)


def _compose_raw(overrides):
    """Hydra's compose of ``overrides`` over conf/config.yaml (a DictConfig), composition errors as
    :class:`ConfigError`."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    register()
    ctx = (
        contextlib.nullcontext()
        if GlobalHydra.instance().is_initialized()
        else initialize_config_dir(config_dir=str(CONF_DIR), version_base=None)
    )
    try:
        with ctx:
            return hydra_compose(config_name="config", overrides=list(overrides))
    except ConfigError:
        raise
    except (HydraException, OmegaConfBaseException) as exc:
        inner = exc.__cause__ or exc.__context__
        raise ConfigError(str(inner) if isinstance(inner, ConfigError) else shape_error(exc)) from None
    except Exception as exc:  # unwrapped conversion errors (OverflowError), as in the CLI
        raise ConfigError(shape_error(exc)) from None


def compose(overrides=(), *, check_dask: bool = False, preflight: bool = True, sections=None):
    """Compose ``overrides`` as the CLI would and validate the result (``sections``: those checked,
    as :func:`~pipeline.config.validate`'s); returns the DictConfig. Any mistake raises
    :class:`ConfigError` with the one line the CLI prints. Touches no storage (the ``output.root``
    probe removes what it creates)."""
    from hydra.core.global_hydra import GlobalHydra

    GlobalHydra.instance().clear()
    try:
        cfg = _compose_raw(overrides)
        validate(cfg, check_dask=check_dask, preflight=preflight, sections=sections)
    finally:
        GlobalHydra.instance().clear()
    return cfg


def compose_plain(overrides=(), gamma: float | None = None, *, sections=None) -> dict:
    """The resolved, validated plain config for CLI-style ``overrides`` (and ``gamma``); ``sections``
    as :func:`~pipeline.config.validate`'s (the CLI passes :func:`pipeline.tasks.read_sections`)."""
    from .grids import apply_grid_choice

    ov = list(overrides) + ([f"gamma={float(gamma)!r}"] if gamma is not None else [])
    return apply_grid_choice(to_plain(compose(ov, check_dask=False, sections=sections)), ov)
