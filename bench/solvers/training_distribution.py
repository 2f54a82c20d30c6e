#!/usr/bin/env python3
"""Short-budget quality on the paper's training distribution (issue 3, goal 3).

Runs `mapfw solve --family F --seed S --agents N --solver lacam --time-limit-ms T --cpu-clock --json`
(one thread) for every family, seed and budget with each binary given, interleaving the binaries
job by job so that both see the same machine load, and prints per binary and family: solved count,
the sum of SoC at each budget, the short budget's excess over the long one, how many instances are
within 2 % of their long-budget SoC, and the worst instance.

  python3 bench/solvers/training_distribution.py --binary before=/tmp/s4/mapfw_before \
      --binary after=build/app/mapfw [--seeds 0-15] [--agents 32] [--budgets 100,10000] [--jobs 2]

The first binary is the baseline. --raw FILE writes one JSON line per run (binary, family, seed,
agents, budget and the solver's JSON); --reuse FILE takes the runs found there instead of running them
(e.g. the baseline's long budget). --per-instance prints every instance's SoC.
"""
import argparse
import concurrent.futures
import json
import subprocess
import sys


def parse_seeds(text):
    seeds = []
    for part in text.split(","):
        if "-" in part:
            lo, hi = part.split("-")
            seeds.extend(range(int(lo), int(hi) + 1))
        else:
            seeds.append(int(part))
    return seeds


def run_one(binary, family, seed, agents, budget):
    cmd = [binary, "solve", "--family", family, "--seed", str(seed), "--agents", str(agents), "--solver", "lacam",
           "--time-limit-ms", str(budget), "--cpu-clock", "--json"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    line = proc.stdout.strip().splitlines()[-1] if proc.stdout.strip() else "{}"
    try:
        result = json.loads(line)
    except json.JSONDecodeError:
        result = {}
    result.setdefault("solved", False)
    return result


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", action="append", required=True, help="NAME=PATH of a mapfw binary (first: baseline)")
    ap.add_argument("--families", default="random,mazes")
    ap.add_argument("--seeds", default="0-15")
    ap.add_argument("--agents", type=int, default=32)
    ap.add_argument("--budgets", default="100,10000", help="short,long budget in ms (CPU clock)")
    ap.add_argument("--jobs", type=int, default=2, help="solver processes at a time (one thread each)")
    ap.add_argument("--raw", help="write one JSON line per run to this file")
    ap.add_argument("--reuse", help="take runs found in this --raw file (same binary name) instead of running them")
    ap.add_argument("--per-instance", action="store_true")
    args = ap.parse_args()

    binaries = []
    for spec in args.binary:
        if "=" not in spec:
            sys.exit(f"--binary {spec}: expected NAME=PATH")
        name, path = spec.split("=", 1)
        binaries.append((name, path))
    families = args.families.split(",")
    seeds = parse_seeds(args.seeds)
    budgets = [int(b) for b in args.budgets.split(",")]
    if len(budgets) != 2:
        sys.exit("--budgets: expected SHORT,LONG")

    # Long runs first (they dominate the wall time), binaries alternating job by job.
    jobs = [(b, f, s, t) for t in sorted(budgets, reverse=True) for f in families for s in seeds for b in binaries]
    results = {}
    if args.reuse:
        with open(args.reuse) as file:
            for line in file:
                row = json.loads(line)
                if row["agents"] == args.agents:
                    results[(row["binary"], row["family"], row["seed"], row["budget_ms"])] = row["result"]
        jobs = [j for j in jobs if (j[0][0], j[1], j[2], j[3]) not in results]
    raw = open(args.raw, "w") if args.raw else None
    if raw:
        for (name, f, s, t), result in results.items():
            raw.write(json.dumps({"binary": name, "family": f, "seed": s, "agents": args.agents, "budget_ms": t,
                                  "result": result}) + "\n")
    done = 0
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = {pool.submit(run_one, b[1], f, s, args.agents, t): (b[0], f, s, t) for b, f, s, t in jobs}
        for fut in concurrent.futures.as_completed(futures):
            key = futures[fut]
            results[key] = fut.result()
            done += 1
            print(f"\r{done}/{len(jobs)} runs", end="", file=sys.stderr, flush=True)
            if raw:
                name, f, s, t = key
                raw.write(json.dumps({"binary": name, "family": f, "seed": s, "agents": args.agents, "budget_ms": t,
                                      "result": results[key]}) + "\n")
    print(file=sys.stderr)
    if raw:
        raw.close()

    short, long_ = budgets
    print(f"{args.agents} agents, seeds {args.seeds}, SoC after {short} ms vs {long_} ms (--cpu-clock, one thread)")
    print(f"| binary | family | solved | Σ SoC {short} ms | Σ SoC {long_} ms | excess | within 2 % | worst |")
    print("|---|---|---|---|---|---|---|---|")
    for name, _ in binaries:
        total_within, total_n = 0, 0
        for f in families:
            s_sum = l_sum = solved = within = 0
            worst = (-1.0, None)
            for s in seeds:
                a, b = results[(name, f, s, short)], results[(name, f, s, long_)]
                if not (a["solved"] and b["solved"]):
                    continue
                solved += 1
                s_sum += a["soc"]
                l_sum += b["soc"]
                excess = a["soc"] / b["soc"] - 1
                within += excess <= 0.02
                worst = max(worst, (excess, s))
                if args.per_instance:
                    print(f"  {name} {f} seed {s}: {a['soc']} / {b['soc']} ({100 * excess:+.1f} %)", file=sys.stderr)
            total_within += within
            total_n += len(seeds)
            excess = 100 * (s_sum / l_sum - 1) if l_sum else float("nan")
            print(f"| {name} | {f} | {solved}/{len(seeds)} | {s_sum:,} | {l_sum:,} | {excess:+.2f} % | "
                  f"{within}/{len(seeds)} | {100 * worst[0]:+.1f} % (seed {worst[1]}) |")
        print(f"| {name} | all | | | | | {total_within}/{total_n} | |")


if __name__ == "__main__":
    main()
