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
stage imports it.
"""

from __future__ import annotations

import ast
import hashlib
import importlib.util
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


@cache
def _tree(name: str) -> ast.Module:
    with open(module_path(name), encoding="utf-8") as f:
        return ast.parse(f.read(), filename=module_path(name))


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
    for node in _tree(name).body:
        if isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            if any(isinstance(t, ast.Name) and t.id == "_EXPORTS_BY_MODULE" for t in targets):
                table = ast.literal_eval(node.value)
                return {n: f"{name}.{m}" for m, names in table.items() for n in names}
    return {}


def _resolve(package: str, attr: str, seen: frozenset = frozenset()) -> set[str]:
    """The modules that ``package.attr`` needs: the submodule of that name, or the module that
    defines the name (through re-exports and the lazy table); ``package`` alone when neither shows."""
    sub = f"{package}.{attr}"
    if module_path(sub) is not None and not _lazy_table(package).get(attr):
        return {sub}
    if (package, attr) in seen:
        return {package}
    seen = seen | {(package, attr)}
    lazy = _lazy_table(package).get(attr)
    if lazy is not None:
        return {lazy} | _resolve(lazy, attr, seen) if module_path(lazy) else {package}
    for node in _tree(package).body:
        if isinstance(node, ast.ImportFrom):
            for alias in node.names:
                if (alias.asname or alias.name) == attr:
                    source = _absolute(package, node.module, node.level)
                    if module_path(source) is not None:
                        return {source} | _resolve(source, alias.name, seen)
    return {package}


@cache
def imported_modules(name: str) -> frozenset[str]:
    """The walker and pipeline modules that module ``name`` imports directly (by name, at any depth of
    its code), each name resolved to the module that defines it."""
    tree = _tree(name)
    out: set[str] = set()
    bound: dict[str, str] = {}  # local name -> module of a plain ``import``
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if module_path(alias.name) is None:
                    continue
                out.add(alias.name)
                if alias.asname:
                    bound[alias.asname] = alias.name
                else:
                    top = alias.name.split(".")[0]
                    bound[top] = top
                    out.add(top)
        elif isinstance(node, ast.ImportFrom):
            source = _absolute(name, node.module, node.level)
            if module_path(source) is None:
                continue
            out.add(source)
            for alias in node.names:
                out |= _resolve(source, alias.name)
    # a plain ``import walker`` used as ``walker.count_steps`` or ``walker.metrics.area``
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute):
            chain = []
            inner = node
            while isinstance(inner, ast.Attribute):
                chain.append(inner.attr)
                inner = inner.value
            if isinstance(inner, ast.Name) and inner.id in bound:
                module = bound[inner.id]
                for attr in reversed(chain):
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
    path = module_path(name)
    st = os.stat(path)
    return _digest(path, st.st_mtime_ns, st.st_size)


@cache
def _digest(path: str, mtime_ns: int, size: int) -> str:
    """:func:`code_digest` of the file as it is at that modification time and size."""
    with open(path, encoding="utf-8") as f:
        tree = _strip_docstrings(ast.parse(f.read()))
    return hashlib.sha256(ast.dump(tree).encode()).hexdigest()


@cache
def code_version(*modules: str) -> str:
    """The code version of the modules named (a stage's module, usually alone): sha256 over the name
    and :func:`code_digest` of every module of their import closure, first 16 hex digits."""
    h = hashlib.sha256()
    for m in sorted(set().union(*(closure(m) for m in modules))):
        h.update(f"{m}\0{code_digest(m)}\0".encode())
    return h.hexdigest()[:16]


def clear_caches() -> None:
    """Forget parsed modules and computed versions (after the sources changed in this process)."""
    for f in (_tree, imported_modules, code_version, _digest):
        f.cache_clear()
