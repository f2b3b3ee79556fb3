#!/usr/bin/env bash
# Reproduces the paper's evaluation (Section V, Figs. 4-9): installs the dependencies, builds the
# release preset, then runs scripts/reproduce.py with the given arguments, e.g.
#
#   scripts/reproduce.sh --runs 100          # everything; writes docs/RESULTS.md, docs/figures/
#   scripts/reproduce.sh --smoke             # a few minutes; checks the robust claims
#   scripts/reproduce.sh --figures 4,7 --runs 10
#   scripts/reproduce.sh --slurm --runs 100 --partition=short   # on a Slurm cluster (docs/CLUSTER.md)
#
# See `python3 scripts/reproduce.py --help` and experiments/README.md.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build build/release -j2 --target isac
exec python3 scripts/reproduce.py "$@"
