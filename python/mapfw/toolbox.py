"""mapfw's solvers as pogema-toolbox algorithms (docs/python.md, "pogema-toolbox").

pogema-toolbox's evaluator creates an algorithm from a config (``AlgoBase``, a pydantic model
with ``name``, ``num_process``, ``device``, ``parallel_backend``, ``run_episode``, ``seed``,
``preprocessing``), calls ``reset_states()`` before each episode and then ``act(observations)``
every step, where ``observations`` is POGEMA's list of per-agent dicts. With
``observation_type="MAPF"`` each dict holds ``global_obstacles`` (the whole grid, POGEMA's
obstacle padding included), ``global_xy`` and ``global_target_xy`` (that agent's cell and goal in
the same frame) beside the local views; these three are all the algorithms here read, as
MAPF-GPT's own LaCAM and MAPF-GPT inference classes do.

Each algorithm keeps a mapfw ``Env`` that mirrors the episode: its first ``act`` builds the map
from ``global_obstacles`` and the instance from the positions and goals, later calls step the
mirror with the actions returned last time. POGEMA's soft collisions are mapfw's, so the mirror
stays where POGEMA is; should the observed positions or goals ever differ (another collision
system, "finish" mode hiding agents, new goals), the mirror restarts from the observed state and
``resyncs`` counts it. The actions come from the same solver an evaluation runs (``mapfw.Policy``
over the solver registry, or ``mapfw.Model`` for the MAPF-World modes).

Register them with the real toolbox::

    from pogema_toolbox.registry import ToolboxRegistry
    import mapfw.toolbox
    mapfw.toolbox.register(ToolboxRegistry)
    # then in an evaluation config: algorithms: {LaCAM*: {name: mapfw-LaCAM, time_limit_ms: 10000}}
"""
import numpy as np

import mapfw

# A horizon no POGEMA episode reaches: the toolbox's environment ends the episode.
_NO_HORIZON = 1 << 30


class _Config:
    """pogema-toolbox's AlgoBase fields and defaults, with the algorithm's own; unknown keys are refused
    (the toolbox's configs forbid extra fields too). The toolbox only calls the class with keyword
    arguments and reads attributes, so no pydantic is needed."""

    _fields = {"name": None, "num_process": 3, "device": "cpu", "parallel_backend": "balanced_dask",
               "run_episode": "default", "seed": 0, "preprocessing": None}

    def __init__(self, **kwargs):
        fields = {**_Config._fields, **type(self)._own}
        unknown = sorted(set(kwargs) - set(fields))
        if unknown:
            raise ValueError(f"{type(self).__name__}: unknown field(s) {', '.join(unknown)}")
        for key, default in fields.items():
            setattr(self, key, kwargs.get(key, default))

    def dict(self):
        return {key: getattr(self, key) for key in {**_Config._fields, **type(self)._own}}

    def __repr__(self):
        return f"{type(self).__name__}({', '.join(f'{k}={v!r}' for k, v in self.dict().items())})"


class LacamConfig(_Config):
    """LaCAM*: plans the whole episode at the first step (time_limit_ms, threads), then follows the plan."""
    _own = {"name": "mapfw-LaCAM", "time_limit_ms": 10000, "threads": 1}


class PibtConfig(_Config):
    """PIBT with swap, one step at a time."""
    _own = {"name": "mapfw-PIBT"}


class MapfWorldConfig(_Config):
    """A MAPF-World weight file in mode fast, slow<H> or think<H>, argmax or seeded sampling."""
    _own = {"name": "mapfw-MAPF-World", "path_to_weights": "models/tiny-long-wait/model.mfw", "mode": "fast",
            "sample": False, "shield": False, "threads": 0, "precision": "fp32"}


class _Inference:
    def __init__(self, cfg):
        self.cfg = cfg
        self.resyncs = 0
        self._maps = {}
        self.reset_states()

    def reset_states(self):
        """Called by the toolbox before every episode."""
        self._env = None
        self._last = None

    def act(self, observations, rewards=None, dones=None, info=None, skip_agents=None):
        positions = np.array([obs["global_xy"] for obs in observations], dtype=np.int64).reshape(-1, 2)
        goals = np.array([obs["global_target_xy"] for obs in observations], dtype=np.int64).reshape(-1, 2)
        if self._env is not None:
            self._env.step(self._last)
            if not (np.array_equal(self._env.positions, positions) and np.array_equal(self._env.goals, goals)):
                self.resyncs += 1
                self._env = None
        if self._env is None:
            self._env = mapfw.Env(self._map_of(observations[0]["global_obstacles"]), positions, goals,
                                  horizon=_NO_HORIZON)
            self._start(self._env)
        self._last = self._act(self._env)
        return [int(a) for a in self._last]

    def _map_of(self, obstacles):
        obstacles = np.asarray(obstacles)
        key = (obstacles.shape, np.packbits(obstacles != 0).tobytes())
        if key not in self._maps:  # one map (and its distance tables) for every episode on it
            self._maps[key] = mapfw.Map.from_obstacles(obstacles, "pogema")
        return self._maps[key]

    # What MAPF-GPT's inference classes also offer, for evaluators that call them.
    def after_step(self, dones):
        pass

    def after_reset(self):
        pass

    def get_additional_info(self):
        return {"resyncs": self.resyncs}


class _RegistryInference(_Inference):
    solver = None

    def _start(self, env):
        self._policy = mapfw.Policy(self._solver_name(), **self._options())
        self._policy.reset(env, seed=self.cfg.seed or 0)

    def _act(self, env):
        return self._policy.act(env)

    def _solver_name(self):
        return self.solver

    def _options(self):
        return {}


class LacamInference(_RegistryInference):
    solver = "lacam"

    def _options(self):
        return {"time_limit_ms": int(self.cfg.time_limit_ms), "threads": int(self.cfg.threads)}


class PibtInference(_RegistryInference):
    solver = "pibt"


class MapfWorldInference(_Inference):
    def __init__(self, cfg):
        self.model = mapfw.Model(cfg.path_to_weights, threads=int(cfg.threads), precision=cfg.precision)
        super().__init__(cfg)

    def _start(self, env):
        self._policy = self.model.policy(self.cfg.mode, sample=bool(self.cfg.sample), shield=bool(self.cfg.shield))
        self._policy.reset(env, seed=self.cfg.seed or 0)

    def _act(self, env):
        return self._policy.act(env)


ALGORITHMS = {
    "mapfw-LaCAM": (LacamInference, LacamConfig),
    "mapfw-PIBT": (PibtInference, PibtConfig),
    "mapfw-MAPF-World": (MapfWorldInference, MapfWorldConfig),
}


def register(registry):
    """Registers the algorithms with pogema-toolbox's ToolboxRegistry (or anything with its
    ``register_algorithm(name, make_func, config_make_func)``)."""
    for name, (inference, config) in ALGORITHMS.items():
        registry.register_algorithm(name, inference, config)
