# The paper's rotated window (walker.paper.ROTATED_WINDOW, the schema's default) at 512^2: the main job.
frame: rotated
shape: [512, 512]
chunk: [128, 128]
