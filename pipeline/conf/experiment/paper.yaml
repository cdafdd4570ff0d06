# @package _global_
# Everything the paper's figures need: all data stages for every gamma of the figures in both frames;
# the crisis sweep; then the figures, which also compute the zoom grids they need, and the report.
defaults:
  - override /grid: paper
task: paper
experiment:
  name: paper
  gammas: [0.011, 0.016, 0.0178, 0.019, 0.0187, 0.01903]
  grids: [section]
# T^-1(D) (Fig. 9) at the resolution of the basin figures beside it
preimage:
  shape: [2048, 2048]
  chunk: [256, 256]
