#!/usr/bin/env bash
# Compares the two stage designers, SCA and direct (docs/METHODS.md), on one stage from the
# base: `isac solve --n N --eta ETA --method M --set uav.energy_j=E` for every N, eta and
# method, then prints a markdown table (objective, CRB at the design estimate and at the true
# target, mean rate, energy, SCA and Ipopt iterations, time) and writes it into
# docs/METHODS.md between the compare_methods markers.
#
#   scripts/compare_methods.sh [--no-build] [--no-docs] [--out DIR]
#
# Environment overrides (defaults in brackets):
#   NS ["25 80 400"]   ETAS ["0 0.5 0.8 1"]   METHODS ["sca direct"]
#   E25 [10000]  E80 [35000]  E400 [110000]  E_OTHER [35000]   stage energy budgets, J
# The budgets sit between the least energy of N waypoints (clarification 6: 5.6, 17.8 and
# 89.2 kJ) and what flying at Vmax throughout costs (14.2, 45.5 and 227 kJ), so the energy
# constraint can bind. (At the default 35 kJ, a 25-waypoint stage cannot bind it.)
#
# Exit code 0 even when a solve reports a solver failure (the table says so); 2 for bad usage.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

build=1
docs=1
out=build/compare_methods
while (( $# )); do
  case "$1" in
    --no-build) build=0 ;;
    --no-docs) docs=0 ;;
    --out) out="$2"; shift ;;
    -h|--help) sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "compare_methods.sh: unknown argument '$1' (try --help)" >&2; exit 2 ;;
  esac
  shift
done

NS=${NS:-"25 80 400"}
ETAS=${ETAS:-"0 0.5 0.8 1"}
METHODS=${METHODS:-"sca direct"}
energy_for() {
  case "$1" in
    25) echo "${E25:-10000}" ;;
    80) echo "${E80:-35000}" ;;
    400) echo "${E400:-110000}" ;;
    *) echo "${E_OTHER:-35000}" ;;
  esac
}

if (( build )); then
  cmake --preset release >/dev/null
  cmake --build --preset release --target isac >/dev/null
fi
isac=build/release/app/isac
[[ -x "$isac" ]] || { echo "compare_methods.sh: $isac not found (build first)" >&2; exit 2; }

mkdir -p "$out"
rm -f "$out"/*.json "$out"/*.log "$out"/runs.tsv
printf 'n\tenergy_j\teta\tmethod\texit\twall_s\tjson\tlog\n' > "$out/runs.tsv"
for n in $NS; do
  e=$(energy_for "$n")
  for eta in $ETAS; do
    for m in $METHODS; do
      json="$out/n${n}_eta${eta}_${m}.json"
      log="$out/n${n}_eta${eta}_${m}.log"
      echo "compare_methods: N=$n eta=$eta $m (E=$e J)" >&2
      t0=$(date +%s.%N)
      rc=0
      "$isac" solve --n "$n" --eta "$eta" --method "$m" --set "uav.energy_j=$e" \
        --out "$json" >"$log" 2>&1 || rc=$?
      t1=$(date +%s.%N)
      wall=$(python3 -c "print(f'{$t1 - $t0:.3f}')")
      printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$n" "$e" "$eta" "$m" "$rc" "$wall" "$json" \
        "$log" >> "$out/runs.tsv"
    done
  done
done

args=("$out/runs.tsv")
(( docs )) && args+=(--update docs/METHODS.md)
python3 scripts/compare_methods.py "${args[@]}"
