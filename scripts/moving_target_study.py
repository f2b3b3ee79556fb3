#!/usr/bin/env python3
"""A moving target against its speed (issue 22 item 5, without the maps, which are not built):
scenarios/moving-target.toml (the default system, 35 kJ, its target driving in the
direction (3, -2)) at the speeds --speeds (m/s), each a Monte Carlo of --runs missions, for four
trackers and designs:

  tracked    the velocity estimated from a weak prior (mean 0, 3 m/s; position 1000 m): the
             tracker of estimation/tracking.hpp, each stage designed for the posterior CRB of the
             target's state along the predicted track
  robust     tracked, each stage designed for the mean information over the 8 cubature points of
             the state's posterior (design.robust = 8)
  known      the velocity known exactly (the prior's mean is the truth, std 0; no position prior)
  ignoring   designed and tracked as if the target stood still (velocity known to be 0)

    python3 scripts/moving_target_study.py [--runs R] [--speeds 0,2.5,5,10] [--method sca]
                                           [--threads T] [--out DIR] [--isac PATH] [--docs]

Seeds: every (speed, variant) point has its own. Reports per point the mean CRB and posterior CRB
at the end of the mission, the MSE with its 95% bootstrap interval, MSE over the CRB, the mean
rate and the gross errors (squared error > 25 x the run's CRB), counted apart. Writes the table
to DIR/moving_targets.md and with --docs to docs/results/moving_targets.md. Exit 0, or 1 when an
isac command failed.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from study_tools import GREEDY, ROOT, add_study_options, publish, run_isac, write_atomically

SCENARIO = ROOT / "scenarios" / "moving-target.toml"
DIRECTION = (3.0 / math.hypot(3.0, 2.0), -2.0 / math.hypot(3.0, 2.0))
VARIANTS = ["tracked", "robust", "known", "ignoring"]


def keys(variant: str, velocity: tuple[float, float]) -> list[str]:
    v = f"[{velocity[0]:.6g}, {velocity[1]:.6g}]"
    out = [f"target[0].velocity_mps={v}"]
    if variant == "known":
        out += ["target[0].prior_velocity_std_mps=0", f"target[0].guess_velocity_mps={v}",
                "target[0].prior_position_std_m=0"]
    elif variant == "robust":
        out += ["design.robust=8"]
    elif variant == "ignoring":
        out += ["target[0].prior_velocity_std_mps=0", "target[0].guess_velocity_mps=[0, 0]",
                "target[0].prior_position_std_m=0"]
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--speeds", default="0,2.5,5,10")
    ap.add_argument("--method", default="sca")
    add_study_options(ap, "moving_targets", threads=2)
    a = ap.parse_args()
    speeds = [float(s) for s in a.speeds.split(",")]
    rows = []
    try:
        for si, speed in enumerate(speeds):
            velocity = (speed * DIRECTION[0] + 0.0, speed * DIRECTION[1] + 0.0)  # no -0
            for vi, variant in enumerate(VARIANTS):
                d = a.out / f"{speed:g}mps" / variant
                cmd = [a.isac, "montecarlo", "--quiet", "--scenario", str(SCENARIO),
                       "--runs", str(a.runs), "--threads", str(a.threads), "--method", a.method,
                       "--seed", str(2200 + 10 * si + vi), *GREEDY, "--out", str(d)]
                for k in keys(variant, velocity):
                    cmd += ["--set", k]
                wall = run_isac(cmd)
                s = json.loads((d / "summary.json").read_text())
                rows.append((speed, variant, s, wall))
    except RuntimeError as e:
        print(e, file=sys.stderr)
        return 1

    def g(x, digits=4):  # summary.json writes null for a mean that is not finite or undefined
        return "-" if x is None else f"{x:.{digits}g}"

    lines = [
        "## A moving target against its speed (issue 22)",
        "",
        f"`python3 scripts/moving_target_study.py --runs {a.runs} --speeds {a.speeds} "
        f"--method {a.method}` on `scenarios/moving-target.toml` (35 kJ; the target drives in "
        "the direction (3, -2) at the speed given). Positions and CRBs at the end of the "
        "mission; MSE with its 95% percentile bootstrap interval over the runs; gross errors "
        "(squared error > 25 x the run's CRB) counted apart, and the MSE without them. "
        "tracked: velocity estimated from a weak prior, designs for the posterior CRB along "
        "the predicted track; robust: the same with design.robust = 8; known: the true velocity given; ignoring: tracked and designed "
        "as a still target.",
        "",
        "| speed, m/s | variant | mean CRB, m^2 | mean posterior CRB, m^2 | MSE, m^2 [95% CI] "
        "| MSE / CRB | gross | MSE without gross, m^2 | mean rate, Mbit/s | wall, s |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for speed, variant, s, wall in rows:
        ci = s["confidence_intervals"]["mse_m2"]
        lines.append(
            f"| {speed:g} | {variant} | {g(s['crb_m2_mean'])} | "
            f"{g(s['posterior_crb']['crb_m2_mean'])} | {g(s['mse_m2'])} "
            f"[{g(ci['lo'])}, {g(ci['hi'])}] | {g(s['mse_over_crb'])} | "
            f"{s['gross_errors']['runs']} of {s['runs']} | "
            f"{g(s['gross_errors']['mse_m2_without'])} | "
            f"{s['rate_avg_bps_mean'] / 1e6:.4f} | {wall:.0f} |")
    lines += ["",
              "`-`: undefined (every run a gross error). The variants design with different "
              "CRB~s at one eta (tracked: the posterior CRB of the state, far larger than the "
              "position-only CRB~ of known and ignoring), so they pick different trades: compare "
              "CRB and rate together, not CRB alone (docs/MOVING_TARGETS.md).",
              "",
              "Not in this table (not built): the maps of the tracks."]
    a.out.mkdir(parents=True, exist_ok=True)
    write_atomically(a.out / "moving_targets.md", "\n".join(lines) + "\n")
    return publish(lines, "moving_targets.md" if a.docs else None)


if __name__ == "__main__":
    sys.exit(main())
