#!/usr/bin/env python3
"""Reproduce the evaluation of the paper (Section V, Figs. 4-9) with the `isac` program.

    python3 scripts/reproduce.py [--runs R] [--figures 4,5,...] [--out DIR] [--smoke]
                                 [--jobs J] [--isac PATH] [--no-docs]
                                 [--slurm [--no-wait] [SBATCH OPTIONS...]]

Every figure is configured by experiments/figN.toml (scenario overrides and sweep settings,
see experiments/README.md). For each figure the script runs the `isac` commands (solve,
mission, sweep shards + merge), writes DIR/figN/figN.csv and DIR/figN/figN.png (gnuplot), and
DIR/RESULTS.md: the tables, the paper's claims beside what was measured (confirmed / partly
confirmed / not confirmed, with thresholds set below), the MSE/CRB ratios, wall times and load.

A run of every figure (not --smoke, not --no-docs) also writes docs/RESULTS.md and copies
the PNGs to docs/figures/. --smoke is a reduced run (3 Monte Carlo runs, fewer grid points; default
output results/smoke) that never touches docs/ and exits 1 when one of the robust qualitative
checks fails (listed in RESULTS.md). Exit 2: bad usage; 1: an isac command failed (exit code
other than 0 or 3; 3 means "completed with solver failures", which are counted) or a smoke
check failed.

--slurm submits the same commands to a Slurm cluster instead (scripts/reproduce_slurm.py,
docs/CLUSTER.md): one job array per figure, merge and report jobs after it.

Python 3.11+ standard library only (tomllib). gnuplot draws the PNGs (skipped with a warning if
missing).
"""
from __future__ import annotations

import sys
from pathlib import Path

# The jobs live in the package scripts/repro/ (plan, run, collect, claims, plot, report; see its
# __init__.py); scripts/ on the path also finds scripts/reproduce_slurm.py.
sys.path.insert(0, str(Path(__file__).resolve().parent))
from repro.main import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main(__doc__))
