#!/usr/bin/env bash
# The deployment check: docker-compose.yml run for real, as a user deploys it.
#   scripts/deploy-check.sh [--full] [--keep] [--mapfw PATH]
# Builds the image from deploy/Dockerfile (default: the `prebuilt` target around the host's
# binary, PATH or build/app/mapfw; --full: the whole in-container build), checks what the image
# holds, starts the stack with --scale worker=4, submits eval jobs from the host CLI with the
# token (PIBT and LaCAM*, and a MAPF-World model the workers fetch), SIGKILLs a worker
# container mid-job, scales to 6, and checks: every job DONE, every episode stored exactly once,
# the deterministic results equal to an in-process `mapfw eval` of the same spec; Prometheus
# (a real one, scraping with the metrics token) answers every panel of the Grafana dashboard
# with the values `mapfw results` prints and has loaded the alerting rules; `down` and `up`
# keep the database; a SIGTERM'd coordinator drains (NOT_SERVING) and restarts mid-job without
# losing or repeating a row. Also promtool on the rules, kustomize on deploy/k8s.
#
# Engines: a Docker engine (docker compose or docker-compose), else podman with
# deploy/test/containers.conf and docker-compose talking to podman's Docker-compatible socket.
# Where no registry can be reached, the debian:12 base is built once with debootstrap and cached
# in $MAPFW_DEPLOY_CACHE (default /var/cache/mapfw, or ~/.cache/mapfw when not root).
# Exit 0: every check passed; 1: a check failed; 77: no container engine here (CTest: skipped).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"

full=0 keep=0 mapfw_bin="$here/build/app/mapfw"
while (($#)); do
  case "$1" in
    --full) full=1 ;;
    --keep) keep=1 ;;
    --mapfw) mapfw_bin="$2"; shift ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    *) echo "deploy-check: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
  shift
done

t0=$(date +%s)
say() { printf 'deploy-check [%4ss] %s\n' "$(($(date +%s) - t0))" "$*"; }
fail() { say "FAILED: $*" >&2; exit 1; }
# wait_for SECONDS DESCRIPTION COMMAND...: polls every second.
wait_for() {
  local limit=$1 what=$2; shift 2
  local end=$(($(date +%s) + limit))
  until "$@" >/dev/null 2>&1; do
    (($(date +%s) < end)) || fail "$what: not within ${limit} s"
    sleep 1
  done
}
[ -x "$mapfw_bin" ] || { echo "deploy-check: no mapfw binary at $mapfw_bin (build first, or --mapfw PATH)" >&2; exit 2; }
command -v python3 >/dev/null || { echo "deploy-check: needs python3" >&2; exit 2; }

# --- the engine ---------------------------------------------------------------------------
work="$(mktemp -d "${TMPDIR:-/tmp}/mapfw-deploy-check.XXXXXX")"
export COMPOSE_PROJECT_NAME="mapfwcheck$$"
engine="" compose=() service_pid="" ticker_pid=""
if command -v docker >/dev/null && docker info >/dev/null 2>&1; then
  engine=docker
  if docker compose version >/dev/null 2>&1; then compose=(docker compose); else compose=(docker-compose); fi
elif command -v podman >/dev/null; then
  engine=podman
  export CONTAINERS_CONF="${CONTAINERS_CONF:-$here/deploy/test/containers.conf}"
  command -v docker-compose >/dev/null || { echo "deploy-check: podman needs docker-compose (Debian: docker-compose)" >&2; exit 77; }
  podman system service --time=0 "unix://$work/podman.sock" >"$work/podman-service.log" 2>&1 &
  service_pid=$!
  export DOCKER_HOST="unix://$work/podman.sock"
  wait_for 30 "podman's API socket" test -S "$work/podman.sock"
  compose=(docker-compose)
  # Podman runs health checks from systemd timers. Without systemd (these sandboxes, many CI
  # runners) nothing runs them, the coordinator stays "starting" and the workers' dependency
  # on service_healthy waits forever: run each of the project's containers' checks every 2 s.
  if [ ! -S /run/systemd/private ]; then
    (while sleep 2; do
       for id in $(podman ps -q --filter "label=com.docker.compose.project=$COMPOSE_PROJECT_NAME"); do
         podman healthcheck run "$id" >/dev/null 2>&1 || true
       done
     done) &
    ticker_pid=$!
  fi
