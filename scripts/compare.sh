#!/usr/bin/env bash
# The solver comparison of docs/SOLVERS.md: `isac compare` over the whole problem set (19
# Hock-Schittkowski problems, the stage NLP at N = 25, 80, 400 and eta = 0.2, 0.5, 0.8), every
# solver of the build and the SCA method, 2 starts each, 10 s and 3000 evaluations per solve;
# then the markdown tables of docs/SOLVERS.md from compare.csv.
#
#   scripts/compare.sh [--out DIR] [-- extra isac compare flags]
#
# Takes about 20 minutes on the shared 2-core machine (MMA and CCSAQ use their 10 s on every
# stage problem). Needs a built build/release. Writes DIR/compare.csv, profiles.csv,
# profiles.png and DIR/tables.md (default DIR: results/compare).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

out=results/compare
extra=()
while (( $# )); do
  case "$1" in
    --out) out="$2"; shift ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "compare.sh: unknown argument '$1' (try --help)" >&2; exit 2 ;;
  esac
  shift
done
build/release/app/isac compare --starts 2 --time-limit 10 --max-evaluations 3000 \
  --out "$out" --quiet ${extra[@]+"${extra[@]}"}
python3 - "$out/compare.csv" > "$out/tables.md" <<'EOF'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
def med(v):
    return f"{statistics.median(v):.3g}" if v else "-"
for family in dict.fromkeys(r["family"] for r in rows):
    print(f"\n{family} problems: solves, solved (certified, and f* reached where published), "
          "own success, median time and evaluations of the solved ones\n")
    print("| solver | solves | solved | own success | success but not solved | median wall s (solved) | median evaluations (solved) |")
    print("|---|---|---|---|---|---|---|")
    for solver in dict.fromkeys(r["solver"] for r in rows if r["family"] == family):
        rs = [r for r in rows if r["family"] == family and r["solver"] == solver]
        solved = [r for r in rs if r["solved"] == "true"]
        own = [r for r in rs if r["success"] == "true"]
        false_success = [r for r in own if r["solved"] != "true"]
        print(f"| {solver} | {len(rs)} | {len(solved)} | {len(own)} | {len(false_success)} | "
              f"{med([float(r['wall_s']) for r in solved])} | "
              f"{med([float(r['evaluations']) for r in solved])} |")
EOF
cat "$out/tables.md"
echo "results in $out/"
