suite: inverted
solvers: [greedy]
horizon: 64
families:
  - name: r
    maps: {generator: random, count: 2, seed: 1, params: {min_side: 30, max_side: 20}}
    agents: [4]
    seeds: {from: 0, to: 1}
