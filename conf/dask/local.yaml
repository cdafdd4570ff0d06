# In-process threaded scheduler; num_workers 0 = one thread per core.
address: ""
num_workers: 0
