# Tiny rotated grid for tests and quick checks: seconds.
frame: rotated
u: [-0.04, 0.02]
v: [0.2, 1.0]
shape: [32, 32]
chunk: [16, 16]
