"""The schema's key names: listing them, and one line for a key, group or value that is not one
("did you mean ...", by :mod:`difflib`)."""

from __future__ import annotations

from functools import cache

from .checks import suggestion

__all__ = ["known_keys", "schema_tree", "unknown_key_message", "group_message"]


@cache
def schema_tree() -> dict:
    """The schema's defaults as a nested plain dict (shared: read it, never change it)."""
    from omegaconf import OmegaConf

    from .schema import Config

    return OmegaConf.to_container(OmegaConf.structured(Config))


def known_keys(prefix: str = "") -> list[str]:
    """The schema's keys under the dotted ``prefix`` ("" = top level), sorted."""
    node = schema_tree()
    for part in [p for p in prefix.split(".") if p]:
        node = node.get(part) if isinstance(node, dict) else None
    return sorted(node) if isinstance(node, dict) else []


def unknown_key_message(dotted: str) -> str:
    """One line for an unknown key: the key, the closest known one, and the keys allowed next to it."""
    parent, _, leaf = dotted.rpartition(".")
    if not parent and leaf in GROUPS_NEEDING_PLUS:
        return group_message(leaf, "NAME")
    allowed = known_keys(parent)
    where = f"under {parent!r}" if parent else "at the top level"
    hint = suggestion(leaf, allowed)
    return f"config error: unknown key {dotted!r}{hint}; keys allowed {where}: {', '.join(allowed)}"


# Groups of conf/ with no default: Hydra selects them only as +group=name.
GROUPS_NEEDING_PLUS = ("experiment",)


def group_message(group: str, name: str) -> str:
    """One line for ``group=name`` where ``group`` is a config group with no default (Hydra takes
    only ``+group=name`` there): the form to write and the presets there are."""
    from .presets import known_presets

    presets = known_presets(group)
    fix = f"+{group}={name}"
    if name not in presets and name != "NAME":
        fix = f"+{group}=NAME; {name!r} is not one of its presets{suggestion(name, presets)}"
    return (
        f"config error: {group} is a config group with no default: select a preset with a plus, {fix} "
        f"({group} presets: {' | '.join(presets)})"
    )
