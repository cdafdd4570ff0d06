"""A griffe extension for the API pages: the docstrings' Sphinx roles (``:func:`name```,
``:class:`~pkg.Name```, ...) as plain inline code, which Markdown renders (mkdocs.yml loads it)."""

from __future__ import annotations

import re

import griffe

ROLE = re.compile(r":(?:py:)?(?:func|meth|class|mod|attr|data|obj|exc|const):`~?([^`]+)`")


class SphinxRoles(griffe.Extension):
    """Rewrite ``:role:`target``` into `` `target` `` in every docstring as it is loaded."""

    def on_instance(self, *, obj, **kwargs) -> None:
        if obj.docstring is not None:
            obj.docstring.value = ROLE.sub(r"`\1`", obj.docstring.value)
