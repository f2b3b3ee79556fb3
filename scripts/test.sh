#!/usr/bin/env bash
# Install the dependencies, build the release preset and run all tests.
#   --sanitizers   also build and run the tests under ASan + UBSan (preset asan)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

sanitizers=0
for arg in "$@"; do
  case "$arg" in
    --sanitizers) sanitizers=1 ;;
    -h|--help)
      echo "usage: scripts/test.sh [--sanitizers]"
      exit 0 ;;
    *)
      echo "scripts/test.sh: unknown argument '$arg' (try --help)" >&2
      exit 2 ;;
  esac
done

scripts/install-deps.sh

cmake --preset release
cmake --build --preset release -j2
ctest --preset release

if (( sanitizers )); then
  cmake --preset asan
  cmake --build --preset asan -j2
  ctest --preset asan
fi
