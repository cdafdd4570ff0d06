# Magnified box of Fig. 5B (blue box): the cusp of the V-shaped basin with its stripes, rotated frame.
frame: rotated
u: [-0.01, 0.012]
v: [0.32, 0.42]
shape: [1024, 1024]
chunk: [256, 256]
