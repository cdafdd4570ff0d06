"""Figures of the paper and beyond, drawn from stored results only (matplotlib, Agg; never computes).

``FIGURES`` lists :class:`FigureSpec` objects: ``name`` (file stem), ``caption``, ``needs`` (a tuple of
:class:`Need` ``(stage, gamma, grid)``), ``numbers`` (key -> :class:`Number`) and
``draw(data, shown) -> Figure`` where ``data`` maps each Need to an opened ``xarray.Dataset`` and
``shown`` each number's key to its :class:`Shown`. ``save(fig, outdir, name)`` writes PNG and PDF.

Modules: :mod:`.base` the spec types and saving, :mod:`.style` the labels, colours and marker
sizes, :mod:`.stores` reading the stores, :mod:`.categorical` the categorical maps (D, B, S^-n(D),
step classes, fall causes), :mod:`.panels` the panel and inset helpers; then one module per group
of figures, listed in :mod:`.registry`.

Variables read, per store (beyond docs/data.md where it is silent):

- ``steps`` (grids "section", "rotated", "fig07", "zoom_fig05a", "zoom_fig05b", "zoom_fig07"): 1-D
  coords ``x``, ``y`` (cell centres, frame of attrs ``frame``), ``steps``, ``in_basin``, ``fall``;
  attrs ``frame``, ``n_max``, ``gamma``, ``fall_codes`` (JSON ``{"code": "meaning"}``). A zoom store's
  extent is the box drawn on the main panel; its own cells fill the magnified panel.
- ``manifolds``: dim ``s`` with ``theta1``, ``dtheta1`` (analytic W^cs cap T(H)), ``u``, ``v``
  (optional, else computed as theta1 +- dtheta1); Fig. 3: dims ``("branch", "p")`` with coord
  ``branch`` in {"ws+", "ws-", "wu+", "wu-"} and ``branch_theta1``, ``branch_dtheta1`` (each branch
  stored from the saddle outwards, NaN-padded); optional other stance orbits, dims ``("orbit", "p")``:
  ``orbit_theta1``, ``orbit_dtheta1``; attrs ``gamma``.
- ``attractor``: dim ``sample`` with ``theta1``, ``dtheta1``.
- ``preimage`` (grid "preimage"): ``x`` = theta1-, ``y`` = theta1'-, ``in_preimage``.
- ``linearized``: one dim (``c2`` or ``sample``) with ``C1``, ``C2``, ``delta``, ``phi``, ``K``,
  ``theta1_start``, ``dtheta1_start``, ``d``, ``ratio``, ``theta1_h``, ``dtheta1_h``; attrs ``gamma``.
- ``contact`` (per gamma): scalars (0-d variables or attrs) ``contact_theta1``, ``contact_dtheta1`` (the
  attractor point closest to the complement of B), ``boundary_theta1``, ``boundary_dtheta1`` (the
  nearest point outside B), ``min_distance``; optional dim ``sample`` with ``theta1``, ``dtheta1``,
  ``distance``.
- ``sweep`` (gamma=None, grid=None): see :mod:`pipeline.figures.crisis`.
- ``metrics`` (per gamma, grid "rotated", gammas ``metrics.METRICS_GAMMAS``): see
  :mod:`pipeline.figures.metrics`.
"""

from .base import FigureSpec, Need, Number, Shown, label_model, model_label, read, save, show
from .registry import FIGURES
from .terrain import terrain_specs

__all__ = [
    "FIGURES",
    "terrain_specs",
    "FigureSpec",
    "Need",
    "Number",
    "Shown",
    "label_model",
    "model_label",
    "read",
    "save",
    "show",
]
