# An existing dask.distributed cluster: override the address, e.g. dask.address=tcp://10.0.0.5:8786.
# output.root must be storage every worker can write (a shared file system).
address: tcp://127.0.0.1:8786
num_workers: 0
