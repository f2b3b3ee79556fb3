#!/usr/bin/env bash
# Wall time and failures of this tree's `isac` against a build of the baseline commit
# (default 910c651, the state issue 8 measured), measured side by side in one run on this
# machine: each command runs with both binaries, alternating which goes first, R rounds.
#
#   scripts/compare_baseline.sh [--baseline REV] [--rounds R] [--no-build]
#
# Commands (the issue's): `isac montecarlo --runs 40 --threads 2 --seed S` with `sca` and with
# `--method direct`, S = 3 (the issue's seed) and 1..5 (the issue's acceptance seeds). The
# baseline is built (release, isac only) in build/baseline-REV from `git archive REV`.
# Prints a markdown table: median wall time of each binary, the ratio base / new, the solver
# failures each reported and its mean CRB and rate. Exit code 0; 2 for bad usage.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

baseline=910c651
rounds=1
build=1
while (( $# )); do
  case "$1" in
    --baseline) baseline="$2"; shift ;;
    --rounds) rounds="$2"; shift ;;
    --no-build) build=0 ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "compare_baseline.sh: unknown argument '$1' (try --help)" >&2; exit 2 ;;
  esac
  shift
done
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || { echo "compare_baseline.sh: --rounds takes a positive integer, not '$rounds'" >&2; exit 2; }

base_src=build/baseline-$baseline
new=build/release/app/isac
base=$base_src/build/app/isac
if (( build )); then
  scripts/install-deps.sh
  cmake --preset release >/dev/null
  cmake --build build/release -j2 --target isac
  if [[ ! -x "$base" ]]; then
    mkdir -p "$base_src"
    git archive --format=tar "$baseline" | tar -x -C "$base_src"
    cmake -S "$base_src" -B "$base_src/build" -DCMAKE_BUILD_TYPE=Release -DISAC_BUILD_TESTS=OFF \
      -DISAC_BUILD_BENCH=OFF -DISAC_BUILD_EXAMPLES=OFF >/dev/null
    cmake --build "$base_src/build" -j2 --target isac
  fi
fi

out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# run BIN LABEL ARGS...: appends "label seconds failures crb rate" to $out/LABEL.txt
run() {
  local bin=$1 tag=$2; shift 2
  local t0 t1 line
  t0=$(date +%s.%N)
  "$bin" montecarlo --quiet --out "$out/mc" "$@" >"$out/last.txt" 2>&1 || true
  t1=$(date +%s.%N)
  line=$(grep " runs of " "$out/last.txt" | tail -1)
  python3 - "$t0" "$t1" "$line" >>"$out/$tag.txt" <<'EOF'
import re, sys
t0, t1, line = float(sys.argv[1]), float(sys.argv[2]), sys.argv[3]
fail = re.search(r"(\d+) solver failures", line)
crb = re.search(r"mean CRB ([0-9.eE+-]+)", line)
rate = re.search(r"mean rate ([0-9.eE+-]+)", line)
print(f"{t1 - t0:.3f} {fail.group(1) if fail else '?'} {crb.group(1) if crb else '?'} "
      f"{rate.group(1) if rate else '?'}")
EOF
}

cases=()
for method in sca direct; do
  for seed in 3 1 2 4 5; do cases+=("$method:$seed"); done
done

echo "== load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for c in "${cases[@]}"; do
  method=${c%%:*} seed=${c##*:}
  args=(--runs 40 --threads 2 --seed "$seed" --method "$method")
  for (( r = 0; r < rounds; ++r )); do
    if (( r % 2 == 0 )); then
      run "$base" "base-$method-$seed" "${args[@]}"; run "$new" "new-$method-$seed" "${args[@]}"
    else
      run "$new" "new-$method-$seed" "${args[@]}"; run "$base" "base-$method-$seed" "${args[@]}"
    fi
  done
done
echo "== load after: $(cut -d' ' -f1-3 /proc/loadavg)"

python3 - "$out" "$baseline" "${cases[@]}" <<'EOF'
import statistics, sys
out, baseline, cases = sys.argv[1], sys.argv[2], sys.argv[3:]
def rows(tag):
    return [l.split() for l in open(f"{out}/{tag}.txt")]
print(f"| command (montecarlo --runs 40 --threads 2) | {baseline} wall (s) | new wall (s) | "
      f"{baseline} / new | failures {baseline} | failures new | mean CRB {baseline} / new (m^2) | "
      f"mean rate {baseline} / new (Mbit/s) |")
print("|---|---|---|---|---|---|---|---|")
tb = tn = 0.0
for c in cases:
    method, seed = c.split(":")
    b, n = rows(f"base-{method}-{seed}"), rows(f"new-{method}-{seed}")
    wb = statistics.median(float(r[0]) for r in b)
    wn = statistics.median(float(r[0]) for r in n)
    tb, tn = tb + wb, tn + wn
    mb = lambda r, i: r[-1][i]
    rate = lambda x: f"{float(x) / 1e6:.4f}" if x != "?" else "?"
    print(f"| --method {method} --seed {seed} | {wb:.2f} | {wn:.2f} | {wb / wn:.1f}x | "
          f"{mb(b, 1)} | {mb(n, 1)} | {mb(b, 2)} / {mb(n, 2)} | {rate(mb(b, 3))} / {rate(mb(n, 3))} |")
print(f"| all | {tb:.2f} | {tn:.2f} | {tb / tn:.1f}x | | | | |")
EOF
