"""A small stand-in for POGEMA's environment (pogema is not installable here), written for the
toolbox tests from POGEMA's documented behaviour: the map padded by `obs_radius` obstacle cells,
observation_type "MAPF" dicts (local views plus global_obstacles, global_xy, global_target_xy in
the padded frame), on_target "nothing", and either the "soft" or the "priority" collision system."""
import numpy as np

MOVES = [(0, 0), (-1, 0), (1, 0), (0, -1), (0, 1)]


class StandInEnv:
    def __init__(self, obstacles, starts, goals, max_episode_steps=64, obs_radius=5, collision_system="soft"):
        r = obs_radius
        self.r = r
        self.obstacles = np.pad(np.asarray(obstacles, dtype=np.float32), r, constant_values=1.0)
        self.starts = [(int(a) + r, int(b) + r) for a, b in starts]
        self.goals = [(int(a) + r, int(b) + r) for a, b in goals]
        self.max_episode_steps = max_episode_steps
        self.collision_system = collision_system

    def reset(self, seed=None):
        self.positions = list(self.starts)
        self.t = 0
        return self._obs(), [{} for _ in self.positions]

    def _obs(self):
        r, out = self.r, []
        occupied = np.zeros_like(self.obstacles)
        for p in self.positions:
            occupied[p] = 1.0
        for p, g in zip(self.positions, self.goals):
            window = (slice(p[0] - r, p[0] + r + 1), slice(p[1] - r, p[1] + r + 1))
            out.append({"obstacles": self.obstacles[window], "agents": occupied[window], "xy": (p[0] - r, p[1] - r),
                        "target_xy": (g[0] - r, g[1] - r), "global_obstacles": self.obstacles, "global_xy": p,
                        "global_target_xy": g})
        return out

    def _target(self, i, action):
        (x, y), (dx, dy) = self.positions[i], MOVES[action]
        return (x + dx, y + dy)

    def _soft(self, actions):
        """Swaps cancelled; then a move into an obstacle, a contested cell or a cell whose agent stays is
        reverted to a wait, cascading, until no cell is claimed twice (the lowest index keeps a free cell)."""
        n = len(self.positions)
        actions = list(actions)
        targets = [self._target(i, a) for i, a in enumerate(actions)]
        where = {p: i for i, p in enumerate(self.positions)}
        for i in range(n):
            j = where.get(targets[i])
            if j is not None and j != i and targets[j] == self.positions[i]:
                actions[i] = 0
        targets = [self._target(i, a) for i, a in enumerate(actions)]
        changed = True
        while changed:
            changed = False
            claims = {}
            for i, c in enumerate(targets):
                claims.setdefault(c, []).append(i)
            for i in range(n):
                c = targets[i]
                if c == self.positions[i]:
                    continue
                blocked = self.obstacles[c] != 0
                contested = len(claims[c]) > 1 and min(claims[c]) != i
                stays = c in where and targets[where[c]] == c
                if blocked or contested or stays:
                    targets[i] = self.positions[i]
                    changed = True
        return targets

    def _priority(self, actions):
        """Agents move one after the other, in index order, into a free unoccupied cell."""
        positions = list(self.positions)
        for i, a in enumerate(actions):
            c = self._target(i, a)
            if self.obstacles[c] == 0 and c not in positions:
                positions[i] = c
        return positions

    def step(self, actions):
        assert len(actions) == len(self.positions)
        self.positions = self._soft(actions) if self.collision_system == "soft" else self._priority(actions)
        self.t += 1
        on_goal = [p == g for p, g in zip(self.positions, self.goals)]
        terminated = [all(on_goal)] * len(on_goal)
        truncated = [self.t >= self.max_episode_steps] * len(on_goal)
        return self._obs(), [float(x) for x in on_goal], terminated, truncated, [{} for _ in on_goal]


def run_episode(env, algo):
    """pogema-toolbox's run_episode: reset_states, reset, act/step until all terminated or truncated."""
    algo.reset_states()
    obs, _ = env.reset()
    steps = 0
    while True:
        obs, rew, terminated, truncated, infos = env.step(algo.act(obs))
        steps += 1
        if all(terminated) or all(truncated):
            return {"CSR": float(all(terminated)), "steps": steps}


class StandInRegistry:
    """The part of pogema-toolbox's ToolboxRegistry that algorithms meet."""

    def __init__(self):
        self.algorithms = {}

    def register_algorithm(self, name, make_func, config_make_func=None, preprocessing_make_func=None):
        self.algorithms[name] = (make_func, config_make_func)

    def create_algorithm(self, name, **kwargs):
        make, config = self.algorithms[name]
        return make(config(**kwargs)) if config else make()
