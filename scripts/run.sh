#!/usr/bin/env bash
# Quick start: install the dependencies, build the `isac` program of the release
# preset (only it: the tests, benchmarks and examples are scripts/test.sh's) and run
# the mission on the embedded default scenario (results in results/default).
# Extra arguments are passed on to `isac mission`.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

scripts/install-deps.sh
cmake --preset release
cmake --build --preset release -j2 --target isac
build/release/app/isac mission --out results/default "$@"
