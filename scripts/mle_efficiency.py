#!/usr/bin/env python3
"""The estimator check at full size (issue 9, item 6): MSE/CRB of the MLE on the straight path.

    python3 scripts/mle_efficiency.py [--runs 1000] [--seeds 11,12] [--threads 2] [--isac PATH]
                                      [--set KEY=VALUE ...]

Runs `isac montecarlo --approach straight --runs R --seed S` (default scenario: 35 kJ) for each
seed and prints MSE, mean CRB and MSE/CRB with their 95% percentile bootstrap intervals (from
summary.json). The straight path needs no design, so the runs cost only the flights and the
estimates. tests/monte_carlo_stats_test.cpp (Estimator.*) checks a 300-run, 12 kJ version in the
unit suite; this is the 1000-run check the issue measured (MSE/CRB 1.07). Exit 1 when an
interval misses [0.9, 1.2] (the band the unit test uses).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--seeds", default="11,12")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--isac", default=str(ROOT / "build" / "release" / "app" / "isac"))
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = ap.parse_args()
    seeds = [s for s in args.seeds.split(",") if s]
    print("| seed | runs | MSE (m^2) [95% CI] | mean CRB (m^2) [95% CI] | MSE/CRB [95% CI] | "
          "failures | wall (s) |")
    print("|---|---|---|---|---|---|---|")
    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        for seed in seeds:
            out = Path(tmp) / f"seed-{seed}"
            argv = [args.isac, "montecarlo", "--approach", "straight", "--quiet", "--runs",
                    str(args.runs), "--seed", seed, "--threads", str(args.threads),
                    "--out", str(out)]
            for s in args.set:
                argv += ["--set", s]
            t0 = time.monotonic()
            rc = subprocess.run(argv, cwd=ROOT, stdout=subprocess.DEVNULL).returncode
            wall = time.monotonic() - t0
            if rc not in (0, 3):
                sys.exit(f"mle_efficiency: {' '.join(argv)} exited with {rc}")
            s = json.loads((out / "summary.json").read_text())
            c = s["confidence_intervals"]

            def cell(name: str) -> str:
                return f"{s[name]:.4g} [{c[name]['lo']:.4g}, {c[name]['hi']:.4g}]"

            r = c["mse_over_crb"]
            bad += not (r["lo"] < 1.2 and r["hi"] > 0.9)
            print(f"| {seed} | {s['runs']} | {cell('mse_m2')} | {cell('crb_m2_mean')} | "
                  f"{cell('mse_over_crb')} | {s['solver_failures']} | {wall:.0f} |")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
