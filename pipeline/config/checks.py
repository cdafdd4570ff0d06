"""Field checks of the schema: each one validates a value and says in words what it allows.

A check is called as ``check(key, value, cfg)`` (``cfg``: the whole plain config, for bounds that
depend on other keys) and raises :class:`ConfigError` with one line naming the key, what is allowed
and what was given. Its ``text`` is also the "allowed" column of the generated configuration table
(``docs/configuration.md``), so that the error and the documentation say the same.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from .roots import ROOT_REFUSED, is_fs_root

__all__ = [
    "ConfigError",
    "fail",
    "Check",
    "Integer",
    "Number",
    "Flag",
    "Choice",
    "Window",
    "Pair",
    "Text",
    "ListOf",
    "number",
    "suggestion",
    "Address",
    "Root",
]


class ConfigError(ValueError):
    """A configuration value outside its allowed range; the message is one line for the user."""


def fail(key: str, allowed: str, got: Any) -> None:
    """Raise the one-line :class:`ConfigError` for ``key``."""
    text = repr(got)
    if len(text) > 200:
        text = text[:200] + "..."
    raise ConfigError(f"config error: {key} must be {allowed} (got {text})")


def suggestion(value, options) -> str:
    """``"; did you mean 'x'?"`` for the closest of ``options`` to ``value`` (difflib), or ``""``."""
    if not isinstance(value, str):
        return ""
    close = difflib.get_close_matches(value, [str(o) for o in options], n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


def _bound(b, cfg):
    return b(cfg) if callable(b) else b


class Check:
    """Base of the field checks: ``text`` (what is allowed) and ``__call__(key, value, cfg)``."""

    text: str = "any value"

    def __call__(self, key: str, value, cfg: dict) -> None:  # pragma: no cover - interface
        raise NotImplementedError


def number(key: str, value, allowed: str = "a finite number") -> float:
    """``value`` as a finite float (bools refused), else :func:`fail`."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        fail(key, allowed, value)
    try:
        v = float(value)
    except OverflowError:  # an int beyond float range
        fail(key, allowed, value)
    if not math.isfinite(v):
        fail(key, allowed, value)
    return v


@dataclass(frozen=True)
class Integer(Check):
    """An integer (not a bool) in ``[lo, hi]``; ``hi`` None = unbounded; either bound may be a
    function of the config (then ``text`` says what it is)."""

    lo: int | Callable = 0
    hi: int | Callable | None = None
    bounds: str = ""

    @property
    def text(self) -> str:
        if self.bounds:
            return f"an integer in {self.bounds}"
        return f"an integer >= {self.lo}" if self.hi is None else f"an integer in [{self.lo}, {self.hi}]"

    def __call__(self, key, value, cfg):
        lo, hi = _bound(self.lo, cfg), _bound(self.hi, cfg)
        allowed = self.text
        if self.bounds:  # say what the symbolic bounds are in this config
            allowed += f" = [{lo}, {hi}]" if hi is not None else f" (>= {lo})"
        if (
            isinstance(value, bool)
            or not isinstance(value, int)
            or value < lo
            or (hi is not None and value > hi)
        ):
            fail(key, allowed, value)


@dataclass(frozen=True)
class Number(Check):
    """A finite number in the interval given by ``lo``/``hi`` (None = unbounded), each end open or
    closed."""

    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    what: str = "a finite number"

    @property
    def text(self) -> str:
        if self.lo is None and self.hi is None:
            return self.what
        a = "(" if self.lo_open or self.lo is None else "["
        b = ")" if self.hi_open or self.hi is None else "]"
        lo = "-inf" if self.lo is None else f"{self.lo:g}"
        hi = "inf" if self.hi is None else f"{self.hi:g}"
        return f"{self.what} in {a}{lo}, {hi}{b}"

    def __call__(self, key, value, cfg):
        v = number(key, value, self.text)
        if self.lo is not None and (v < self.lo or (self.lo_open and v == self.lo)):
            fail(key, self.text, value)
        if self.hi is not None and (v > self.hi or (self.hi_open and v == self.hi)):
            fail(key, self.text, value)


@dataclass(frozen=True)
class Flag(Check):
    """``true`` or ``false``."""

    text: str = "true | false"

    def __call__(self, key, value, cfg):
        if not isinstance(value, bool):
            fail(key, self.text, value)


@dataclass(frozen=True)
class Choice(Check):
    """One of ``options`` (a tuple, or a function of nothing returning one: known presets)."""

    options: tuple | Callable = ()
    prefix: str = ""

    def _options(self) -> tuple:
        return tuple(self.options() if callable(self.options) else self.options)

    @property
    def text(self) -> str:
        return self.prefix + " | ".join(str(o) for o in self._options() if o != "")

    def __call__(self, key, value, cfg):
        opts = self._options()
        if value not in opts:
            fail(key, self.text + suggestion(value, opts), value)


