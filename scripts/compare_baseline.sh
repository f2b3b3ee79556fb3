#!/usr/bin/env bash
# Wall time and failures of this tree's `isac` against a build of the baseline commit
# (default 910c651, the state issue 8 measured), measured side by side in one run on this
# machine: each command runs with both binaries, alternating which goes first, R rounds.
#
#   scripts/compare_baseline.sh [--baseline REV] [--baseline-binary PATH] [--rounds R]
#                               [--seeds 3,1,2,4,5] [--methods sca,direct] [--no-build]
#
# Commands (the issue's): `isac montecarlo --runs 40 --threads 2 --seed S` with `sca` and with
# `--method direct`, S = 3 (the issue's seed) and 1..5 (the issue's acceptance seeds). The
# baseline is built (release, isac only) in build/baseline-REV from `git archive REV`, unless
# --baseline-binary names an `isac` built from it already. Prints a markdown table: median
# wall time of each binary, the ratio base / new, the solver failures each reported, its mean
# CRB and rate, and the mission objective J = eta CRB - (1 - eta) Rbar / B of those means
# (paper scaling, the approach's eta; lower is better). Exit code 0; 2 for bad usage.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

baseline=910c651
base_binary=""
rounds=1
build=1
seeds="3,1,2,4,5"
methods="sca,direct"
while (( $# )); do
  case "$1" in
    --baseline) baseline="$2"; shift ;;
    --baseline-binary) base_binary="$2"; shift ;;
    --rounds) rounds="$2"; shift ;;
    --seeds) seeds="$2"; shift ;;
    --methods) methods="$2"; shift ;;
    --no-build) build=0 ;;
    -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "compare_baseline.sh: unknown argument '$1' (try --help)" >&2; exit 2 ;;
  esac
  shift
done
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || { echo "compare_baseline.sh: --rounds takes a positive integer, not '$rounds'" >&2; exit 2; }
[[ "$seeds" =~ ^[0-9]+(,[0-9]+)*$ ]] || { echo "compare_baseline.sh: --seeds takes comma-separated integers, not '$seeds'" >&2; exit 2; }
[[ "$methods" =~ ^(sca|direct|sca\+direct)(,(sca|direct|sca\+direct))*$ ]] || { echo "compare_baseline.sh: --methods takes sca, direct or sca+direct, comma-separated, not '$methods'" >&2; exit 2; }
if [[ -n "$base_binary" && ! -x "$base_binary" ]]; then
  echo "compare_baseline.sh: --baseline-binary '$base_binary' is not an executable file" >&2; exit 2
fi

base_src=build/baseline-$baseline
new=build/release/app/isac
base=${base_binary:-$base_src/build/app/isac}
if (( build )); then
  scripts/install-deps.sh
  cmake --preset release >/dev/null
  cmake --build build/release -j2 --target isac
  if [[ -z "$base_binary" && ! -x "$base" ]]; then
    mkdir -p "$base_src"
    git archive --format=tar "$baseline" | tar -x -C "$base_src"
    cmake -S "$base_src" -B "$base_src/build" -DCMAKE_BUILD_TYPE=Release -DISAC_BUILD_TESTS=OFF \
      -DISAC_BUILD_BENCH=OFF -DISAC_BUILD_EXAMPLES=OFF >/dev/null
    cmake --build "$base_src/build" -j2 --target isac
  fi
fi

out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# run BIN LABEL ARGS...: appends "seconds failures crb rate J" to $out/LABEL.txt
run() {
  local bin=$1 tag=$2; shift 2
  local t0 t1
  rm -rf "$out/mc"
  t0=$(date +%s.%N)
  "$bin" montecarlo --quiet --out "$out/mc" "$@" >"$out/last.txt" 2>&1 || true
  t1=$(date +%s.%N)
  python3 - "$t0" "$t1" "$out/mc/summary.json" >>"$out/$tag.txt" <<'PY'
import json, sys
t0, t1, path = float(sys.argv[1]), float(sys.argv[2]), sys.argv[3]
try:
    s = json.load(open(path))
    eta, b = s["eta"], s["scenario"]["channel"]["bandwidth_hz"]
    crb, rate = s["crb_m2_mean"], s["rate_avg_bps_mean"]
    j = eta * crb - (1 - eta) * rate / b
    print(f"{t1 - t0:.3f} {s['solver_failures']} {crb:.6g} {rate:.7g} {j:.6f}")
except (OSError, KeyError, TypeError, ValueError):
    print(f"{t1 - t0:.3f} ? ? ? ?")
PY
}

cases=()
IFS=, read -r -a method_list <<<"$methods"
IFS=, read -r -a seed_list <<<"$seeds"
for method in "${method_list[@]}"; do
  for seed in "${seed_list[@]}"; do cases+=("$method:$seed"); done
done

echo "== load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for c in "${cases[@]}"; do
  method=${c%%:*} seed=${c##*:}
  args=(--runs 40 --threads 2 --seed "$seed" --method "$method")
  # A baseline from before design.horizon knows only the greedy stage horizon; this tree's
  # default is the mission horizon (issue 21 item 1): both run the stage horizon, the baseline
  # by saying so when it knows the key.
  greedy=(--set design.horizon=stage)
  base_greedy=()
  "$base" keys | grep -q '^design\.horizon ' && base_greedy=("${greedy[@]}")
  for (( r = 0; r < rounds; ++r )); do
    if (( r % 2 == 0 )); then
      run "$base" "base-$method-$seed" "${args[@]}" "${base_greedy[@]}"; run "$new" "new-$method-$seed" "${args[@]}" "${greedy[@]}"
    else
      run "$new" "new-$method-$seed" "${args[@]}" "${greedy[@]}"; run "$base" "base-$method-$seed" "${args[@]}" "${base_greedy[@]}"
    fi
  done
done
echo "== load after: $(cut -d' ' -f1-3 /proc/loadavg)"

python3 - "$out" "$baseline" "${cases[@]}" <<'PY'
import statistics, sys
out, baseline, cases = sys.argv[1], sys.argv[2], sys.argv[3:]
def rows(tag):
    return [l.split() for l in open(f"{out}/{tag}.txt")]
print(f"| command (montecarlo --runs 40 --threads 2) | {baseline} wall (s) | new wall (s) | "
      f"{baseline} / new | failures {baseline} | failures new | mean CRB {baseline} / new (m^2) | "
      f"mean rate {baseline} / new (Mbit/s) | J {baseline} / new |")
print("|---|---|---|---|---|---|---|---|---|")
tb = tn = 0.0
for c in cases:
    method, seed = c.split(":")
    b, n = rows(f"base-{method}-{seed}"), rows(f"new-{method}-{seed}")
    wb = statistics.median(float(r[0]) for r in b)
    wn = statistics.median(float(r[0]) for r in n)
    tb, tn = tb + wb, tn + wn
    last = lambda r, i: r[-1][i]
    rate = lambda x: f"{float(x) / 1e6:.4f}" if x != "?" else "?"
    print(f"| --method {method} --seed {seed} | {wb:.2f} | {wn:.2f} | {wb / wn:.1f}x | "
          f"{last(b, 1)} | {last(n, 1)} | {last(b, 2)} / {last(n, 2)} | "
          f"{rate(last(b, 3))} / {rate(last(n, 3))} | {last(b, 4)} / {last(n, 4)} |")
print(f"| all | {tb:.2f} | {tn:.2f} | {tb / tn:.1f}x | | | | | |")
PY
