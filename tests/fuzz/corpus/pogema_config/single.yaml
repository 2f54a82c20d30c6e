environment:
  num_agents: 2
  map_name: maze-00
  on_target: finish
  max_episode_steps: 64
