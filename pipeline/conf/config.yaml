# walkbasin: main configuration. The schema (types, defaults, range checks) is pipeline/config/schema/;
# this file picks the group defaults. Every key is documented in docs/configuration.md.
defaults:
  - walkbasin_schema
  - model: simplest
  - grid: default
  - dask: local
  - terrain: default
  - robustness: default
  - _self_

gamma: 0.011
task: basin

hydra:
  run:
    dir: outputs/hydra/${now:%Y-%m-%d}/${now:%H-%M-%S-%f}
  sweep:
    dir: outputs/hydra/multirun/${now:%Y-%m-%d}/${now:%H-%M-%S-%f}
    subdir: ${hydra.job.num}
  job:
    chdir: false
