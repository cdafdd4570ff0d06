# Robustness in seconds: a coarse fan of directions, few phases and samples (for tests and quick checks).
n_max: 50
resolution: 1e-3
n_directions: 16
phases: [0.1, 0.5, 0.9]
gsn_steps: 20
lbs_samples: 200
wada_q: 2
max_points: 4
