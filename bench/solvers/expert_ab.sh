#!/usr/bin/env bash
# Old binary against new binary on the same counted (reproducible) expert runs:
# the CPU seconds of each, their ratio, and whether the outputs are
# byte-identical (dataset shards by sha256; solve plans without their
# comp_time= line). For changes to the solver that must not change what it
# computes, only how fast.
#
#   bench/solvers/expert_ab.sh OLD_MAPFW NEW_MAPFW [REPEATS]
#
# Copy the old binary aside (cp build/app/mapfw /tmp/mapfw.old) before the change.
# The two binaries alternate, so a loaded machine slows both alike.
set -euo pipefail
old=${1:?usage: expert_ab.sh OLD_MAPFW NEW_MAPFW [REPEATS]}
new=${2:?usage: expert_ab.sh OLD_MAPFW NEW_MAPFW [REPEATS]}
repeats=${3:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# CPU seconds (user + system) of one command.
cpu() { /usr/bin/time -f '%U %S' -o "$work/time" "$@" >/dev/null 2>&1; awk '{print $1 + $2}' "$work/time"; }

gen_args=(dataset generate --count 2 --expert-iterations 20000 --time-limit-ms 100000)
solve_args=(solve --family random --agents 32 --max-iterations 20000 --time-limit-ms 100000)
identical=yes
for which in old new; do : >"$work/$which.cpu"; done
for r in $(seq 1 "$repeats"); do
  for which in old new; do
    bin=${!which}
    rm -rf "$work/$which-data"
    total=$(cpu "$bin" "${gen_args[@]}" --out "$work/$which-data")
    for seed in 0 1 2 3; do
      total=$(awk -v a="$total" -v b="$(cpu "$bin" "${solve_args[@]}" --seed "$seed" --out "$work/$which-$seed.plan")" \
        'BEGIN{print a + b}')
      grep -v '^comp_time=' "$work/$which-$seed.plan" >"$work/$which-$seed.cmp"
    done
    echo "$total" >>"$work/$which.cpu"
    printf 'repeat %d %s: %.2f CPU-s\n' "$r" "$which" "$total"
  done
  cmp -s <(cat "$work"/old-data/shard-*.mapfw | sha256sum) <(cat "$work"/new-data/shard-*.mapfw | sha256sum) ||
    identical=no
  for seed in 0 1 2 3; do cmp -s "$work/old-$seed.cmp" "$work/new-$seed.cmp" || identical=no; done
done
echo "shards sha256: $(cat "$work"/new-data/shard-*.mapfw | sha256sum | cut -d' ' -f1)"
median() { sort -g "$1" | awk '{v[NR]=$1} END{print (NR % 2) ? v[(NR+1)/2] : (v[NR/2] + v[NR/2+1]) / 2}'; }
o=$(median "$work/old.cpu") n=$(median "$work/new.cpu")
awk -v o="$o" -v n="$n" -v id="$identical" \
  'BEGIN{printf "median CPU-s old %.2f new %.2f, new/old %.3f (old/new %.2fx); outputs identical: %s\n", o, n, n/o, o/n, id}'
[ "$identical" = yes ]
