# Publication resolution of the rotated window of Figs. 5B, 6, 8 (paper axes u in [-0.04, 0.02], v in [0.2, 1]).
frame: rotated
u: [-0.04, 0.02]
v: [0.2, 1.0]
shape: [2048, 2048]
chunk: [256, 256]
