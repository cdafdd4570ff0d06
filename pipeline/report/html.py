"""The run report: one self-contained HTML page with every figure, its caption and its numbers, and the
key numbers per slope, all from ``report.json``.

Figures are embedded (base64 PNG) so the page stands alone, and each links its files and the stores
it was drawn from by paths relative to the run directory.
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
import json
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


def _cell(record) -> str:
    """A number's text, with what it is good to and its store as a tooltip."""
    if not isinstance(record, Mapping):
        return html.escape(str(record))
    grid = json.dumps(record.get("grid", {}), default=str)
    store = os.path.basename(str(record.get("store", "")))
    tip = f"{record.get('label', '')}. {record.get('note', '')} store: {store}, grid {grid}"
    return f'<span title="{html.escape(tip)}">{html.escape(str(record.get("text", "")))}</span>'


def _per_gamma_table(rows: Mapping) -> str:
    """One row per slope, one column per number, each cell a number's text."""
    cols: list[str] = []
    for row in rows.values():
        cols += [k for k in row if k not in cols]
    head = "<tr><th>gamma</th>" + "".join(f"<th>{html.escape(c)}</th>" for c in cols) + "</tr>"
    body = "".join(
        f"<tr><th>{html.escape(str(g))}</th>"
        + "".join(f"<td>{_cell(row.get(c, ''))}</td>" for c in cols)
        + "</tr>"
        for g, row in rows.items()
    )
    return f"<table>{head}{body}</table>"


def _numbers_list(numbers: Mapping) -> str:
    """A figure's numbers: label, text, and the store and grid it was read from."""
    items = "".join(
        f"<li>{html.escape(r.get('label', k))}: <b>{html.escape(str(r.get('text', '')))}</b> "
        f"<span class='links'>({html.escape(os.path.basename(str(r.get('store', ''))))}, "
        f"{html.escape(json.dumps(r.get('grid', {}), default=str))})</span></li>"
        for k, r in numbers.items()
    )
    return f"<ul class='numbers'>{items}</ul>" if items else ""


def _figure_html(entry: Mapping, run_dir: Path) -> str:
    name = html.escape(str(entry["name"]))
    caption = html.escape(str(entry.get("caption", "")))
    files = [Path(f) for f in entry.get("files", [])]
    png = next((f for f in files if f.suffix == ".png"), None)
    img = ""
    if png is not None:
        png_abs = png if png.is_absolute() else run_dir / png
        rel = html.escape(_rel(png, run_dir))
        if png_abs.exists():
            b64 = base64.b64encode(png_abs.read_bytes()).decode("ascii")
            img = f'<a href="{rel}"><img src="data:image/png;base64,{b64}" alt="{name}"></a>'
    links = [f'<a href="{html.escape(_rel(f, run_dir))}">{f.suffix[1:].upper()}</a>' for f in files]
    stores = [
        f'<a href="{html.escape(_rel(s, run_dir))}"><code>{html.escape(os.path.basename(str(s)))}</code></a>'
        for s in entry.get("stores", [])
    ]
    store_html = f"<br>stores: {', '.join(stores)}" if stores else ""
    return (
        f'<figure id="{name}">{img}<figcaption><b>{name}</b>: {caption}'
        f"{_numbers_list(entry.get('numbers', {}))}"
        f'<div class="links">{" | ".join(links)}{store_html}</div></figcaption></figure>'
    )


def write_report(run_dir, report: Mapping, title: str = "walkbasin: basin of attraction of passive walking"):
    """Write ``<run_dir>/report.html`` from ``report`` (the content of ``report.json``: every figure
    with its caption and numbers, the per-slope and crisis numbers) and return its path. Every number
    it shows is a record of ``report.json``: value, text, store and grid."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    created = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")
    entries = list(report.get("figures", []))
    toc = "".join(
        f'<li><a href="#{html.escape(str(e["name"]))}">{html.escape(str(e["name"]))}</a></li>'
        for e in entries
    )
    intro = f"Report written {created}; {len(entries)} figures; "
    intro += "every number is in report.json, with the store it was read from and that store's grid."
    model = report.get("model") or {}
    if model:
        intro += f" Model: {model.get('label', model.get('name'))}."
    if model.get("name", "simplest") != "simplest":
        title = f"{title} ({model.get('label', model['name'])})"
    body = [f"<h1>{html.escape(title)}</h1>", f"<p>{html.escape(intro)}</p>"]
    if report.get("per gamma"):
        body += ["<h2>Key numbers per slope</h2>", _per_gamma_table(report["per gamma"])]
    if report.get("crisis"):
        rows = "".join(
            f"<tr><th>{html.escape(k)}</th><td>{_cell(r)}</td></tr>" for k, r in report["crisis"].items()
        )
        body += ["<h2>Boundary crisis</h2>", f"<table>{rows}</table>"]
    if report.get("stores"):
        rows = "".join(
            f"<tr><th><code>{html.escape(name)}</code></th><td>{html.escape(str(r.get('stage')))}</td>"
            f"<td>{html.escape(str(r.get('status')))}</td><td>{r.get('seconds')} s</td></tr>"
            for name, r in report["stores"].items()
        )
        head = "<tr><th>store</th><th>stage</th><th>status</th><th>time</th></tr>"
        body += ["<h2>Stores (how obtained in this run)</h2>", f"<table>{head}{rows}</table>"]
    if report.get("not drawn"):
        items = "".join(f"<li>{html.escape(str(x))}</li>" for x in report["not drawn"])
        body += ["<h2>Not drawn</h2>", f"<ul>{items}</ul>"]
    body += ["<h2>Figures</h2>", f"<ul>{toc}</ul>", *(_figure_html(e, run_dir) for e in entries)]
    page = (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>\n"
        + "\n".join(body)
        + "\n</body></html>\n"
    )
    path = run_dir / "report.html"
    path.write_text(page, encoding="utf-8")
    return path
