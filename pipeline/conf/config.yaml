# walkbasin: main configuration. The schema (types, defaults, range checks) is pipeline/config/schema.py;
# this file picks the group defaults. Every key is documented in docs/configuration.md.
defaults:
  - walkbasin_schema
  - grid: default
  - dask: local
  - terrain: default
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
  help:
    app_name: walkbasin
    header: |
      walkbasin: the basin of attraction of passive dynamic walking (Obayashi et al.), stage by stage.

      python -m pipeline [key=value ...] [--multirun]   (docs/configuration.md documents every key)
      task=basin (default: every data stage for gamma) | crisis | figures | paper | metrics-table | terrain
    footer: |
      Examples: python -m pipeline grid=smoke
                python -m pipeline gamma=0.016,0.0178,0.019 --multirun
                python -m pipeline +experiment=paper
      --cfg job prints the composed config without running; --hydra-help shows Hydra's own options.
