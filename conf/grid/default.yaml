# Rotated figure window (u = theta1 + theta1', v = theta1 - theta1'), about a minute on 2 cores.
frame: rotated
u: [-0.04, 0.02]
v: [0.2, 1.0]
shape: [512, 512]
chunk: [128, 128]
