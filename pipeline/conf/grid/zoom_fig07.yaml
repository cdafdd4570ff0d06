# Magnified box of Fig. 7 (red box, S^-7(D)): the cusp of the V with its stripes, rotated frame.
frame: rotated
u: [-0.01, 0.012]
v: [0.32, 0.46]
shape: [1024, 1024]
chunk: [256, 256]
