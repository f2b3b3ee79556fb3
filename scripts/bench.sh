#!/usr/bin/env bash
# Build the release preset, run bench/objective_bench once and print its table of ratios.
#
#   scripts/bench.sh                      build, run (9 interleaved repetitions), print the table
#   scripts/bench.sh --repetitions=5 --min-time=0.2
#   scripts/bench.sh --json=FILE          print the table of an earlier run's JSON (no build, no run)
#   scripts/bench.sh --filter=REGEX       pass a --benchmark_filter (the table shows what ran)
#
# Method (see docs/PERFORMANCE.md): every ratio compares two benchmarks of the same run. The
# repetitions of all benchmarks are randomly interleaved (--benchmark_enable_random_interleaving),
# so a burst of load from other processes on this shared 2-core machine hits every method alike;
# times are per-thread CPU times (time spent descheduled does not count), the median over the
# repetitions. The range [lo-hi] after a ratio is what the interquartile ranges of the two
# times allow: [Q1(a) / Q3(b), Q3(a) / Q1(b)].
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

repetitions=9
min_time=0.1
json=""
filter=""
for arg in "$@"; do
  case "$arg" in
    --repetitions=*) repetitions="${arg#*=}" ;;
    --min-time=*) min_time="${arg#*=}" ;;
    --json=*) json="${arg#*=}" ;;
    --filter=*) filter="${arg#*=}" ;;
    -h|--help)
      sed -n '2,14p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
      exit 0 ;;
    *)
      echo "scripts/bench.sh: unknown argument '$arg' (try --help)" >&2
      exit 2 ;;
  esac
done

if [[ -z "$json" ]]; then
  cmake --preset release >/dev/null
  cmake --build build/release -j2 --target objective_bench
  json=build/release/objective_bench.json
  args=(--benchmark_repetitions="$repetitions" --benchmark_min_time="$min_time"
        --benchmark_enable_random_interleaving=true
        --benchmark_display_aggregates_only=true
        --benchmark_out="$json" --benchmark_out_format=json)
  [[ -n "$filter" ]] && args+=(--benchmark_filter="$filter")
  echo "== load before the run: $(cut -d' ' -f1-3 /proc/loadavg)"
  build/release/bench/objective_bench "${args[@]}"
  echo "== load after the run: $(cut -d' ' -f1-3 /proc/loadavg)"
fi

python3 - "$json" <<'PY'
import json, statistics, sys

with open(sys.argv[1]) as f:
    data = json.load(f)
scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}

# name -> list of per-repetition CPU times (ns), in repetition order; and counters.
runs, counters = {}, {}
for b in data["benchmarks"]:
    if b.get("run_type") != "iteration":
        continue
    # "<quantity>/<method>/<N>", without the "/iterations:1/repeats:3" of one-shot set-ups
    name = "/".join(b["run_name"].split("/")[:3])
    runs.setdefault(name, {})[b.get("repetition_index", 0)] = b["cpu_time"] * scale[b["time_unit"]]
    for key in ("instructions", "nnz", "colours"):
        if key in b:
            counters.setdefault(name, {})[key] = b[key]
runs = {k: [v[i] for i in sorted(v)] for k, v in runs.items()}

def t(name):
    return statistics.median(runs[name]) if name in runs else None

def quartiles(name):
    v = runs[name]
    if len(v) < 4:
        return None
    q = statistics.quantiles(v, n=4)
    return q[0], q[2]

def ratio(a, b):
    """Ratio of the medians, and the range the interquartile ranges allow:
    [Q1(a) / Q3(b), Q3(a) / Q1(b)] (repetitions are interleaved at random, so pairing
    repetition i of a with repetition i of b would mean nothing)."""
    if a not in runs or b not in runs:
        return None
    qa, qb = quartiles(a), quartiles(b)
    spread = (qa[0] / qb[1], qa[1] / qb[0]) if qa and qb else None
    return t(a) / t(b), spread

def fmt_time(ns):
    if ns is None:
        return "-"
    for unit, s in (("s", 1e9), ("ms", 1e6), ("us", 1e3)):
        if ns >= s:
            return f"{ns / s:.3g} {unit}"
    return f"{ns:.3g} ns"

def fmt_ratio(r):
    if r is None:
        return "-"
    value, spread = r
    text = f"{value:.3g}"
    if spread:
        text += f" [{spread[0]:.3g}-{spread[1]:.3g}]"
    return text

