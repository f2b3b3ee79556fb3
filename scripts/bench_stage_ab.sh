#!/usr/bin/env bash
# This tree's stage solves against the baseline commit 910c651, side by side in one run:
# bench/ab/ab_stage_bench (both versions of expr/, problems/ and solvers/ linked into one
# program; every case designed by both, alternating which goes first).
#
#   scripts/bench_stage_ab.sh                      build, run the default cases, print the table
#   scripts/bench_stage_ab.sh --sizes 25,80 --seeds 2   other flags go to ab_stage_bench
#   scripts/bench_stage_ab.sh --baseline=REV ...   compare against another commit
#
# ab_stage_bench flags: --methods sca,direct,sca+direct  --families first,mission
# --sizes 25,80,400 (first-stage N)  --seeds S (missions)  --only TEXT  --csv FILE.
# Default: --sizes 25,80,400 --seeds 3 (N = 400 takes tens of seconds per baseline solve).
# The per-case progress goes to stderr, the markdown table to stdout.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

baseline=910c651
args=()
for arg in "$@"; do
  case "$arg" in
    --baseline=*) baseline="${arg#*=}" ;;
    -h|--help) sed -n '2,13p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) args+=("$arg") ;;
  esac
done
[[ ${#args[@]} -eq 0 ]] && args=(--sizes 25,80,400 --seeds 3)

cmake --preset release -DISAC_BENCH_BASELINE="$baseline" >/dev/null
cmake --build build/release -j1 --target ab_stage_bench
echo "== load before the run: $(cut -d' ' -f1-3 /proc/loadavg)"
build/release/bench/ab_stage_bench "${args[@]}"
echo "== load after the run: $(cut -d' ' -f1-3 /proc/loadavg)"
