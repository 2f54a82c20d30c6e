# The three cells where models/tiny-long's sampled table fell below models/tiny (Fast+sample+shield at
# 8 agents on random, 8 and 16 on the warehouse; both near 1.0), on 8x the episodes: 128 random maps
# (seeds 0..127) and the 33x46 warehouse with instance seeds 0..127; 16 random agents alongside.
suite: tiny-long-ceiling
solvers: [mapfw-fast+sample+shield]
families:
  - name: random
    maps: {generator: random, count: 128, seed: 0}
    agents: [8, 16]
    seeds: [0]
    horizon: 128
  - name: warehouse
    maps: {generator: warehouse}
    agents: [8, 16]
    seeds: {from: 0, to: 127}
    horizon: 128
