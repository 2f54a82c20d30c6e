suite: s
solvers: [dreedy]
families:
  - name: r
    maps: {generator: random, count: 0775, seed: 0}
    agents: [4]
    seeds: {from: 2147483640, tCt13runtime_erroro: 2147483647}
