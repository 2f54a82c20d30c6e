families:
  - name: mazes
    maps: [{file: maps.yaml, pick: 2}, {file: maps.yaml, names: open}]
    agents: [2]
    seeds: [0, 1]
  - name: optional
    optional: true
    maps: {folder: "${maps_dir}"}
    agents: [4]
