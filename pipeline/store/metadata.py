"""Integrity of what a reader decodes besides the values: every array's metadata (dtype, shape,
chunks, fill value, compressor, filters) and attributes (``units``, encodings such as
``scale_factor`` or ``_FillValue``), the consolidated copy of them that xarray reads, the root
attributes later stages consume (an attractor's period and orbit, a grid's frame), and the summary
JSON next to a store.

When a store's metadata is final (a tiled store's template, a whole store before it is published),
:func:`seal` records in its root attrs ``metadata_checksums`` (array name -> sha256 of its canonical
``.zarray`` and ``.zattrs``), ``summary_sha256`` (of the summary file, where there is one) and
``attrs_sha256`` (of every root attr but those of :data:`VOLATILE_ATTRS`: ``checksums`` and
``complete`` change as tiles are completed, and ``checksums`` is verified against the data).
:func:`metadata_damage` says why a store no longer matches what it recorded; a store whose metadata
changed is rebuilt, never written into (its arrays would take the new dtype or encoding).
"""

from __future__ import annotations

import hashlib
import json
import os

from .paths import fs, is_url, summary_path

__all__ = ["VOLATILE_ATTRS", "canonical", "attrs_digest", "seal", "metadata_damage"]

# Root attrs the digest leaves out: those completion writes after sealing (``checksums``, verified
# against the data, and ``complete``), and the informational ones that differ between identical runs
# (when and with which library versions it was made), so that equal stores have equal digests.
VOLATILE_ATTRS = ("checksums", "complete", "attrs_sha256", "created", "package_versions")


def canonical(obj) -> str:
    """Deterministic JSON (sorted keys, no spaces; NaN allowed, as zarr writes it)."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=True)


def _sha(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def attrs_digest(attrs: dict) -> str:
    """sha256 of the root attrs that do not change after sealing."""
    return _sha(canonical({k: v for k, v in attrs.items() if k not in VOLATILE_ATTRS}))


def _read_text(path: str) -> str | None:
    try:
        if is_url(path):
            f, p = fs(path)
            f.invalidate_cache(os.path.dirname(p))  # see pipeline.store.chunks.consolidated
            with f.open(p, "rb") as fh:
                return fh.read().decode()
        with open(path, "rb") as fh:
            return fh.read().decode()
    except (OSError, UnicodeDecodeError, FileNotFoundError):
        return None


def _read_json(path: str):
    text = _read_text(path)
    if text is None:
        return None
    try:
        return json.loads(text)
    except ValueError:
        return None


def _array_names(path: str, root_meta: dict | None) -> list[str]:
    """Arrays of the store: from the consolidated metadata, else from the directory listing."""
    if root_meta is not None:
        return sorted({k.rsplit("/", 1)[0] for k in root_meta if k.endswith("/.zarray")})
    if is_url(path):
        f, p = fs(path)
        names = [os.path.basename(x.rstrip("/")) for x in f.ls(p, detail=False)]
    else:
        names = os.listdir(path) if os.path.isdir(path) else []
    return sorted(n for n in names if not n.startswith(".") and _read_json(os.path.join(path, n, ".zarray")))


def _entry(zarray, zattrs) -> str:
    return _sha(canonical({"zarray": zarray, "zattrs": zattrs or {}}))


def file_metadata_sums(path: str) -> dict:
    """``{array: digest}`` of each array's own ``.zarray`` and ``.zattrs`` files (what zarr writes
    into and the checksum reader uses); an unreadable ``.zarray`` gives ``"unreadable"``."""
    out = {}
    for name in _array_names(path, None):
        zarray = _read_json(os.path.join(path, name, ".zarray"))
        zattrs = _read_json(os.path.join(path, name, ".zattrs"))
        out[name] = "unreadable" if zarray is None else _entry(zarray, zattrs)
    return out


def seal(group, path: str, *, summary: str | None = None) -> dict:
    """Record the metadata digests of the store at ``path`` (zarr ``group`` open for writing) in its
    root attrs, with the sha256 of its ``summary`` file's text when given; returns the attrs added.
    Call once its arrays' metadata and its provenance attrs are final."""
    attrs = dict(group.attrs)
    attrs["metadata_checksums"] = file_metadata_sums(path)
    if summary is not None:
        attrs["summary_sha256"] = _sha(summary)
    attrs["attrs_sha256"] = attrs_digest(attrs)
    added = {k: attrs[k] for k in ("metadata_checksums", "summary_sha256", "attrs_sha256") if k in attrs}
    group.attrs.update(added)
    return added


def metadata_damage(path: str) -> str | None:
    """Why the store's metadata, root attrs or summary no longer match what :func:`seal` recorded
    (None: they match). Checks the arrays' own files and the consolidated ``.zmetadata`` alike."""
    root = _read_json(os.path.join(path, ".zattrs"))
    if not isinstance(root, dict):
        return "root attrs unreadable"
    recorded = root.get("metadata_checksums")
    if not isinstance(recorded, dict):
        return "no metadata checksums recorded"
    if root.get("attrs_sha256") != attrs_digest(root):
        return "root attrs changed"
    files = file_metadata_sums(path)
    if sorted(files) != sorted(recorded):
        return f"arrays {sorted(set(files) ^ set(recorded))} missing or unexpected"
    for name, digest in files.items():
        if digest != recorded[name]:
            return f"array {name!r}: metadata changed"
    consolidated = _read_json(os.path.join(path, ".zmetadata"))
    meta = consolidated.get("metadata") if isinstance(consolidated, dict) else None
    if not isinstance(meta, dict):
        return "consolidated metadata unreadable"
    if sorted(_array_names(path, meta)) != sorted(recorded):
        return "consolidated metadata lists other arrays"
    for name in recorded:
        if _entry(meta.get(f"{name}/.zarray"), meta.get(f"{name}/.zattrs")) != recorded[name]:
            return f"array {name!r}: consolidated metadata changed"
    c_root = meta.get(".zattrs")
    if not isinstance(c_root, dict) or attrs_digest(c_root) != root["attrs_sha256"]:
        return "consolidated root attrs changed"
    if "summary_sha256" in root:
        text = _read_text(summary_path(path))
        if text is None or _sha(text) != root["summary_sha256"]:
            return "summary file changed or missing"
    return None
