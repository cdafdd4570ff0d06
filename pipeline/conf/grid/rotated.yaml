# Publication resolution of the rotated window of Figs. 5B, 6, 8, 13 (walker.paper.ROTATED_WINDOW).
frame: rotated
shape: [2048, 2048]
chunk: [256, 256]
