suite: mine
solvers: [greedy]
horizon: 64
families:
  - name: small-random
    maps: {generator: random, count: 3, seed: 5, params: {min_side: 9, max_side: 9, min_density: 0.2, max_density: 0.2}}
    agents: [4, 8]
    seeds: {from: 2, to: 4}
  - name: wh
    maps: {generator: warehouse}
    agents: 16
    horizon: 100
    on_target: finish
