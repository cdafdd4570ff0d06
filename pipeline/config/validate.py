"""Checking a composed config: its shape, every field, the relations between fields, then the
preflight probes; the first problem is one :class:`~pipeline.config.checks.ConfigError` line."""

from __future__ import annotations

import dataclasses

from .checks import ConfigError, fail
from .keys import schema_tree, unknown_key_message
from .schema import Config

__all__ = ["validate", "check_sections", "to_plain", "schema_fields", "RUN_SECTIONS"]


def to_plain(cfg) -> dict:
    """A composed config (DictConfig, :class:`Config` or dict) as a resolved plain dict without the
    ``hydra`` node; an interpolation that does not resolve is a :class:`ConfigError`."""
    from omegaconf import DictConfig, OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    if isinstance(cfg, dict):
        c = dict(cfg)
    else:
        try:
            node = cfg if isinstance(cfg, DictConfig) else OmegaConf.structured(cfg)
            c = OmegaConf.to_container(node, resolve=True)
        except (OmegaConfBaseException, ValueError, OverflowError) as exc:  # ${...} that does not resolve
            key = getattr(exc, "full_key", None) or "an interpolation"
            first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
            raise ConfigError(f"config error: {key} must resolve to a valid value ({first})") from None
    c.pop("hydra", None)
    return c


def _section_class(f):
    fac = f.default_factory
    return fac if isinstance(fac, type) and dataclasses.is_dataclass(fac) else None


def schema_fields(cls=Config, prefix: str = ""):
    """``(dotted key, dataclass field, section class)`` of every leaf of the schema, in order."""
    for f in dataclasses.fields(cls):
        sub = _section_class(f)
        if sub is not None:
            yield from schema_fields(sub, f"{prefix}{f.name}.")
        else:
            yield f"{prefix}{f.name}", f, cls


def _check_missing(c: dict, schema: dict, prefix: str = "") -> None:
    # "~key" deletes a key even from a struct config: every key of the schema must be there.
    for k, v in schema.items():
        dotted = f"{prefix}{k}"
        if k not in c:
            raise ConfigError(f"config error: {dotted} must be set (it cannot be deleted with ~{dotted})")
        if isinstance(v, dict):
            if not isinstance(c[k], dict):
                fail(dotted, "a config group (a mapping of its keys)", c[k])
            _check_missing(c[k], v, dotted + ".")


def _check_unknown(c: dict, schema: dict, prefix: str = "") -> None:
    # Hydra's "+key=value" adds keys even to a struct config: refuse them here.
    for k, v in c.items():
        dotted = f"{prefix}{k}"
        if k not in schema:
            raise ConfigError(unknown_key_message(dotted))
        if isinstance(v, dict) and isinstance(schema[k], dict):
            _check_unknown(v, schema[k], dotted + ".")


def _get(c: dict, dotted: str):
    for part in dotted.split("."):
        c = c[part]
    return c


# Sections that say what to run, where and how, read by every run: always checked (every store
# depends on the model: its key holds it).
RUN_SECTIONS = ("model", "output", "dask", "figures", "experiment")


def _always(name: str) -> bool:
    """A top-level key (``gamma``, ``task``, ``stages``) or a section of :data:`RUN_SECTIONS`."""
    return name in RUN_SECTIONS or _section_class(_FIELDS[name]) is None


_FIELDS = {f.name: f for f in dataclasses.fields(Config)}


def validate(cfg, *, check_dask: bool = True, preflight: bool = True, sections=None) -> dict:
    """Check every value of a composed config; raise :class:`ConfigError` (one line) on the first bad
    one. Returns the plain config.

    ``sections``: the stage sections the run reads (names such as ``"metrics"``), or a function of
    the plain config returning them (called once the top-level keys and :data:`RUN_SECTIONS` are
    valid; it may raise :class:`ConfigError` itself); the other stage sections are not checked,
    since no store of this run reads them (``grid.shape=[1,1] stages=[steps]`` is not refused by a
    metrics bound). None: every section.

    ``preflight`` then runs :func:`pipeline.config.preflight.preflight`: ``output.root`` must be
    writable (a probe created and removed) and, with ``check_dask``, a dask scheduler must answer at
    ``dask.address`` within a few seconds -- so that nothing is written before a run can work.
    """
    c = to_plain(cfg)
    tree = schema_tree()
    _check_unknown(c, tree)
    _check_missing(c, tree)
    check_sections(c, [n for n in _FIELDS if _always(n)])
    wanted = sections(c) if callable(sections) else sections
    check_sections(c, [n for n in _FIELDS if not _always(n) and (wanted is None or n in wanted)])
    if preflight:
        from .preflight import preflight as run_preflight

        run_preflight(c, check_dask=check_dask)
    return c


def check_sections(c: dict, names) -> None:
    """Check the fields, then the relations, of each top-level key or section in ``names`` of the
    plain config ``c`` (in the schema's order). Raises :class:`ConfigError` on the first bad one."""
    names = set(names)
    section = None
    for dotted, f, cls in schema_fields():
        if dotted.split(".")[0] not in names:
            continue
        if cls is not section:
            _relations(section, c)
            section = cls
        check = f.metadata.get("check")
        if check is not None:
            check(dotted, _get(c, dotted), c)
    _relations(section, c)


def _relations(cls, c: dict) -> None:
    """Run the ``relations(section, cfg)`` check of section class ``cls`` (after its fields)."""
    if cls is None or not hasattr(cls, "relations"):
        return
    name = next(f.name for f in dataclasses.fields(Config) if _section_class(f) is cls)
    cls.relations(c[name], c)
