# In-process threaded scheduler; num_workers 0 = one thread per core plus one (overlaps tile writes).
address: ""
num_workers: 0
