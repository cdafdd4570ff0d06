"""The code version of a stage: a hash of every walker and pipeline module its module imports.

A store is reused only when the code that computed it is the code that would compute it now, so the
code version follows the import graph instead of a hand-kept list: starting from the stage's module,
every ``import`` and ``from ... import`` of a ``walker`` or ``pipeline`` module (at any depth, inside
functions too) is followed, transitively. Names are resolved to the module that defines them:
``from walker import count_steps`` reaches ``walker.stride`` through walker's table of lazily loaded
names (``walker._EXPORTS_BY_MODULE``) or a package's re-exports (``from .stride import ...``); a
plain ``import walker`` followed by ``walker.count_steps`` is resolved through that attribute. A
package's ``__init__`` is itself a module of the graph (what it imports enters too), but a module's
parent packages are not (``pipeline/stages/__init__`` imports every stage; one stage's key must not
depend on the others).

Each module enters by its name and the ``ast.dump`` of its syntax tree without docstrings: an edit of a
comment, a docstring or the layout recomputes nothing; an edit of code recomputes every store whose
stage imports it. What is read from each file is kept between processes in a memo keyed by the
sha256 of the file's bytes (``$XDG_CACHE_HOME/walkbasin``, else ``~/.cache/walkbasin``), so a
cached run parses only the files that changed.
"""

from __future__ import annotations

import ast
import hashlib
import importlib.util
import json
import os
from functools import cache

__all__ = [
    "ROOT_PACKAGES",
    "module_name",
    "module_path",
    "imported_modules",
    "closure",
    "code_digest",
    "code_version",
    "clear_caches",
]

ROOT_PACKAGES = ("walker", "pipeline")


@cache
def _root_dir(package: str) -> str:
    """The directory of a top-level package, found without importing it."""
    spec = importlib.util.find_spec(package)
    return os.path.dirname(spec.origin)


def module_path(name: str) -> str | None:
    """The source file of module ``name`` of a root package (``.../__init__.py`` for a package),
    or None when it is not one of theirs or does not exist."""
    parts = name.split(".")
    if parts[0] not in ROOT_PACKAGES:
        return None
    base = os.path.join(_root_dir(parts[0]), *parts[1:])
    for path in (base + ".py", os.path.join(base, "__init__.py")):
        if os.path.isfile(path):
            return path
    return None


def module_name(path: str) -> str:
    """The dotted module name of a source file of a root package: ``.../walker/stride.py`` is
    ``walker.stride`` (the packages are the directories holding an ``__init__.py``)."""
    path = os.path.abspath(path)
    parts = [os.path.splitext(os.path.basename(path))[0]]
    top = os.path.dirname(path)
    while os.path.isfile(os.path.join(top, "__init__.py")):
        parts.insert(0, os.path.basename(top))
        top = os.path.dirname(top)
    if parts[-1] == "__init__":
        parts.pop()
    if parts[0] not in ROOT_PACKAGES or len(parts) < 1:
        raise ValueError(f"{path} is not a module of {' or '.join(ROOT_PACKAGES)}")
    return ".".join(parts)


def _source_facts(text: str) -> dict:
    """What the code version needs of one source text, found from its syntax tree: its imports (with
    the level of a relative one), the attribute chains on names a plain ``import`` of a walker or
    pipeline module binds, its top-level re-exports, its table of lazily loaded names, and the
    digest of its code without docstrings. Plain JSON: it is kept in the memo."""
    tree = ast.parse(text)
    imports, bound = [], set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [[a.name, a.asname] for a in node.names]
            imports.append({"module": None, "level": 0, "names": names})
            for a in node.names:
                if a.name.split(".")[0] in ROOT_PACKAGES:
                    bound.add(a.asname or a.name.split(".")[0])
        elif isinstance(node, ast.ImportFrom):
            names = [[a.name, a.asname] for a in node.names]
            imports.append({"module": node.module, "level": node.level, "names": names})
    attrs = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute):
            chain, inner = [], node
            while isinstance(inner, ast.Attribute):
                chain.append(inner.attr)
                inner = inner.value
            if isinstance(inner, ast.Name) and inner.id in bound:
                attrs.add((inner.id, *reversed(chain)))
    reexports, lazy = {}, {}
    for node in tree.body:
        if isinstance(node, ast.ImportFrom):
            for a in node.names:
                reexports.setdefault(a.asname or a.name, [node.module, node.level, a.name])
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            if any(isinstance(t, ast.Name) and t.id == "_EXPORTS_BY_MODULE" for t in targets):
                table = ast.literal_eval(node.value)
                lazy = {n: m for m, names in table.items() for n in names}
    digest = hashlib.sha256(ast.dump(_strip_docstrings(tree)).encode()).hexdigest()
    return {
        "imports": imports,
        "attrs": sorted(attrs),
        "reexports": reexports,
        "lazy": lazy,
        "digest": digest,
    }


# Facts of source texts by the sha256 of their bytes, kept between processes (parsing every module
# of a stage's closure is most of a cached run's time otherwise). Keyed by the whole text, a memo
# entry can never describe another version of a file; an unreadable or unwritable memo is skipped.
_MEMO_VERSION = 1
_MEMO: dict | None = None
_MEMO_ADDED = False


def _memo_path() -> str:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "walkbasin", f"code-facts-{_MEMO_VERSION}.json")


