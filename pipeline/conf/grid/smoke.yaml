# The paper's rotated window at 32^2, for tests and quick checks: seconds.
frame: rotated
shape: [32, 32]
chunk: [16, 16]
