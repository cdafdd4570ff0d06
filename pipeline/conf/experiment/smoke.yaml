# @package _global_
# The paper preset on tiny grids and a tiny sweep (every figure, seconds to a minute): what the tests run.
defaults:
  - override /grid: smoke
task: paper
experiment:
  name: smoke
  gammas: [0.011]
  grids: []
  grid_override: smoke
attractor:
  n_transient: 200
  n_samples: 200
preimage:
  shape: [32, 32]
  chunk: [16, 16]
linearized:
  n: 50
manifolds:
  n: 20
sweep:
  gamma: [0.0185, 0.0192]
  n_gamma: 4
  n_transient: 100
  n_samples: 50
  n_doublings: 1
  gamma_ref: 0.019
  crisis_bracket: [0.0190, 0.0195]
  crisis_tol: 1e-4
  crisis_steps: 500
  crisis_seeds: 4
  lifetime_offsets: [1e-4, 1e-3]
  n_lifetimes: 10
  lifetime_n_max: 2000
  distance_every: 2
  distance_grid: smoke
figures:
  dpi: 60
contact:
  cells: 16
  levels: 2
  starts: 1
