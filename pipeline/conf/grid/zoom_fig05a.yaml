# Magnified box of Fig. 5A (blue box): the cusp of B (theta1 ~ 0.17-0.2) in the section frame.
frame: section
theta1: [0.16, 0.24]
dtheta1: [-0.24, -0.16]
shape: [1024, 1024]
chunk: [256, 256]
