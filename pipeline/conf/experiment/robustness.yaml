# @package _global_
# Robustness at four slopes in one run (their figure against gamma needs them all): task=robustness.
task: robustness
experiment:
  name: robustness
  gammas: [0.009, 0.011, 0.013, 0.016]
