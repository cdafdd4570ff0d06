# @package _global_
# Rough terrain at the two slopes of the lifetime table (docs/terrain.md): task=terrain for each.
task: terrain
experiment:
  name: terrain
  gammas: [0.011, 0.016]
