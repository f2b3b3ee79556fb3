#!/usr/bin/env bash
# A test against a real Slurm: starts a single-node cluster on localhost in a temporary folder
# (scripts/slurm_local.sh: munged, slurmctld, slurmd; all stopped on exit), runs a small sweep
# as a job array of 3 shards plus a merge job (scripts/slurm_job.sh, afterok), and compares the
# merged sweep.csv with a local `isac sweep` of the same points (all columns but the wall time
# solve_s_mean). Then `reproduce.py --slurm` of a reduced Fig. 5 against the same run done
# locally: fig5.csv without wall times, and the report's claims and robust checks.
#
#   scripts/test_slurm.sh [--isac PATH] [--no-reproduce]
#
# Installs Debian's slurm-wlm and munge if missing (they are not in scripts/install-deps.sh:
# only this test needs them). Exit 0: the merged results match; 1: a mismatch or a failure.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root=$PWD

isac=$root/build/release/app/isac
reproduce=1
while (($#)); do
  case "$1" in
    --isac) isac=$(realpath "$2"); shift 2 ;;
    --no-reproduce) reproduce=0; shift ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "test_slurm: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ -x "$isac" ]] || { echo "test_slurm: $isac not found (build it first)" >&2; exit 2; }

source scripts/slurm_local.sh
slurm_local_install

tmp=$(mktemp -d "${TMPDIR:-/tmp}/isac-slurm-test-XXXXXX")
cleanup() {
  slurm_local_stop
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM HUP  # through the EXIT trap: no daemon left behind
slurm_local_start "$tmp/cluster"
echo "test_slurm: cluster up ($(sinfo -h -o '%P %D node(s) %c CPUs %T'))"

# Two values x two approaches: 4 points in 3 shards (shard 1 holds two).
sweep=("$isac" sweep --key uav.energy_j --values 10000,12000 --approaches straight,tradeoff
       --runs 2 --threads 1 --quiet --set design.n_stage=10)
"${sweep[@]}" --out "$tmp/local" >/dev/null

mkdir -p "$tmp/logs"
job=$(sbatch --parsable --array=1-3 --output="$tmp/logs/shard-%a.log" scripts/slurm_job.sh \
        "${sweep[@]}" --out "$tmp/array")
merge=$(sbatch --parsable --wait --dependency="afterok:$job" --kill-on-invalid-dep=yes \
          --output="$tmp/logs/merge.log" scripts/slurm_job.sh \
          "$isac" merge "$tmp"/array/sweep-shard-{1..3}-of-3.csv --out "$tmp/array") || {
  echo "test_slurm: the merge job failed" >&2
  tail -n 20 "$tmp"/logs/*.log >&2
  exit 1
}
echo "test_slurm: array job $job, merge job $merge done"
for i in 1 2 3; do
  grep -q "shard $i/3 from the Slurm job array" "$tmp/logs/shard-$i.log" || {
    echo "test_slurm: array task $i did not take its shard from Slurm:" >&2
    cat "$tmp/logs/shard-$i.log" >&2
    exit 1
  }
done

# The CSVs without the wall-time column.
no_time() {
  python3 - "$1" <<'PY'
import csv, sys
with open(sys.argv[1]) as f:
    for row in csv.DictReader(f):
        row.pop("solve_s_mean")
        print(",".join(row.values()))
PY
}
if ! diff <(no_time "$tmp/local/sweep.csv") <(no_time "$tmp/array/sweep.csv"); then
  echo "test_slurm: FAIL: the merged sweep differs from the local one" >&2
  exit 1
fi
echo "test_slurm: the Slurm sweep (3 shards + merge) matches the local sweep ($(($(wc -l <"$tmp/local/sweep.csv") - 1)) points)"

if ((reproduce)); then
  # reproduce.py --slurm against the local run, one figure, 1 Monte Carlo run per point: the
  # same fig5.csv (but wall times) and the same claims and robust checks in the report.
  args=(--smoke --runs 1 --figures 5 --no-docs --isac "$isac")
  python3 scripts/reproduce.py "${args[@]}" --out "$tmp/repro-local" >"$tmp/repro-local.log"
  python3 scripts/reproduce.py "${args[@]}" --out "$tmp/repro-slurm" --slurm --time=30 \
    >"$tmp/repro-slurm.log" || {
    echo "test_slurm: FAIL: reproduce.py --slurm exited with $?" >&2
    cat "$tmp/repro-slurm.log" >&2
    tail -n 20 "$tmp"/repro-slurm/slurm/logs/*.log >&2
    exit 1
  }
  if ! diff <(no_time "$tmp/repro-local/fig5/fig5.csv") <(no_time "$tmp/repro-slurm/fig5/fig5.csv"); then
    echo "test_slurm: FAIL: fig5.csv of reproduce.py --slurm differs from the local run" >&2
    exit 1
  fi
  verdicts() { sed -n '/^Claims:/,/^Robust checks/p' "$1"; }
  if ! diff <(verdicts "$tmp/repro-local.log") <(verdicts "$tmp/repro-slurm/slurm/logs/report.log") ||
     [[ -z "$(verdicts "$tmp/repro-local.log")" ]]; then
    echo "test_slurm: FAIL: the claims of the Slurm report differ from the local run's" >&2
    exit 1
  fi
  [[ -s "$tmp/repro-slurm/RESULTS.md" ]] || { echo "test_slurm: FAIL: no RESULTS.md" >&2; exit 1; }
  echo "test_slurm: reproduce.py --slurm (Fig. 5, smoke, 1 run: $(grep -c . "$tmp/repro-slurm/fig5/fig5.csv") CSV lines) matches the local run (CSV and claims)"
fi
echo "test_slurm: OK"
