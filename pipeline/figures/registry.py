"""The list of every figure: the paper's figures in order, then crisis, metrics and extra figures."""

from __future__ import annotations

from . import crisis, domain, linearized, maps, metrics, portrait

_GROUPS = ("fig", "crisis", "metrics", "extra")


def _order(spec):
    group = next((i for i, g in enumerate(_GROUPS) if spec.name.startswith(g)), len(_GROUPS))
    return group, spec.name


FIGURES = sorted(
    [*portrait.SPECS, *domain.SPECS, *linearized.SPECS, *crisis.SPECS, *metrics.SPECS, *maps.SPECS],
    key=_order,
)
