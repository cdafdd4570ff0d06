# Window of Fig. 7 (S^-7(D)): u in [-0.035, 0.015], v in [0.3, 1].
frame: rotated
u: [-0.035, 0.015]
v: [0.3, 1.0]
shape: [2048, 2048]
chunk: [256, 256]
