environment:
  name: Environment
  on_target: nothing
  max_episode_steps: 128
  observation_type: MAPF
  collision_system: soft
  seed:
    grid_search: [0, 1]
  num_agents:
    grid_search: [2, 3]
  map_name:
    grid_search: ['maze-0[0-1]', open]
algorithms:
  greedy:
    name: greedy