def _memo() -> dict:
    global _MEMO
    if _MEMO is None:
        try:
            with open(_memo_path(), encoding="utf-8") as f:
                _MEMO = json.load(f)
        except (OSError, ValueError):
            _MEMO = {}
    return _MEMO


def _save_memo() -> None:
    global _MEMO_ADDED
    if not _MEMO_ADDED:
        return
    _MEMO_ADDED = False
    path = _memo_path()
    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        tmp = f"{path}.{os.getpid()}"
        with open(tmp, "w", encoding="utf-8") as f:
            json.dump(_memo(), f)
        os.replace(tmp, path)
    except OSError:
        pass


def _facts(name: str) -> dict:
    """:func:`_source_facts` of module ``name`` as its file is now (through the memo)."""
    path = module_path(name)
    st = os.stat(path)
    return _facts_at(path, st.st_mtime_ns, st.st_size)


@cache
def _facts_at(path: str, mtime_ns: int, size: int) -> dict:
    """:func:`_facts` of the file as it is at that modification time and size."""
    global _MEMO_ADDED
    with open(path, "rb") as f:
        raw = f.read()
    key = hashlib.sha256(raw).hexdigest()
    memo = _memo()
    if key not in memo:
        memo[key] = _source_facts(raw.decode("utf-8"))
        _MEMO_ADDED = True
    return memo[key]


def _is_package(name: str) -> bool:
    return module_path(name).endswith("__init__.py")


def _absolute(name: str, module: str | None, level: int) -> str:
    """The absolute name of ``from <level dots><module> import ...`` written in module ``name``."""
    if level == 0:
        return module or ""
    package = name if _is_package(name) else name.rpartition(".")[0]
    for _ in range(level - 1):
        package = package.rpartition(".")[0]
    return f"{package}.{module}" if module else package


def _lazy_table(name: str) -> dict[str, str]:
    """A package's table of lazily loaded names (``_EXPORTS_BY_MODULE = {module: (names...)}``)."""
    return {n: f"{name}.{m}" for n, m in _facts(name)["lazy"].items()}


def _resolve(package: str, attr: str, seen: frozenset = frozenset()) -> set[str]:
    """The modules that ``package.attr`` needs: the submodule of that name, or the module that
    defines the name (through re-exports and the lazy table); ``package`` alone when neither shows."""
    sub = f"{package}.{attr}"
    lazy = _lazy_table(package).get(attr)
    if module_path(sub) is not None and lazy is None:
        return {sub}
    if (package, attr) in seen:
        return {package}
    seen = seen | {(package, attr)}
    if lazy is not None:
        return {lazy} | _resolve(lazy, attr, seen) if module_path(lazy) else {package}
    again = _facts(package)["reexports"].get(attr)
    if again is not None:
        source = _absolute(package, again[0], again[1])
        if module_path(source) is not None:
            return {source} | _resolve(source, again[2], seen)
    return {package}


@cache
def imported_modules(name: str) -> frozenset[str]:
    """The walker and pipeline modules that module ``name`` imports directly (by name, at any depth of
    its code), each name resolved to the module that defines it."""
    facts = _facts(name)
    out: set[str] = set()
    bound: dict[str, str] = {}  # local name -> module of a plain ``import``
    for imp in facts["imports"]:
        if imp["module"] is None and imp["level"] == 0:  # import a.b [as c]
            for mod, asname in imp["names"]:
                if module_path(mod) is None:
                    continue
                out.add(mod)
                if asname:
                    bound[asname] = mod
                else:
                    top = mod.split(".")[0]
                    bound[top] = top
                    out.add(top)
        else:
            source = _absolute(name, imp["module"], imp["level"])
            if module_path(source) is None:
                continue
            out.add(source)
            for attr, _asname in imp["names"]:
                out |= _resolve(source, attr)
    # a plain ``import walker`` used as ``walker.count_steps`` or ``walker.metrics.area``
    for root, *chain in facts["attrs"]:
        if root not in bound:
            continue
        module = bound[root]
        for attr in chain:
            targets = _resolve(module, attr)
            out |= targets
            nxt = f"{module}.{attr}"
            if nxt not in targets or not _is_package(nxt):
                break
            module = nxt
    out.discard(name)
    return frozenset(m for m in out if module_path(m) is not None)


def closure(name: str) -> list[str]:
    """``name`` and every walker or pipeline module it imports, transitively, sorted."""
    seen, todo = set(), [name]
    while todo:
        m = todo.pop()
        if m not in seen:
            seen.add(m)
            todo.extend(imported_modules(m) - seen)
    return sorted(seen)


def _strip_docstrings(tree: ast.AST) -> ast.AST:
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                if isinstance(body[0].value.value, str):
                    node.body = body[1:] or [ast.Pass()]
    return tree


def code_digest(name: str) -> str:
    """sha256 (hex) of module ``name``'s code: its syntax tree without docstrings (comments and layout
    never enter a syntax tree)."""
    return _facts(name)["digest"]


@cache
def code_version(*modules: str) -> str:
    """The code version of the modules named (a stage's module, usually alone): sha256 over the name
    and :func:`code_digest` of every module of their import closure, first 16 hex digits."""
    h = hashlib.sha256()
    for m in sorted(set().union(*(closure(m) for m in modules))):
        h.update(f"{m}\0{code_digest(m)}\0".encode())
    _save_memo()
    return h.hexdigest()[:16]


def clear_caches() -> None:
    """Forget parsed modules and computed versions (after the sources changed in this process)."""
    for f in (_facts_at, imported_modules, code_version):
        f.cache_clear()