@dataclass(frozen=True)
class Window(Check):
    """``[low, high]``: two finite numbers with low < high and a finite width; ``lo_min`` /
    ``hi_max`` bound the ends (exclusive)."""

    lo_min: float | None = None
    hi_max: float | None = None
    note: str = ""

    @property
    def text(self) -> str:
        ends = "low < high"
        if self.lo_min is not None:
            ends = f"{self.lo_min:g} < {ends}"
        if self.hi_max is not None:
            ends = f"{ends} < {self.hi_max:g}"
        return f"[low, high] with finite {ends}" + (f" ({self.note})" if self.note else "")

    def __call__(self, key, value, cfg):
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            fail(key, self.text, value)
        lo, hi = number(key, value[0], self.text), number(key, value[1], self.text)
        if not lo < hi or not math.isfinite(hi - lo):
            fail(key, self.text, list(value))
        if (self.lo_min is not None and lo <= self.lo_min) or (self.hi_max is not None and hi >= self.hi_max):
            fail(key, self.text, list(value))


@dataclass(frozen=True)
class Pair(Check):
    """``[rows, cols]`` of positive integers."""

    text: str = "[rows, cols] of positive integers"

    def __call__(self, key, value, cfg):
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            fail(key, self.text, value)
        for x in value:
            if isinstance(x, bool) or not isinstance(x, int) or x < 1:
                fail(key, self.text, list(value))


@dataclass(frozen=True)
class Text(Check):
    """A string (``nonempty``: with a non-blank character)."""

    nonempty: bool = False

    @property
    def text(self) -> str:
        return "a non-empty string" if self.nonempty else "a string"

    def __call__(self, key, value, cfg):
        if not isinstance(value, str) or (self.nonempty and not value.strip()):
            fail(key, self.text, value)


@dataclass(frozen=True)
class ListOf(Check):
    """A list whose every element passes ``item``; ``unique``: no element twice (each names a store,
    a coordinate or a file of its own: a repeat would compute it twice or index it twice)."""

    item: Check = Check()
    empty: str = ""
    unique: bool = True

    @property
    def text(self) -> str:
        notes = [n for n in (self.empty, "no repeats" if self.unique else "") if n]
        return f"a list of {self.item.text}" + (f" ({', '.join(notes)})" if notes else "")

    def __call__(self, key, value, cfg):
        if not isinstance(value, (list, tuple)):
            fail(key, self.text, value)
        for v in value:
            try:
                self.item(key, v, cfg)
            except ConfigError:
                fail(key, self.text, v)
        if self.unique:
            seen = []
            for v in value:
                if v in seen:  # == : 0.002 and 2e-3 are one slope spread
                    fail(key, f"{self.text}; {v!r} is given twice", list(value))
                seen.append(v)


@dataclass(frozen=True)
class Address(Check):
    """Empty, or ``tcp://host:port`` / ``tls://host:port`` with a port in 1..65535 (the form only;
    whether a scheduler answers there is :mod:`pipeline.config.preflight`'s to find out)."""

    text: str = "empty (local threads) or tcp://host:port of a running dask scheduler"

    def __call__(self, key, value, cfg):
        if not isinstance(value, str):
            fail(key, self.text, value)
        if not value:
            return
        from urllib.parse import urlparse

        try:
            parsed = urlparse(value)
            port = parsed.port  # raises ValueError for a port out of range or not a number
        except ValueError:
            fail(key, self.text + " (port 1..65535)", value)
        if parsed.scheme not in ("tcp", "tls") or not parsed.hostname or not port:
            fail(key, self.text, value)


# Room for store/<stage>/gamma=...-<hash8>.zarr.tmp-<pid>-<rand>/<var>/.zarray below a root.
MAX_ROOT_BYTES = 3000
MAX_NAME_BYTES = 200


@dataclass(frozen=True)
class Root(Check):
    """A directory path or an fsspec URL: non-empty, no NUL, at most :data:`MAX_ROOT_BYTES` bytes and
    names of at most :data:`MAX_NAME_BYTES` (whether it can be written is the preflight's)."""

    text: str = (
        "a writable directory path (created if needed; not the file-system root) or an fsspec URL (s3://...)"
    )

    def __call__(self, key, value, cfg):
        if not isinstance(value, str) or not value.strip() or "\0" in value:
            fail(key, "a non-empty directory path", value)
        if is_fs_root(value):
            fail(key, ROOT_REFUSED, value)
        raw = value.encode(errors="replace")
        if len(raw) > MAX_ROOT_BYTES or any(len(p) > MAX_NAME_BYTES for p in raw.split(b"/")):
            fail(
                key,
                f"a directory path of at most {MAX_ROOT_BYTES} bytes, each name at most {MAX_NAME_BYTES}",
                value,
            )
