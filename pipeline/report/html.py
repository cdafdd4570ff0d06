"""The run report: one self-contained HTML page with every figure, its caption and the key numbers.

Figures are embedded (base64 PNG) so the page stands alone, and each links its PNG, its PDF and the
stores it was drawn from by paths relative to the run directory.
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
import json
import math
import os
from collections.abc import Mapping
from pathlib import Path

_CSS = """
body { font-family: sans-serif; margin: 2em auto; max-width: 1100px; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.5em 0 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #f2f2f2; }
figure { margin: 1.5em 0; padding: 0.5em; border: 1px solid #ddd; }
figure img { max-width: 100%; }
figcaption { margin-top: 0.5em; }
.links { font-size: 0.85em; color: #555; }
code { font-size: 0.9em; }
"""


def _rel(path, run_dir: Path) -> str:
    """``path`` relative to the run directory, with forward slashes (a link that moves with the run)."""
    p = Path(path)
    if not p.is_absolute():
        p = run_dir / p
    return Path(os.path.relpath(p, run_dir)).as_posix()


def _fmt(value) -> str:
    """A compact, readable rendering of a summary value."""
    if isinstance(value, bool) or value is None:
        return html.escape(str(value))
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "NaN"
        return f"{value:.6g}"
    if isinstance(value, (list, tuple)):
        return ", ".join(_fmt(v) for v in value)
    if isinstance(value, Mapping):
        return html.escape(json.dumps(value, default=str, sort_keys=True))
    try:  # numpy scalars
        return _fmt(value.item())
    except (AttributeError, ValueError):
        return html.escape(str(value))


def _table_kv(mapping: Mapping) -> str:
    rows = "".join(f"<tr><th>{html.escape(str(k))}</th><td>{_fmt(v)}</td></tr>" for k, v in mapping.items())
    return f"<table>{rows}</table>"


def _table_rows(mapping: Mapping) -> str:
    """A table with one row per key (e.g. per gamma) and one column per field of the inner mappings."""
    cols: list[str] = []
    for inner in mapping.values():
        for k in inner:
            if str(k) not in cols:
                cols.append(str(k))
    head = "<tr><th></th>" + "".join(f"<th>{html.escape(c)}</th>" for c in cols) + "</tr>"
    body = ""
    for key, inner in mapping.items():
        inner = {str(k): v for k, v in inner.items()}
        cells = "".join(f"<td>{_fmt(inner[c]) if c in inner else ''}</td>" for c in cols)
        body += f"<tr><th>{html.escape(str(key))}</th>{cells}</tr>"
    return f"<table>{head}{body}</table>"


def _summary_html(summary: Mapping) -> str:
    """Sections of the summary: nested mappings of mappings become tables, scalars a key/value table."""
    scalars = {k: v for k, v in summary.items() if not isinstance(v, Mapping)}
    parts = [_table_kv(scalars)] if scalars else []
    for key, value in summary.items():
        if not isinstance(value, Mapping):
            continue
        parts.append(f"<h3>{html.escape(str(key))}</h3>")
        if value and all(isinstance(v, Mapping) for v in value.values()):
            parts.append(_table_rows(value))
        else:
            parts.append(_table_kv(value))
    return "\n".join(parts)


def _figure_html(entry: Mapping, run_dir: Path) -> str:
    name = html.escape(str(entry["name"]))
    caption = html.escape(str(entry.get("caption", "")))
    png = Path(entry["png"])
    png_abs = png if png.is_absolute() else run_dir / png
    png_rel = html.escape(_rel(png, run_dir))
    if png_abs.exists():
        b64 = base64.b64encode(png_abs.read_bytes()).decode("ascii")
        img = f'<a href="{png_rel}"><img src="data:image/png;base64,{b64}" alt="{name}"></a>'
    else:
        img = f'<a href="{png_rel}"><img src="{png_rel}" alt="{name}"></a>'
    links = [f'<a href="{png_rel}">PNG</a>']
    if entry.get("pdf"):
        links.append(f'<a href="{html.escape(_rel(entry["pdf"], run_dir))}">PDF</a>')
    stores = [
        f'<a href="{html.escape(_rel(s, run_dir))}"><code>{html.escape(_rel(s, run_dir))}</code></a>'
        for s in entry.get("stores", [])
    ]
    store_html = f"<br>stores: {', '.join(stores)}" if stores else ""
    return (
        f'<figure id="{name}">{img}<figcaption><b>{name}</b>: {caption}'
        f'<div class="links">{" | ".join(links)}{store_html}</div></figcaption></figure>'
    )


def write_report(run_dir, entries, summary, title: str = "walkbasin: basin of attraction of passive walking"):
    """Write ``<run_dir>/report.html`` and return its path.

    **Arguments**: ``run_dir``: the run directory (links are relative to it); ``entries``: list of dicts
    ``{name, caption, png, pdf, stores: [paths]}`` (paths absolute or relative to ``run_dir``);
    ``summary``: key numbers, a mapping whose values are scalars, lists, or mappings (a mapping of
    mappings, e.g. ``{"per_gamma": {0.011: {"area_D": ...}}}``, becomes a table with one row per key).
    """
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    created = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")
    toc = "".join(
        f'<li><a href="#{html.escape(str(e["name"]))}">{html.escape(str(e["name"]))}</a></li>'
        for e in entries
    )
    body = [
        f"<h1>{html.escape(title)}</h1>",
        f"<p>Report written {created}; {len(entries)} figures.</p>",
        "<h2>Key numbers</h2>",
        _summary_html(summary),
        "<h2>Figures</h2>",
        f"<ul>{toc}</ul>",
        *(_figure_html(e, run_dir) for e in entries),
    ]
    page = (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>\n"
        + "\n".join(body)
        + "\n</body></html>\n"
    )
    path = run_dir / "report.html"
    path.write_text(page, encoding="utf-8")
    return path
