"""Where the Hydra configs are, and which presets each config group has.

``CONF_DIR`` is ``pipeline/conf`` (shipped inside the package, so that an installed wheel finds it;
the repository's ``conf/`` is a link to it). Nothing here reads the schema: the schema's checks ask
this module which presets exist.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["CONF_DIR", "known_presets", "known_grids", "preset_path"]

CONF_DIR = Path(__file__).resolve().parent.parent / "conf"


def known_presets(group: str) -> list[str]:
    """Names of the presets of config group ``group`` (``conf/<group>/<name>.yaml``), sorted."""
    return sorted(p.stem for p in (CONF_DIR / group).glob("*.yaml"))


def known_grids() -> list[str]:
    """Names of the grid presets (``conf/grid/<name>.yaml``), sorted."""
    return known_presets("grid")


def preset_path(group: str, name: str) -> Path:
    """The file of preset ``name`` of ``group`` (whether or not it exists)."""
    return CONF_DIR / group / f"{name}.yaml"
