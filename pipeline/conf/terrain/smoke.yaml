# Rough terrain in seconds: few walkers, a coarse chain, a small map (for tests and quick checks).
sigmas: [0.002, 0.003]
walkers: 200
rounds: 4
chain_cells: 32
chain_slopes: 16
map_sigma: 0.003
map_walkers: 8
map_survive: 20
map_n_max: 200
map_shape: [32, 32]
map_chunk: [16, 16]
