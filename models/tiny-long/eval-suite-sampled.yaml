# Every model mode of models/tiny-long's evaluation with seeded sampling (the decoding of MAPF-GPT's and
# the MAPF-World release's benchmark code): the same maps, agents, seeds and horizon as eval-suite.yaml.
suite: tiny-long-eval-sampled
solvers: [mapfw-fast+sample, mapfw-slow2+sample, mapfw-think2+sample, mapfw-fast+sample+shield]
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
