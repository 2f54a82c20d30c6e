# The evaluation of models/tiny: the first 16 maps of the `random` and `mazes` suites
# (seeds 0..15, 17x17..21x21), 8/16/32 agents, instance seed 0, horizon 128.
suite: tiny-eval
solvers: [mapfw-fast, mapfw-slow2, mapfw-think2, pibt]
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
