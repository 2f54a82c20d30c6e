environment:
  num_agents: 2
  map_name: m*****************************`ËËËtargeN4YAML9ExceptionEcÿÿÿ4 roma
