#!/usr/bin/env bash
# Builds the libFuzzer harnesses (the `fuzz` preset: clang-14, ASan, UBSan) and runs each for a
# fixed time on its seed corpus (fuzz/corpus/<harness>/, read only: new inputs go to a scratch
# corpus under build/fuzz/corpus/). A crash, a hang (-timeout), a leak or a sanitizer report
# stops that harness, leaves the input as build/fuzz/artifacts/<harness>/crash-* and makes the
# script exit 1 after the others have run. Add a fixed crash to fuzz/corpus/<harness>/ as a
# regression.
#
#   scripts/fuzz.sh [--seconds N] [--no-build] [harness...]
#   harnesses: scenario_toml set_override run_row sweep_shard slurm_env flag_lists (default: all)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

seconds=60
build=1
harnesses=()
while (( $# > 0 )); do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option '$1' (expected --seconds N, --no-build)" >&2; exit 2 ;;
    *) harnesses+=("$1"); shift ;;
  esac
done
all=(scenario_toml set_override run_row sweep_shard slurm_env flag_lists)
(( ${#harnesses[@]} > 0 )) || harnesses=("${all[@]}")
for h in "${harnesses[@]}"; do
  [[ " ${all[*]} " == *" $h "* ]] || { echo "fuzz.sh: unknown harness '$h' (one of: ${all[*]})" >&2; exit 2; }
done
[[ "$seconds" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz.sh: --seconds '$seconds': expected a positive integer" >&2; exit 2; }

if (( build )); then
  scripts/install-deps.sh
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}"
  command -v ccache >/dev/null && export CMAKE_CXX_COMPILER_LAUNCHER=ccache
  cmake --preset fuzz >/dev/null
  targets=()
  for h in "${harnesses[@]}"; do targets+=("${h}_fuzz"); done
  cmake --build --preset fuzz --target "${targets[@]}"
fi

export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
failed=()
for h in "${harnesses[@]}"; do
  scratch="build/fuzz/corpus/$h" artifacts="build/fuzz/artifacts/$h"
  mkdir -p "$scratch" "$artifacts"
  echo "fuzz.sh: $h for ${seconds} s"
  # -rss_limit_mb and -malloc_limit_mb: a blow-up is a finding; -timeout: so is a hang.
  if ! "build/fuzz/fuzz/${h}_fuzz" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -malloc_limit_mb=1024 -max_len=65536 -print_final_stats=1 \
      -artifact_prefix="$artifacts/" "$scratch" "fuzz/corpus/$h" \
      >"build/fuzz/$h.log" 2>&1; then
    failed+=("$h")
    echo "fuzz.sh: $h FAILED: build/fuzz/$h.log, inputs in $artifacts/" >&2
    grep -m1 -E "ERROR|runtime error|deadly signal|timeout|out-of-memory" "build/fuzz/$h.log" >&2 || true
  else
    grep -E "stat::number_of_executed_units|cov: " "build/fuzz/$h.log" | tail -2
  fi
done
(( ${#failed[@]} == 0 )) || { echo "fuzz.sh: findings in: ${failed[*]}" >&2; exit 1; }
echo "fuzz.sh: no findings"
