"""Evaluate a MAPF-World checkpoint on POGEMA's 01-random suite (MAPF-GPT's evaluation config)
through the embedded service, from Python, and plot CSR against the number of agents.

    PYTHONPATH=build/python python3 python/examples/evaluate_checkpoint.py \
        --model models/tiny-long-wait/model.mfw --maps 16 --workers 2 --plot csr.png

Notebook-style: each step is a few lines of the mapfw module (docs/python.md).
"""
import argparse
import collections
import math
import os
import sys

import mapfw

SOURCE = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
SHARED = os.environ.get("MAPFW_SHARED_DIR", os.path.join(SOURCE, "..", "shared"))
CONFIG = os.path.join(SHARED, "data", "configs", "mapf-gpt-eval", "01-random", "01-random.yaml")

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--suite", default=CONFIG, help="a pogema-toolbox config (its maps.yaml beside it) or a suite name")
ap.add_argument("--model", default=os.path.join(SOURCE, "models", "tiny-long-wait", "model.mfw"))
ap.add_argument("--solvers", default="mapfw-fast+sample,mapfw-fast", help="comma list (mapfw eval --list-solvers)")
ap.add_argument("--maps", type=int, default=16, help="first maps of each family (0: all 128)")
ap.add_argument("--agents", default="", help="agent counts instead of the suite's, e.g. 8,16,32")
ap.add_argument("--workers", type=int, default=2)
ap.add_argument("--db", default="", help="keep the results database here (default: a temporary file)")
ap.add_argument("--plot", default="", help="write the CSR plot to this PNG (needs matplotlib)")
args = ap.parse_args()

# 1. The suite: MAPF-GPT's 01-random config (grid_search over maps and agent counts), as mapfw reads it.
suite = mapfw.load_suite(args.suite)
for family in suite["families"]:
    if args.agents:
        family["agents"] = [int(a) for a in args.agents.split(",")]
print(f"suite {suite['name']}: " + ", ".join(f"{f['name']} ({min(len(f['maps']), args.maps or 10**9)} maps, agents "
                                              f"{f['agents']}, horizon {f['horizon']})" for f in suite["families"]))

# 2. One eval job per family, the model uploaded and named by its identity in every row.
specs = mapfw.suite_specs(suite, args.solvers.split(","), max_maps=args.maps)
model = mapfw.Model(args.model)
print(f"model {args.model}: {model.config}, identity {model.identity[:16]}...")


def progress(statuses):
    done = sum(s["episodes_done"] for s in statuses)
    total = sum(s["episodes_total"] for s in statuses)
    print(f"\r  {done}/{total} episodes", end="", file=sys.stderr, flush=True)


# 3. The embedded service: a coordinator in this process and worker processes on loopback.
with mapfw.embedded(workers=args.workers, db=args.db) as service:
    jobs = service.run(specs, model=args.model, progress=progress)
    print(f"\nresults in {service.db_path}", file=sys.stderr)
rows = [row for job in jobs for row in job["rows"]]
failed = [job["job_id"] for job in jobs if job["status"]["state"] != "DONE"]
if failed:
    sys.exit(f"jobs {failed} did not finish")

# 4. CSR per solver and agent count, mean and 95% interval (as `mapfw results` computes them).
cells = collections.defaultdict(list)
for row in rows:
    cells[(row["solver"], row["agents"])].append(row["csr"])
solvers = sorted({s for s, _ in cells})
agents = sorted({a for _, a in cells})
print(f"\n{'solver':24}" + "".join(f"{a:>14}" for a in agents))
table = {}
for s in solvers:
    line = f"{s:24}"
    for a in agents:
        v = cells[(s, a)]
        mean = sum(v) / len(v)
        sd = math.sqrt(sum((x - mean) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else 0.0
        table[(s, a)] = (mean, 1.96 * sd / math.sqrt(len(v)) if len(v) > 1 else 0.0)
        line += f"{mean:8.3f} ±{table[(s, a)][1]:.2f}"
    print(line)
print(f"({len(rows)} episodes)")

# 5. The plot, where matplotlib is installed.
if args.plot:
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot", file=sys.stderr)
    else:
        fig, ax = plt.subplots(figsize=(4, 3))
        for s in solvers:
            ax.errorbar(agents, [table[(s, a)][0] for a in agents], yerr=[table[(s, a)][1] for a in agents], label=s,
                        marker="o", capsize=2)
        ax.set_xscale("log", base=2)
        ax.set_xticks(agents, [str(a) for a in agents])
        ax.set_xlabel("agents")
        ax.set_ylabel("CSR")
        ax.set_ylim(0, 1.05)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=150)
        print(f"plot in {args.plot}")