sizes = sorted({int(n.rsplit("/", 1)[1]) for n in runs})
ctx = data.get("context", {})
print()
print(f"objective_bench, {ctx.get('date', '')}: {ctx.get('num_cpus', '?')} CPUs at "
      f"{ctx.get('mhz_per_cpu', '?')} MHz, load {ctx.get('load_avg', '?')}; per-thread CPU time, "
      f"median of {max(len(v) for v in runs.values())} interleaved repetitions")

print("\nTimes (median CPU time per call)")
methods = ["project", "jit", "hand", "eigen", "adolc"]
header = "| quantity | N | " + " | ".join(methods) + " |"
print(header)
print("|" + "---|" * (2 + len(methods)))
for q in ("f", "grad", "hess"):
    for n in sizes:
        cells = [fmt_time(t(f"{q}/{m}/{n}")) for m in methods]
        print(f"| {q} | {n} | " + " | ".join(cells) + " |")

print("\nRatios (same run; ratio of medians [Q1/Q3 - Q3/Q1 range])")
print("| ratio | " + " | ".join(f"N = {n}" for n in sizes) + " | target | met |")
print("|---|" + "---|" * len(sizes) + "---|---|")

def row(label, a, b, target=None, target_sizes=None):
    cells, met = [], []
    for n in sizes:
        r = ratio(a.format(n=n), b.format(n=n))
        cells.append(fmt_ratio(r))
        if target is not None and r is not None and (target_sizes is None or n in target_sizes):
            met.append(r[0] <= target)
    if target is None:
        tgt, ok = "", ""
    else:
        tgt = f"<= {target:g}" + (f" (N = {', '.join(map(str, target_sizes))})" if target_sizes else "")
        ok = "-" if not met else ("yes" if all(met) else "NO")
    print(f"| {label} | " + " | ".join(cells) + f" | {tgt} | {ok} |")

row("project grad / project f", "grad/project/{n}", "f/project/{n}", 3.0)
row("project grad / hand grad", "grad/project/{n}", "grad/hand/{n}", 1.5)
row("project jit grad / hand grad", "grad/jit/{n}", "grad/hand/{n}", 1.5)
row("project jit grad / project jit f", "grad/jit/{n}", "f/jit/{n}", 3.0)
row("project jit hess / ADOL-C hess", "hess/jit/{n}", "hess/adolc/{n}", 1.0, [400])
row("project hess / ADOL-C hess", "hess/project/{n}", "hess/adolc/{n}", 1.0, [400])
row("project f / hand f", "f/project/{n}", "f/hand/{n}")
row("hand grad / hand f", "grad/hand/{n}", "f/hand/{n}")
row("ADOL-C grad / ADOL-C f", "grad/adolc/{n}", "f/adolc/{n}")
row("ADOL-C f / project f", "f/adolc/{n}", "f/project/{n}")
row("ADOL-C grad / project grad", "grad/adolc/{n}", "grad/project/{n}")
row("Eigen grad / project grad", "grad/eigen/{n}", "grad/project/{n}")
row("Eigen hess / project hess", "hess/eigen/{n}", "hess/project/{n}")
row("project hess / project grad", "hess/project/{n}", "grad/project/{n}")

print("\nCompiled functions of the project (instructions, and CPU time per instruction)")
print("| function | N | instructions | ns / instruction |")
print("|---|---|---|---|")
for q in ("f", "grad", "hess"):
    for n in sizes:
        name = f"{q}/project/{n}"
        if name in counters and name in runs:
            k = counters[name]["instructions"]
            extra = f" (nnz {counters[name]['nnz']:.0f})" if "nnz" in counters[name] else ""
            print(f"| {q} | {n} | {k:.0f}{extra} | {t(name) / k:.2f} |")

print("\nOne-time set-up (median CPU time; N = 400 heavy parts: 3 runs, ADOL-C: 1 run)")
print("| step | " + " | ".join(f"N = {n}" for n in sizes) + " |")
print("|---|" + "---|" * len(sizes))
for label, key in (("project: build graphs + CompiledNlp (all)", "setup/project"),
                   ("  building the stage graphs (MultiUavStageNlp)", "setup_build/project"),
                   ("  CompiledNlp without Hessian", "setup_nohess/project"),
                   ("  Hessian: symbolic differentiation", "setup_hess_diff/project"),
                   ("  Hessian: compilation", "setup_hess_compile/project"),
                   ("ADOL-C: taping + hess_pat + colouring", "setup/adolc"),
                   ("  taping f and the Lagrangian", "setup_tape/adolc")):
    print(f"| {label} | " + " | ".join(fmt_time(t(f"{key}/{n}")) for n in sizes) + " |")
PY
