"""A pure-numpy MAPF-GPT tokenizer, written for the benchmark as the baseline that Python code
without mapfw would run: the observations of every agent of one state at t = 0 (no history yet),
by the rules of docs/tokens.md. Its output is checked byte for byte against mapfw's
(tests/python/test_numpy_tokenizer.py), so the benchmark compares the same work."""
import numpy as np

RADIUS = 5                  # window and neighbour radius
SIDE = 2 * RADIUS + 1       # 11
MAX_AGENTS = 13
LIMIT = 20                  # values -20..20 are tokens 0..40
BLOCKED, BELOW, ABOVE = 41, 42, 43
NO_ACTION, GREEDY_BASE, PAD = 44, 50, 66
MOVES = ((-1, 0), (1, 0), (0, -1), (0, 1))  # up, down, left, right (greedy bits, up most significant)


def bfs(free, source):
    """Distances of every cell from `source` over free 4-neighbours, -1 where unreachable:
    one whole-array frontier expansion per distance level."""
    dist = np.full(free.shape, -1, dtype=np.int32)
    dist[source] = 0
    frontier = np.zeros(free.shape, dtype=bool)
    frontier[source] = True
    level = 0
    while frontier.any():
        level += 1
        grown = np.zeros_like(frontier)
        grown[1:, :] |= frontier[:-1, :]
        grown[:-1, :] |= frontier[1:, :]
        grown[:, 1:] |= frontier[:, :-1]
        grown[:, :-1] |= frontier[:, 1:]
        frontier = grown & free & (dist < 0)
        dist[frontier] = level
    return dist


def value_tokens(v):
    return (np.clip(v, -LIMIT, LIMIT) + LIMIT).astype(np.int8)


def observations(obstacles, positions, goals):
    """(agents, 256) int8 tokens; obstacles (rows, cols) nonzero = blocked, cells (row, col)."""
    free = np.asarray(obstacles) == 0
    positions = np.asarray(positions, dtype=np.int64)
    goals = np.asarray(goals, dtype=np.int64)
    n = len(positions)
    rows, cols = free.shape

    to_goal = {}  # BFS from each distinct goal: the cost-to-go tables
    for g in map(tuple, goals):
        if g not in to_goal:
            to_goal[g] = bfs(free, g)

    # Greedy bits of every agent: a move's bit is set when its cell is free and strictly closer to the goal.
    greedy = np.zeros(n, dtype=np.int8)
    for i, ((r, c), g) in enumerate(zip(positions, map(tuple, goals))):
        d, bits = to_goal[g], 0
        for b, (dr, dc) in enumerate(MOVES):
            q = (r + dr, c + dc)
            if 0 <= q[0] < rows and 0 <= q[1] < cols and free[q] and d[q] < d[r, c]:
                bits |= 8 >> b
        greedy[i] = GREEDY_BASE + bits

    out = np.full((n, 256), PAD, dtype=np.int8)
    pad = RADIUS
    for i, ((r, c), g) in enumerate(zip(positions, map(tuple, goals))):
        # Cost-to-go window: d(cell) - d(centre), the map padded with blocked cells.
        d = np.pad(to_goal[g], pad, constant_values=-1)[r:r + SIDE, c:c + SIDE]
        rel = d - d[RADIUS, RADIUS]
        window = np.where(rel < -LIMIT, BELOW, np.where(rel > LIMIT, ABOVE, rel + LIMIT))
        out[i, :SIDE * SIDE] = np.where(d < 0, BLOCKED, window).reshape(-1)

        # Neighbours: within Chebyshev distance 5 and reachable, by BFS distance from the observer, then index.
        near = np.flatnonzero(np.abs(positions - positions[i]).max(axis=1) <= RADIUS)
        from_me = bfs(free, (r, c))
        d_near = from_me[positions[near, 0], positions[near, 1]]
        keep = d_near >= 0
        near, d_near = near[keep], d_near[keep]
        chosen = near[np.lexsort((near, d_near))][:MAX_AGENTS]
        for slot, j in enumerate(chosen):
            block = 121 + 10 * slot
            out[i, block:block + 2] = value_tokens(positions[j] - positions[i])
            out[i, block + 2:block + 4] = value_tokens(goals[j] - positions[i])
            out[i, block + 4:block + 9] = NO_ACTION
            out[i, block + 9] = greedy[j]
    return out
