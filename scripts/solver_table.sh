#!/usr/bin/env bash
# The NLP solvers on one stage problem (docs/SOLVERS.md): `isac solve --n N --method M
# --solver S --set design.starts=straight --certify` for every solver S, then a markdown table
# of the outcome, the objective, the certificate's verdict and numbers, iterations and time.
#
#   scripts/solver_table.sh [--n N] [--method direct|sca|sca+direct] [--out DIR]
#
# Environment override: SOLVERS ["ipopt ipopt-lbfgs nlopt-slsqp nlopt-auglag"] (nlopt-mma
# and nlopt-ccsaq take minutes here: see docs/SOLVERS.md). Needs a built build/release.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

n=25
method=direct
out=build/solver_table
while (( $# )); do
  case "$1" in
    --n) n="$2"; shift ;;
    --method) method="$2"; shift ;;
    --out) out="$2"; shift ;;
    -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "solver_table.sh: unknown argument '$1' (try --help)" >&2; exit 2 ;;
  esac
  shift
done
read -r -a solvers <<< "${SOLVERS:-ipopt ipopt-lbfgs nlopt-slsqp nlopt-auglag}"
mkdir -p "$out"
for s in "${solvers[@]}"; do
  # Exit 3 (solver failure) still writes the result; the table says so.
  build/release/app/isac solve --n "$n" --method "$method" --solver "$s" \
    --set design.starts=straight --certify --out "$out/$s.json" > /dev/null 2>&1 || true
done
python3 - "$out" "${solvers[@]}" <<'PY'
import json, sys
out, solvers = sys.argv[1], sys.argv[2:]
print("| solver | status | objective J | verdict | stationarity | min reduced eigenvalue | inner iterations | solve s |")
print("|---|---|---|---|---|---|---|---|")
for s in solvers:
    try:
        r = json.load(open(f"{out}/{s}.json"))
    except OSError:
        print(f"| {s} | no result | | | | | | |")
        continue
    st, c = r["stages"][0], r["certificate"]
    eig = c["min_reduced_eigenvalue"]
    print(f"| {s} | {st['status'][:60]} | {st['objective_history'][-1]:.6g} | {c['verdict']} | "
          f"{c['stationarity']:.2g} | {'-' if eig is None else f'{eig:.3g}'} | "
          f"{st['inner_iterations']} | {st['solve_s']:.2f} |")
PY
