#!/usr/bin/env python3
"""design.robust against the point-estimate design when stage 1 starts from a bad guess (issue 22
item 3): the default system at --energy (10 kJ), its still target at (200, 1300) m, the initial
guess --offsets (0.5, 1, 1.5 km) away towards the paper's guess (1200, 700), with a prior of that
standard deviation about the guess; each a Monte Carlo of --runs missions with design.robust = 0
(the point estimate) and --robust K (4: the cubature points of the 2-D position posterior),
paired seeds.

    python3 scripts/robust_design_study.py [--runs R] [--offsets 500,1000,1500] [--robust 4]
                                           [--energy 10000] [--method sca] [--threads T]
                                           [--out DIR] [--isac PATH] [--docs]

Reports the mean CRB, the MSE with its 95% bootstrap interval, gross errors (squared error > 25
x the run's CRB, e.g. a mirror image) counted apart and the MSE without them, and the mean rate.
Writes DIR/robust_design.md, and with --docs docs/results/robust_design.md. Exit 0, or 1 when an
isac command failed.
"""
from __future__ import annotations

import argparse
import json
import math
import sys

from study_tools import GREEDY, add_study_options, publish, run_isac, write_atomically

TRUTH = (200.0, 1300.0)
TOWARDS = (1200.0, 700.0)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--offsets", default="500,1000,1500")
    ap.add_argument("--robust", type=int, default=4)
    ap.add_argument("--energy", type=float, default=10000.0)
    ap.add_argument("--method", default="sca")
    add_study_options(ap, "robust_design", threads=2)
    a = ap.parse_args()
    dx, dy = TOWARDS[0] - TRUTH[0], TOWARDS[1] - TRUTH[1]
    norm = math.hypot(dx, dy)
    rows = []
    a.out.mkdir(parents=True, exist_ok=True)
    try:
        for oi, offset in enumerate(float(o) for o in a.offsets.split(",")):
            guess = (TRUTH[0] + offset * dx / norm, TRUTH[1] + offset * dy / norm)
            scenario = a.out / f"guess-{offset:g}m.toml"
            write_atomically(scenario, (
                f"[uav]\nenergy_j = {a.energy:g}\n\n[[target]]\n"
                f"position = [{TRUTH[0]:g}, {TRUTH[1]:g}]\n"
                f"guess = [{guess[0]:.3f}, {guess[1]:.3f}]\n"
                f"prior_position_std_m = {offset:g}\n"))
            for robust in (0, a.robust):
                d = a.out / f"{offset:g}m" / f"robust{robust}"
                wall = run_isac([a.isac, "montecarlo", "--quiet", "--scenario", str(scenario),
                                 "--runs", str(a.runs), "--threads", str(a.threads),
                                 "--method", a.method, "--seed", str(3300 + oi),
                                 "--set", f"design.robust={robust}", *GREEDY,
                                 "--out", str(d)])
                rows.append((offset, robust, json.loads((d / "summary.json").read_text()), wall))
    except RuntimeError as e:
        print(e, file=sys.stderr)
        return 1

    def g(x):
        return "-" if x is None else f"{x:.4g}"

    lines = [
        "## Robust design from a bad first guess (issue 22)",
        "",
        f"`python3 scripts/robust_design_study.py --runs {a.runs} --offsets {a.offsets} "
        f"--robust {a.robust} --energy {a.energy:g} --method {a.method}`: the default system at "
        f"{a.energy / 1000:g} kJ, its still target at (200, 1300) m, the first guess the offset "
        "away towards (1200, 700) with a prior of that standard deviation; design.robust = 0 "
        f"(the point estimate) against {a.robust} points of the posterior, paired seeds (the "
        "same noise draws). MSE with its 95% bootstrap interval; gross errors (squared error > "
        "25 x the run's CRB) counted apart.",
        "",
        "| guess offset, m | design.robust | mean CRB, m^2 | MSE, m^2 [95% CI] | gross | "
        "MSE without gross, m^2 | mean rate, Mbit/s | wall, s |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for offset, robust, s, wall in rows:
        ci = s["confidence_intervals"]["mse_m2"]
        lines.append(
            f"| {offset:g} | {robust} | {g(s['crb_m2_mean'])} | {g(s['mse_m2'])} "
            f"[{g(ci['lo'])}, {g(ci['hi'])}] | {s['gross_errors']['runs']} of {s['runs']} | "
            f"{g(s['gross_errors']['mse_m2_without'])} | {s['rate_avg_bps_mean'] / 1e6:.4f} | "
            f"{wall:.0f} |")
    write_atomically(a.out / "robust_design.md", "\n".join(lines) + "\n")
    return publish(lines, "robust_design.md" if a.docs else None)


if __name__ == "__main__":
    sys.exit(main())