else
  echo "deploy-check: no container engine (docker or podman): skipped" >&2
  exit 77
fi
say "engine: $engine, compose: ${compose[*]} ($("${compose[@]}" version --short 2>/dev/null || echo '?'))"

free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
export MAPFW_GRPC_PORT="$(free_port)" MAPFW_PROMETHEUS_PORT="$(free_port)"
export MAPFW_IMAGE="localhost/mapfw-check:latest" MAPFW_PROMETHEUS_IMAGE="localhost/mapfw-check-prometheus:latest"
# The token files as a user keeps them: 0600, the host user's.
(umask 077; python3 -c 'import secrets; print(secrets.token_hex(24))' >"$work/mapfw_token")
(umask 077; python3 -c 'import secrets; print(secrets.token_hex(24))' >"$work/mapfw_metrics_token")
export MAPFW_TOKEN_FILE="$work/mapfw_token" MAPFW_METRICS_TOKEN_FILE="$work/mapfw_metrics_token"
dc() { "${compose[@]}" -f "$here/docker-compose.yml" -f "$here/deploy/test/compose.test.yml" "$@"; }
cleanup() {
  local rc=$?
  if ((keep)); then
    say "--keep: stack $COMPOSE_PROJECT_NAME left running; files in $work"
  else
    dc down -v --remove-orphans >/dev/null 2>&1 || true
  fi
  [ -z "$ticker_pid" ] || kill "$ticker_pid" 2>/dev/null || true
  [ -z "$service_pid" ] || kill "$service_pid" 2>/dev/null || true
  ((keep)) || rm -rf "$work"
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT TERM

cli() { "$mapfw_bin" "$@" --coordinator "127.0.0.1:$MAPFW_GRPC_PORT" --token-file "$MAPFW_TOKEN_FILE"; }

# --- the base image -----------------------------------------------------------------------
have_image() { "$engine" image inspect "$1" >/dev/null 2>&1; }
if ! have_image docker.io/library/debian:12; then
  if ! timeout 60 "$engine" pull docker.io/library/debian:12 >/dev/null 2>&1; then
    command -v debootstrap >/dev/null || fail "debian:12 cannot be pulled and there is no debootstrap to build it"
    cache="${MAPFW_DEPLOY_CACHE:-$([ "$(id -u)" = 0 ] && echo /var/cache/mapfw || echo "$HOME/.cache/mapfw")}"
    root="$cache/bookworm-minbase"
    if [ ! -x "$root/bin/sh" ]; then
      say "no registry: building debian:12 with debootstrap into $root (once)"
      rm -rf "$root.tmp"
      debootstrap --variant=minbase bookworm "$root.tmp" http://deb.debian.org/debian >"$work/debootstrap.log" 2>&1 ||
        { tail -20 "$work/debootstrap.log"; fail "debootstrap"; }
      mv "$root.tmp" "$root"
    fi
    # As Debian's own image: no package lists and no downloaded packages in the base.
    tar -C "$root" --exclude=./var/lib/apt/lists/* --exclude=./var/cache/apt/* -c . |
      "$engine" import - docker.io/library/debian:12 >/dev/null
    say "imported debian:12 from $root"
  fi
fi

# --- the images ---------------------------------------------------------------------------
build_start=$(date +%s)
if ((full)); then
  say "building $MAPFW_IMAGE: the whole in-container build (deploy/Dockerfile, target runtime)"
  "$engine" build -f deploy/Dockerfile -t "$MAPFW_IMAGE" . >"$work/build.log" 2>&1 || { tail -30 "$work/build.log"; fail "image build"; }
else
  say "building $MAPFW_IMAGE: target prebuilt around $mapfw_bin"
  mkdir -p "$work/context/deploy"
  cp "$mapfw_bin" "$work/context/mapfw" && strip "$work/context/mapfw" 2>/dev/null || true
  cp deploy/entrypoint.sh "$work/context/deploy/"
  "$engine" build -f deploy/Dockerfile --target prebuilt -t "$MAPFW_IMAGE" "$work/context" >"$work/build.log" 2>&1 ||
    { tail -30 "$work/build.log"; fail "image build"; }
fi
"$engine" build -f deploy/test/prometheus.Dockerfile -t "$MAPFW_PROMETHEUS_IMAGE" deploy/test >"$work/build-prometheus.log" 2>&1 ||
  { tail -30 "$work/build-prometheus.log"; fail "Prometheus image build"; }
image_mb=$(("$("$engine" image inspect --format '{{.Size}}' "$MAPFW_IMAGE")" / 1000000))
say "images built in $(($(date +%s) - build_start)) s; $MAPFW_IMAGE is $image_mb MB"

# What the image holds: the binary with every library it links, the entrypoint, no build
# tree, source, token, cache or compiler.
"$engine" run --rm --entrypoint /bin/sh "$MAPFW_IMAGE" -c \
  'find / -xdev \( -path /proc -o -path /sys -o -path /dev \) -prune -o -print' >"$work/image-files.txt"
bad=$(grep -E '(^/src(/|$)|/CMakeCache\.txt$|/CMakeFiles(/|$)|\.o$|mapfw_token|metrics_token|/\.cache(/|$)|/\.git(/|$)|\.sqlite$|/build/app/)' "$work/image-files.txt" || true)
[ -z "$bad" ] || fail "the image holds files it must not: $(echo "$bad" | sed -n 1,5p | tr '\n' ' ')"
for tool in g++ gcc c++ cc cmake ninja; do
  ! grep -qE "^/usr/bin/$tool$" "$work/image-files.txt" || fail "the runtime image holds a compiler ($tool)"
done
missing=$("$engine" run --rm --entrypoint /bin/sh "$MAPFW_IMAGE" -c 'ldd /usr/local/bin/mapfw | grep "not found" || true')
[ -z "$missing" ] || fail "libraries missing in the image: $missing"
say "image: $(wc -l <"$work/image-files.txt") files, no build tree, source, token, cache or compiler; every library present"

# --- static checks: promtool, kustomize, the compose file as compose reads it ---------------
if command -v promtool >/dev/null; then
  promtool check rules deploy/prometheus/mapfw.rules.yml >/dev/null || fail "promtool check rules"
  (cd deploy/prometheus && promtool test rules mapfw.rules.test.yml >/dev/null) || fail "promtool test rules"
  say "promtool: rules valid, rule unit tests pass"
fi
dc config >"$work/compose-config.yml" || fail "compose config"
python3 - "$work/compose-config.yml" <<'EOF' || fail "compose file: /metrics on 0.0.0.0 without its token"
import sys, re
text = open(sys.argv[1]).read()
# Each service's command as compose resolved it: --metrics-bind 0.0.0.0 needs --metrics-token-file.
for block in re.split(r"\n  (?=[a-z])", text):
    if "--metrics-bind" in block and "0.0.0.0" in block and "--metrics-token-file" not in block:
        sys.exit(1)
EOF
if command -v kubectl >/dev/null; then
  for overlay in base tls; do
    kubectl kustomize "deploy/k8s/$overlay" >"$work/k8s-$overlay.yml" 2>"$work/k8s.err" || { cat "$work/k8s.err"; fail "kubectl kustomize deploy/k8s/$overlay"; }
    grep -q -- "--metrics-token-file" "$work/k8s-$overlay.yml" || fail "deploy/k8s/$overlay: /metrics without its token"
  done
  say "kubectl kustomize: base and tls render, /metrics behind its token in both"
fi

# --- the stack ----------------------------------------------------------------------------
say "compose up: coordinator, worker x4, prometheus (project $COMPOSE_PROJECT_NAME, gRPC on 127.0.0.1:$MAPFW_GRPC_PORT)"
dc up -d --no-build --scale worker=4 coordinator worker prometheus >"$work/up.log" 2>&1 || { cat "$work/up.log"; fail "compose up"; }
healthy() { "$mapfw_bin" health --coordinator "127.0.0.1:$MAPFW_GRPC_PORT" --quiet; }
wait_for 120 "coordinator SERVING" healthy
workers_live() {  # the coordinator's own count, through its metrics as Prometheus sees them
  prom_query 'mapfw_workers_live' | python3 -c 'import json,sys; r=json.load(sys.stdin)["data"]["result"]; sys.exit(0 if r and int(float(r[0]["value"][1]))>='"$1"' else 1)'
}
prom_query() { curl -sf --get "http://127.0.0.1:$MAPFW_PROMETHEUS_PORT/api/v1/query" --data-urlencode "query=$1"; }
wait_for 120 "Prometheus scraping the coordinator (up == 1)" sh -c \
  "curl -sf 'http://127.0.0.1:$MAPFW_PROMETHEUS_PORT/api/v1/query?query=up' | grep -q '\"value\":\[[0-9.]*,\"1\"\]'"
wait_for 120 "4 workers registered" workers_live 4
say "coordinator healthy, Prometheus up == 1, 4 workers live"

# No warning about the token files in a correct set-up (0600 on the host).
if dc logs --no-color coordinator worker 2>&1 | grep -i "warning.*token\|can be read by other\|permission denied"; then
  fail "token warnings in the container logs"
fi

# The jobs: generated random maps, as `mapfw eval` would cut them.
job_args=(--family random --count 96 --agents 16,32,48,64 --seeds 0 --time-limit-ms 200)
job_start=$(date +%s)
model=models/tiny-long-wait/model.mfw
victim=$(dc ps -q worker | sed -n 1p)   # sed reads to the end: head would leave compose a broken pipe (pipefail)
db_query() { dc exec -T --user mapfw coordinator sqlite3 -readonly /data/mapfw.sqlite "$1" | tr -d '\r'; }
job_a=$(cli submit "${job_args[@]}" --solver pibt --solver lacam --shard-size 8 --name deploy-check-classic --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["job_id"])')
job_b=$(cli submit --family random --count 6 --agents 8,16 --seeds 0 --solver mapfw-fast --model "$model" --name deploy-check-model --json |
        python3 -c 'import json,sys; print(json.load(sys.stdin)["job_id"])')
episodes() { cli status "$1" --json | python3 -c 'import json,sys; s=json.load(sys.stdin); print(s.get("episodesDone","0"), s["episodesTotal"], s["state"])'; }
read -r _ total_a _ <<<"$(episodes "$job_a")"
read -r _ total_b _ <<<"$(episodes "$job_b")"
say "submitted job $job_a (pibt, lacam: $total_a episodes) and job $job_b (mapfw-fast with $model: $total_b episodes)"

# Mid-job: SIGKILL one worker container (no goodbye, its lease must expire), then scale to 6.
# Every worker is busy while the job has shards left (shards outnumber workers), so the
# victim holds a lease; the database says afterwards whether that lease expired.
progressed() { read -r done_ _ _ <<<"$(episodes "$job_a")"; ((done_ >= total_a / 10)); }
wait_for 300 "job $job_a at 10 %" progressed
"$engine" kill --signal KILL "$victim" >/dev/null
read -r done_kill _ _ <<<"$(episodes "$job_a")"
say "SIGKILL worker container ${victim:0:12} at $done_kill/$total_a episodes of job $job_a"
dc up -d --no-build --no-recreate --scale worker=6 worker >"$work/scale.log" 2>&1 || { cat "$work/scale.log"; fail "scale to 6"; }
read -r done_scale _ state_scale <<<"$(episodes "$job_a")"
[ "$state_scale" != DONE ] || fail "job $job_a ended before the scale-up: no mid-job scaling was tested"
say "scaled to 6 workers at $done_scale/$total_a episodes of job $job_a"
finished() { read -r _ _ state <<<"$(episodes "$1")"; [ "$state" = DONE ]; }
wait_for 900 "job $job_a DONE" finished "$job_a"
wait_for 600 "job $job_b DONE" finished "$job_b"
say "both jobs DONE"

# Exactly once: one row per episode index, none missing, none repeated; and the killed
# worker's shard went to another worker.
for job in "$job_a" "$job_b"; do
  total=$([ "$job" = "$job_a" ] && echo "$total_a" || echo "$total_b")
  got=$(db_query "SELECT COUNT(*) || ' ' || COUNT(DISTINCT episode_index) || ' ' || MIN(episode_index) || ' ' || MAX(episode_index) FROM episodes WHERE job_id=$job")
  [ "$got" = "$total $total 0 $((total - 1))" ] || fail "job $job: rows (count, distinct, min, max) = $got, want $total $total 0 $((total - 1))"
done
expired=$(db_query "SELECT COUNT(*) FROM attempts WHERE job_id=$job_a AND outcome='expired'")
redone=$(db_query "SELECT COUNT(*) FROM shards WHERE job_id=$job_a AND attempts > 1")
# The killed worker (named HOSTNAME:PID, a container's hostname is its short id) held a lease
# that expired and went to another worker.
victim_expired=$(db_query "SELECT COUNT(*) FROM attempts a JOIN workers w ON w.id=a.worker_id WHERE a.job_id=$job_a AND a.outcome='expired' AND w.name LIKE '${victim:0:12}:%'")
((victim_expired >= 1 && redone >= 1)) || fail "the killed worker's lease did not expire and go to another worker ($victim_expired expired, $redone redone)"
say "exactly once: job $job_a $total_a/$total_a rows, job $job_b $total_b/$total_b rows, each episode once; $expired lease(s) expired, $redone shard(s) redone"

# The results against an in-process run of the same spec. PIBT and the model (argmax) are
# deterministic: every metric must agree; LaCAM* runs to a time budget: its success must.
cli results "$job_a" --format csv -o "$work/service-a.csv"
cli results "$job_b" --format csv -o "$work/service-b.csv"
"$mapfw_bin" eval "${job_args[@]}" --solver pibt,lacam --out "$work/local-a.jsonl" >"$work/local-a.log" 2>&1 || { tail "$work/local-a.log"; fail "in-process eval"; }
"$mapfw_bin" eval --family random --count 6 --agents 8,16 --seeds 0 --solver mapfw-fast --model "$model" --out "$work/local-b.jsonl" >"$work/local-b.log" 2>&1 ||
  { tail "$work/local-b.log"; fail "in-process eval (model)"; }
python3 - "$work" <<'EOF' || fail "service results differ from the in-process run"
import csv, json, sys
work = sys.argv[1]
def service(name):
    return {(r["solver"], r["map"], int(r["agents"]), int(r["seed"])): r for r in csv.DictReader(open(f"{work}/{name}"))}
def local(name):
    return {(r["solver"], r["map"], int(r["agents"]), int(r["seed"])): r for r in map(json.loads, open(f"{work}/{name}"))}
bad = 0
for s_name, l_name in (("service-a.csv", "local-a.jsonl"), ("service-b.csv", "local-b.jsonl")):
    s, l = service(s_name), local(l_name)
    if s.keys() != l.keys():
        print(f"{s_name}: episodes differ: {len(s.keys() ^ l.keys())}"); bad += 1; continue
    for key, a in s.items():
        b = l[key]
        fields = ("csr",) if key[0] == "lacam" else ("csr", "isr", "soc", "makespan", "steps")
        for f in fields:
            if abs(float(a[f]) - float(b[f])) > 1e-6:
                print(f"{key} {f}: service {a[f]}, in-process {b[f]}"); bad += 1
    print(f"{s_name}: {len(s)} episodes equal to the in-process run")
sys.exit(1 if bad else 0)
EOF

# A call with a wrong token is refused (and counted, for the dashboard's refusals panel).
echo wrong-token >"$work/wrong_token" && chmod 600 "$work/wrong_token"
if "$mapfw_bin" status --coordinator "127.0.0.1:$MAPFW_GRPC_PORT" --token-file "$work/wrong_token" >"$work/refused.log" 2>&1; then
  fail "a call with a wrong token was answered"
fi
say "a call with a wrong token is refused: $(head -1 "$work/refused.log")"

# Prometheus: every dashboard panel's expression (variables: this job, everything else)
# answers over the jobs' time, and the success-rate table equals `mapfw results --summary`.
cli results "$job_a" --format csv --summary -o "$work/summary-a.csv"
scraped_all() {  # Prometheus has scraped the finished job
  prom_query "sum(mapfw_episodes{mapfw_job=\"$job_a\"})" |
    python3 -c 'import json,sys; r=json.load(sys.stdin)["data"]["result"]; sys.exit(0 if r and int(float(r[0]["value"][1]))=='"$total_a"' else 1)'
}
wait_for 60 "Prometheus has the finished job's episodes" scraped_all
has_series() { prom_query "$1" | python3 -c 'import json,sys; sys.exit(0 if json.load(sys.stdin)["data"]["result"] else 1)'; }
wait_for 60 "Prometheus to see the refused call" has_series 'rate(mapfw_rpc_unauthenticated_total[5m])'
python3 - "$work" "$job_a" "$MAPFW_PROMETHEUS_PORT" deploy/grafana/dashboards/mapfw.json "$job_start" <<'EOF' || fail "Prometheus answers to the dashboard"
import csv, json, sys, time, urllib.parse, urllib.request
work, job, port, board, start = sys.argv[1:6]
def get(path, **params):
    url = f"http://127.0.0.1:{port}/api/v1/{path}?" + urllib.parse.urlencode(params)
    return json.load(urllib.request.urlopen(url, timeout=30))["data"]
def query(expr):
    return get("query", query=expr)["result"]
def over_the_jobs(expr):   # what a time-series panel draws from the jobs' start to now
    end = time.time()   # an evaluation point: the steps are counted back from it
    first = end - 5 * int((end - float(start)) // 5 + 1)
    return [r for r in get("query_range", query=expr, start=first, end=end, step=5)["result"] if r["values"]]
dashboard = json.load(open(board))
names = [v["name"] for v in dashboard["templating"]["list"]]
values = {n: ".*" for n in names}
values["job"] = job
for v in dashboard["templating"]["list"]:   # each variable's own query answers too
    q = v["query"]["query"]
    for n, val in values.items(): q = q.replace("$" + n, val)
    expr = q[len("label_values("):-1]
    metric, label = expr.rsplit(",", 1)
    found = sorted({r["metric"].get(label.strip()) for r in query(metric)} - {None})
    if not found: print(f"variable {v['name']}: no values"); sys.exit(1)
    print(f"  variable {v['name']}: {', '.join(found)[:100]}")
bad = 0
for panel in dashboard["panels"]:
    for target in panel["targets"]:
        expr = target["expr"]
        for n, val in values.items(): expr = expr.replace("$" + n, val)
        result = query(expr) if target.get("instant") else over_the_jobs(expr)
        print(f"  panel '{panel['title']}' [{target['refId']}]: {len(result)} series")
        if not result: bad += 1
table = next(p for p in dashboard["panels"] if p["type"] == "table")["targets"][0]["expr"]
for n, val in values.items(): table = table.replace("$" + n, val)
got = {(r["metric"]["family"], r["metric"]["solver"], r["metric"]["agents"]): float(r["value"][1]) for r in query(table)}
want = {(r["family"], r["solver"], r["agents"]): float(r["csr"]) for r in csv.DictReader(open(f"{work}/summary-a.csv"))}
if got.keys() != want.keys(): print(f"  table cells differ: {sorted(got)} vs {sorted(want)}"); bad += 1
for k in want:
    if k in got and abs(got[k] - want[k]) > 5e-5:   # mapfw results prints 4 decimals
        print(f"  {k}: Prometheus {got[k]:.6f}, mapfw results {want[k]}"); bad += 1
print(f"  success-rate table: {len(want)} cells equal to mapfw results")
rules = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/api/v1/rules", timeout=10))["data"]["groups"]
loaded = [r["name"] for g in rules for r in g["rules"]]
unhealthy = [r["name"] for g in rules for r in g["rules"] if r.get("health") not in ("ok", "unknown")]
print(f"  rules loaded: {len(loaded)} ({', '.join(n for n in loaded if n.startswith('Mapfw'))}); unhealthy: {unhealthy or 'none'}")
if len(loaded) < 7 or unhealthy: bad += 1
sys.exit(1 if bad else 0)
EOF
say "Prometheus: every panel answers, the success-rate table equals mapfw results, rules loaded"

# down, then up: the volume keeps the database.
sha_a=$(sha256sum <"$work/service-a.csv" | cut -d' ' -f1)
dc down >"$work/down.log" 2>&1 || { cat "$work/down.log"; fail "compose down"; }
dc up -d --no-build --scale worker=2 coordinator worker prometheus >"$work/up2.log" 2>&1 || { cat "$work/up2.log"; fail "compose up again"; }
wait_for 120 "coordinator SERVING after down/up" healthy
cli results "$job_a" --format csv -o "$work/service-a-again.csv"
[ "$(sha256sum <"$work/service-a-again.csv" | cut -d' ' -f1)" = "$sha_a" ] || fail "job $job_a's rows changed across down/up"
say "down + up: the database survived (job $job_a's $total_a rows byte-identical)"

# SIGTERM mid-job: the coordinator drains (NOT_SERVING), exits, comes back, loses nothing.
# LaCAM* with a 300 ms budget on 256 instances: tens of seconds of work on two cores, so the
# SIGTERM lands mid-job (64 PIBT episodes were sometimes all done before it was sent).
job_c=$(cli submit --family random --count 32 --agents 32,64 --seeds 0-3 --solver lacam --time-limit-ms 300 \
          --name deploy-check-drain --json |
        python3 -c 'import json,sys; print(json.load(sys.stdin)["job_id"])')
read -r _ total_c _ <<<"$(episodes "$job_c")"
running() { read -r done_ _ _ <<<"$(episodes "$job_c")"; ((done_ > 0)); }
wait_for 120 "job $job_c under way" running
read -r done_term _ _ <<<"$(episodes "$job_c")"
((done_term < total_c)) || fail "job $job_c finished ($done_term/$total_c) before the SIGTERM: the drain was not tested mid-job"
coordinator=$(dc ps -q coordinator)
started=$("$engine" inspect --format '{{.State.StartedAt}}' "$coordinator")
"$engine" kill --signal TERM "$coordinator" >/dev/null
draining() { "$mapfw_bin" health --coordinator "127.0.0.1:$MAPFW_GRPC_PORT" --quiet; [ $? -eq 1 ]; }
wait_for 5 "health NOT_SERVING while draining" draining
say "SIGTERM at $done_term/$total_c episodes of job $job_c: the coordinator reports NOT_SERVING while it drains"
# It exits after --drain-ms; the restart policy (unless-stopped) may start it again at once.
exited_or_restarted() {
  [ "$("$engine" inspect --format '{{.State.Running}}' "$coordinator")" = false ] ||
    [ "$("$engine" inspect --format '{{.State.StartedAt}}' "$coordinator")" != "$started" ]
}
wait_for 60 "the coordinator to exit after its drain" exited_or_restarted
exit_code=$("$engine" inspect --format '{{.State.ExitCode}}' "$coordinator")
[ "$exit_code" = 0 ] || fail "the coordinator exited with $exit_code after SIGTERM"
dc up -d --no-build coordinator >"$work/up3.log" 2>&1 || { cat "$work/up3.log"; fail "coordinator restart"; }
wait_for 120 "coordinator SERVING after the restart" healthy
wait_for 600 "job $job_c DONE after the restart" finished "$job_c"
got=$(db_query "SELECT COUNT(*) || ' ' || COUNT(DISTINCT episode_index) FROM episodes WHERE job_id=$job_c")
[ "$got" = "$total_c $total_c" ] || fail "job $job_c after the restart: $got rows, want $total_c"
cli results "$job_a" --format csv -o "$work/service-a-third.csv"
[ "$(sha256sum <"$work/service-a-third.csv" | cut -d' ' -f1)" = "$sha_a" ] || fail "job $job_a's rows changed across the restart"
say "restart after SIGTERM: job $job_c DONE with $total_c/$total_c rows, each once; earlier rows unchanged"

say "PASSED: image $image_mb MB; jobs $job_a ($total_a), $job_b ($total_b), $job_c ($total_c) episodes; 1 SIGKILL, scale 4 -> 6, down/up, SIGTERM drain"
