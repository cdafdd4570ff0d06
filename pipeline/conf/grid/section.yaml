# Publication resolution of the section window of Fig. 5A (walker.paper.SECTION_WINDOW).
frame: section
shape: [2048, 2048]
chunk: [256, 256]
