#!/usr/bin/env bash
# This tree against the baseline commit 910c651, measured side by side in one run:
# bench/ab/ab_bench (both versions of expr/ and problems/ linked into one program).
#
#   scripts/bench_ab.sh                  build, run (9 interleaved repetitions), print the table
#   scripts/bench_ab.sh --callgrind      also count machine instructions per call (valgrind)
#   scripts/bench_ab.sh --json=FILE      print the table of an earlier run's JSON (no build, no run)
#   scripts/bench_ab.sh --baseline=REV   compare against another commit
#
# Method (docs/PERFORMANCE.md, "Against 910c651"): Google Benchmark, repetitions of all
# benchmarks randomly interleaved, per-thread CPU time, median of the repetitions; every ratio
# new / base compares two benchmarks of the same run, with the range [Q1(a)/Q3(b), Q3(a)/Q1(b)].
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

repetitions=9
baseline=910c651
json=""
callgrind=0
for arg in "$@"; do
  case "$arg" in
    --repetitions=*) repetitions="${arg#*=}" ;;
    --baseline=*) baseline="${arg#*=}" ;;
    --json=*) json="${arg#*=}" ;;
    --callgrind) callgrind=1 ;;
    -h|--help) sed -n '2,12p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "scripts/bench_ab.sh: unknown argument '$arg' (try --help)" >&2; exit 2 ;;
  esac
done

bin=build/release/bench/ab_bench
if [[ -z "$json" ]]; then
  cmake --preset release -DISAC_BENCH_BASELINE="$baseline" >/dev/null
  cmake --build build/release -j1 --target ab_bench
  json=build/release/ab_bench.json
  echo "== load before the run: $(cut -d' ' -f1-3 /proc/loadavg)"
  "$bin" --benchmark_repetitions="$repetitions" --benchmark_min_time=0.1 \
    --benchmark_enable_random_interleaving=true --benchmark_display_aggregates_only=true \
    --benchmark_out="$json" --benchmark_out_format=json
  echo "== load after the run: $(cut -d' ' -f1-3 /proc/loadavg)"
fi

python3 - "$json" <<'PY'
import json, statistics, sys
data = json.load(open(sys.argv[1]))
scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}
runs, counters = {}, {}
for b in data["benchmarks"]:
    if b.get("run_type") != "iteration":
        continue
    name = "/".join(b["run_name"].split("/")[:3])
    runs.setdefault(name, []).append(b["cpu_time"] * scale[b["time_unit"]])
    if "instructions" in b:
        counters[name] = b["instructions"]
def med(n): return statistics.median(runs[n])
def quart(n):
    q = statistics.quantiles(runs[n], n=4) if len(runs[n]) >= 4 else None
    return (q[0], q[2]) if q else None
def fmt(ns):
    for unit, s in (("s", 1e9), ("ms", 1e6), ("us", 1e3)):
        if ns >= s: return f"{ns / s:.3g} {unit}"
    return f"{ns:.3g} ns"
ctx = data.get("context", {})
print(f"\nab_bench, {ctx.get('date', '')}, load {ctx.get('load_avg', '?')}; per-thread CPU time, "
      f"median of {max(len(v) for v in runs.values())} interleaved repetitions")
print("\n| quantity | N | new | base (910c651) | new / base [range] | instructions new / base |")
print("|---|---|---|---|---|---|")
for q in ("f", "grad", "hess", "setup", "setup_hess_diff", "setup_hess_compile"):
    for n in (80, 400):
        a, b = f"{q}/new/{n}", f"{q}/base/{n}"
        if a not in runs or b not in runs: continue
        r = med(a) / med(b)
        qa, qb = quart(a), quart(b)
        rng = f" [{qa[0] / qb[1]:.3g}-{qa[1] / qb[0]:.3g}]" if qa and qb else ""
        ins = f"{counters[a]:.0f} / {counters[b]:.0f}" if a in counters else ""
        print(f"| {q} | {n} | {fmt(med(a))} | {fmt(med(b))} | {r:.3g}{rng} | {ins} |")
PY

if [[ "$callgrind" == 1 ]]; then
  echo
  echo "callgrind: machine instructions per call (Ir inside profile_loop)"
  for k in hess/new/80 hess/base/80 hess/new/400 hess/base/400 \
           setup/new/80 setup/base/80 setup/new/400 setup/base/400; do
    case "$k" in hess/*) iters=20 ;; *) iters=1 ;; esac
    out=$(mktemp)
    valgrind --tool=callgrind --callgrind-out-file="$out" --toggle-collect='*profile_loop*' \
      "$bin" --profile="$k" --profile_iterations="$iters" >/dev/null 2>&1
    ir=$(callgrind_annotate "$out" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",", "", $1); print $1}')
    rm -f "$out"
    echo "  $k: $(python3 -c "print(f'{$ir / $iters:,.0f}')")"
  done
fi
