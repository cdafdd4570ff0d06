"""``report.json``: every number the figures and the report show, with the store it came from and
that store's grid (the one source ``report.html`` and the tests read)."""

from __future__ import annotations

import datetime as _dt
import json
from pathlib import Path

__all__ = ["write_json", "read_json"]


def write_json(run_dir, report: dict) -> Path:
    """Write ``<run_dir>/report.json`` (``report``: ``model`` (name, params, label), ``figures``,
    ``per gamma``, ``crisis``, ``not drawn``, each number a record with ``value``, ``text``,
    ``units``, ``store`` and ``grid``); returns its path."""
    path = Path(run_dir) / "report.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    out = {"created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"), **report}
    path.write_text(json.dumps(out, indent=1, sort_keys=False, default=str), encoding="utf-8")
    return path


def read_json(run_dir) -> dict:
    """The ``report.json`` of a run directory."""
    return json.loads((Path(run_dir) / "report.json").read_text(encoding="utf-8"))
