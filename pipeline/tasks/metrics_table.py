"""task=metrics-table: the metrics store for every slope, then one table (CSV and Markdown) of them."""

from __future__ import annotations

import csv
import logging
import math
import os

from ..config import with_overrides
from ..engine import Runner
from ..store import open_dataset
from .basin import gammas

__all__ = ["TABLE_COLUMNS", "table_rows", "write_table", "metrics_jobs", "metrics_table"]

log = logging.getLogger("pipeline")

TABLE_COLUMNS = (
    "gamma",
    "grid",
    "area_D",
    "area_D_err",
    "area_B",
    "area_B_err",
    "alpha",
    "alpha_stderr",
    "alpha_grid_err",
    "alpha_all",
    "dimension",
    "S_b",
    "S_bb",
    "fractal",
    "computed_fraction",
    "audit_wrong_fraction_upper",
)


def table_rows(datasets: dict) -> list[dict]:
    """One row (:data:`TABLE_COLUMNS`) per metrics store; ``datasets``: gamma -> dataset."""
    rows = []
    for gamma in sorted(datasets):
        ds = datasets[gamma]
        shape = "x".join(str(n) for n in ds.attrs.get("grid_shape", []))
        row = {"gamma": float(gamma), "grid": f"{ds.attrs.get('frame', '')} {shape}".strip()}
        for col in TABLE_COLUMNS[2:]:
            row[col] = ds[col].values.item() if col in ds else math.nan
        rows.append(row)
    return rows


def _fmt(v) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return "-" if math.isnan(v) else f"{v:.4g}"
    return str(v)


def write_table(rows: list[dict], outdir) -> tuple[str, str]:
    """``metrics_table.csv`` and ``metrics_table.md`` in ``outdir``; returns both paths."""
    os.makedirs(outdir, exist_ok=True)
    csv_path, md_path = os.path.join(outdir, "metrics_table.csv"), os.path.join(outdir, "metrics_table.md")
    with open(csv_path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=TABLE_COLUMNS)
        w.writeheader()
        w.writerows(rows)
    lines = ["| " + " | ".join(TABLE_COLUMNS) + " |", "|" + "---|" * len(TABLE_COLUMNS)]
    lines += ["| " + " | ".join(_fmt(r[c]) for c in TABLE_COLUMNS) + " |" for r in rows]
    with open(md_path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return csv_path, md_path


def metrics_jobs(cfg: dict) -> list[tuple[str, dict]]:
    """``(stage, config)`` of the stores of task=metrics-table: the metrics store of each slope."""
    return [("metrics", with_overrides(cfg, g)) for g in gammas(cfg)]


def metrics_table(runner: Runner, cfg: dict, run_dir: str) -> tuple[str, str]:
    """Metrics for every gamma (computing what is missing), then the table in ``run_dir``."""
    data = {float(c["gamma"]): open_dataset(runner.ensure(s, c).path) for s, c in metrics_jobs(cfg)}
    paths = write_table(table_rows(data), run_dir)
    log.info("metrics table: %s, %s", *paths)
    return paths
