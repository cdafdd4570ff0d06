# Publication resolution of the section window of Fig. 5A (theta1 in [0.1, 1], theta1' in [-1, -0.1]).
frame: section
theta1: [0.1, 1.0]
dtheta1: [-1.0, -0.1]
shape: [2048, 2048]
chunk: [256, 256]
