# The evaluation of models/tiny-long: the first 16 maps of the `random` and `mazes` suites
# (seeds 0..15, 17x17..21x21) and the 33x46 warehouse with instance seeds 0..15,
# 8/16/32 agents, horizon 128; the same random and mazes cells as models/tiny/eval-suite.yaml.
suite: tiny-long-eval
solvers: [mapfw-fast, mapfw-fast+sample, mapfw-slow2, mapfw-think2, mapfw-fast+shield, pibt]
families:
  - name: random
    maps: {generator: random, count: 16, seed: 0}
    agents: [8, 16, 32]
    seeds: [0]
    horizon: 128
  - name: mazes
    maps: {generator: mazes, count: 16, seed: 0}
    agents: [8, 16, 32]
    seeds: [0]
    horizon: 128
  - name: warehouse
    maps: {generator: warehouse}
    agents: [8, 16, 32]
    seeds: {from: 0, to: 15}
    horizon: 128
