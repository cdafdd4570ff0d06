"""Writing a benchmark's table into ``docs/benchmarks.md``: its own section, with date, machine and
the command that reproduces it (the docs page keeps the other sections as they are)."""

from __future__ import annotations

import datetime as _dt
import os
import platform
import shlex
import sys

__all__ = ["machine", "markdown_table", "write_section"]

PAGE = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "docs", "benchmarks.md")


def machine() -> str:
    """The CPU model, its core count and the Python and numba versions, in one line."""
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            model = next(line.split(":", 1)[1].strip() for line in fh if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    try:
        import numba

        nb = f", numba {numba.__version__}"
    except ImportError:
        nb = ""
    return f"{model}, {os.cpu_count()} cores, Python {platform.python_version()}{nb}"


def write_section(name: str, title: str | None, body: str, page: str = PAGE) -> str:
    """Replace (or append) the section ``name`` of ``page`` with ``title`` (a ``##`` heading; None:
    none, for a table inside a page's own text), the run's date, machine and command (this
    process's ``sys.argv``), and ``body`` (Markdown). Every benchmark writes through this. Returns
    the page's path."""
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    command = " ".join(["python", *map(shlex.quote, sys.argv)])
    stamp = _dt.datetime.now().strftime("%Y-%m-%d %H:%M")
    heading = "" if title is None else f"## {title}\n\n"
    section = f"{begin}\n{heading}*{stamp}, {machine()}.* Command: `{command}`\n\n{body.rstrip()}\n{end}"
    page = os.fspath(page)
    text = open(page).read() if os.path.exists(page) else "# Benchmarks\n"
    if begin in text and end in text:
        head, _, rest = text.partition(begin)
        text = head + section + rest.partition(end)[2]
    else:
        text = text.rstrip() + "\n\n" + section + "\n"
    with open(page, "w") as fh:
        fh.write(text)
    return page


def markdown_table(header, rows) -> str:
    """A Markdown table of ``header`` (column names) and ``rows`` (sequences of cells, any type)."""
    lines = ["| " + " | ".join(map(str, header)) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c).replace("|", "\\|") for c in row) + " |" for row in rows]
    return "\n".join(lines)
