# @package _global_
# The metrics table over the paper's slopes on the current grid (default 512^2; e.g. grid=paper
# grid.refine=8 for 2048^2): `python -m pipeline +experiment=metrics` -> metrics_table.csv/.md.
task: metrics-table
experiment:
  name: metrics
  gammas: [0.011, 0.016, 0.0178, 0.019]
