suite: s
solvers: [greedy]
families:
  - name: r
    maps: {generator: random, count: 1, seed: 1}
    agents: [4]
    seeds: {from: 2147483640, to: 2147483647}
