#!/usr/bin/env bash
# A/B of the reused compiled SCA subproblem (DesignOptions::reuse_compiled_nlp, issue 8's
# left lever), measured side by side in one run: R rounds, each running both sides in an order
# that alternates, medians of wall and CPU (user + sys) time from /usr/bin/time.
#
#   scripts/ab_sca_reuse.sh [--rounds R] [--runs N] [--baseline-binary PATH]
#
#  - bench: `stage_solve_bench --methods sca --families mission --seeds 1 --reuse on|off`
#    (this tree's binary, both sides; reuse off is the path from before the cache).
#  - montecarlo (only with --baseline-binary, an `isac` built from the commit before the
#    cache): `isac montecarlo --runs N --threads 1 --seed 3 --method sca`, this tree's binary
#    against it; runs.csv must be identical but for its solve_s column (checked every round).
# Prints one markdown row per command: medians, the ratios off / on, and exits 0 (2: usage,
# 1: runs.csv differ).
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=5 runs=40 base=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --rounds) rounds="$2"; shift 2 ;;
    --runs) runs="$2"; shift 2 ;;
    --baseline-binary) base="$2"; shift 2 ;;
    *) echo "usage: $0 [--rounds R] [--runs N] [--baseline-binary PATH]" >&2; exit 2 ;;
  esac
done
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || { echo "--rounds: '$rounds' is not a positive integer" >&2; exit 2; }
[[ "$runs" =~ ^[1-9][0-9]*$ ]] || { echo "--runs: '$runs' is not a positive integer" >&2; exit 2; }
[[ -z "$base" || -x "$base" ]] || { echo "--baseline-binary: '$base' is not an executable" >&2; exit 2; }
bench=build/release/bench/stage_solve_bench isac=build/release/app/isac
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# timed NAME CMD...: appends "wall cpu" to $tmp/NAME.
timed() {
  local name="$1"; shift
  /usr/bin/time -f "%e %U %S" -o "$tmp/t" "$@" > /dev/null 2> "$tmp/stderr" || { cat "$tmp/stderr" >&2; exit 1; }
  awk '{ printf "%s %.2f\n", $1, $2 + $3 }' "$tmp/t" >> "$tmp/$name"
}
median() { sort -n | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

for ((r = 0; r < rounds; ++r)); do
  sides=(on off)
  (( r % 2 )) && sides=(off on)
  for s in "${sides[@]}"; do
    timed "bench_$s" "$bench" --methods sca --families mission --seeds 1 --reuse "$s"
  done
  if [[ -n "$base" ]]; then
    for s in "${sides[@]}"; do
      # This tree's binary runs the greedy stage horizon, the only one the baseline knows.
      bin=("$isac" --set design.horizon=stage); [[ "$s" == off ]] && bin=("$base")
      timed "mc_$s" "${bin[0]}" montecarlo --runs "$runs" --threads 1 --seed 3 --method sca \
        "${bin[@]:1}" --out "$tmp/out_$s"
    done
    col=$(head -1 "$tmp/out_on/runs.csv" | tr ',' '\n' | grep -n '^solve_s$' | cut -d: -f1)
    if ! cmp -s <(cut -d, -f"$col" --complement "$tmp/out_on/runs.csv") \
                <(cut -d, -f"$col" --complement "$tmp/out_off/runs.csv"); then
      echo "runs.csv differ between the two binaries (round $r)" >&2; exit 1
    fi
  fi
done

echo "| command | rounds | wall on (s) | wall off (s) | wall off/on | CPU on (s) | CPU off (s) | CPU off/on |"
echo "|---|---|---|---|---|---|---|---|"
row() {
  local name="$1" label="$2"
  local won woff con coff
  won=$(cut -d' ' -f1 "$tmp/${name}_on" | median); woff=$(cut -d' ' -f1 "$tmp/${name}_off" | median)
  con=$(cut -d' ' -f2 "$tmp/${name}_on" | median); coff=$(cut -d' ' -f2 "$tmp/${name}_off" | median)
  awk -v l="$label" -v r="$rounds" -v a="$won" -v b="$woff" -v c="$con" -v d="$coff" \
    'BEGIN { printf "| %s | %d | %.2f | %.2f | %.3f | %.2f | %.2f | %.3f |\n", l, r, a, b, b / a, c, d, d / c }'
}
row bench "stage_solve_bench --methods sca --families mission --seeds 1"
[[ -n "$base" ]] && row mc "isac montecarlo --runs $runs --threads 1 --seed 3 --method sca (off: baseline binary)"
[[ -n "$base" ]] && echo "runs.csv identical but for solve_s in every round"
exit 0
