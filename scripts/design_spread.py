#!/usr/bin/env python3
"""How much of a figure's value is the design's luck (issue 21 item 6): the Monte Carlo of one
scenario redraws the measurement noise only, so its bootstrap intervals are conditional on the
scenario, the initial guess of the target included; the guess selects the first stage's
design, and with it, often, the design branch of the whole mission. This study draws initial
guesses around the default one and measures the spread of the point's means across them.

    python3 scripts/design_spread.py [--guesses K (20)] [--runs R (100)] [--radius M] [--energies kJ,...]
                                     [--methods sca,direct] [--horizon stage|mission]
                                     [--threads T] [--out DIR] [--isac PATH] [--docs]

Per energy and method: the trade-off design (eta 0.5, paper scaling, Fig. 6's point) at the
default guess, (1200, 700) m, and at K guesses drawn uniformly in the disc of --radius m around
it (a draw outside the area is drawn again; fixed draws, random.Random(2026)). Each guess is one
`isac montecarlo` of R runs with its own seed (the default guess 1000, guess i 1001 + i), so the
guesses are independent samples. The table gives, per energy and method, the default guess's means with their 95%
bootstrap intervals, then the spread of the guesses' means: median, 10-90% range, min-max, and
how wide that range is against the default guess's interval. --horizon: design.horizon of every
mission (default stage, the greedy design the first table was measured with; mission, isac's
default since 2026-12-25, writes to results/design_spread-mission and
docs/results/design_spread_mission.md). With --docs the table goes to
docs/results/design_spread.md (appended to RESULTS.md by scripts/reproduce.py).
"""
from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from pathlib import Path

from study_tools import DEFAULT_GUESS, add_study_options, energies_j, guesses, publish, run_isac

def montecarlo(a, d: Path, energy: int, method: str, guess, seed: int) -> dict:
    """The point's summary.json, run again unless the stored one is of these runs, method, seed,
    energy and guess."""
    stored = json.loads((d / "summary.json").read_text()) if (d / "summary.json").exists() else {}
    sc = stored.get("scenario", {})
    if (stored.get("runs"), stored.get("method"), stored.get("seed"),
            sc.get("uav", {}).get("energy_j"), sc.get("scene", {}).get("target_guess"),
            sc.get("design", {}).get("horizon")) != (
            a.runs, method, seed, float(energy), [guess[0], guess[1]], a.horizon):
        cmd = [a.isac, "montecarlo", "--quiet", "--runs", str(a.runs), "--threads",
               str(a.threads), "--method", method, "--seed", str(seed), "--approach", "tradeoff",
               "--set", f"uav.energy_j={energy}", "--set", "design.eta=0.5",
               "--set", f"scene.target_guess=[{guess[0]}, {guess[1]}]",
               "--set", f"design.horizon={a.horizon}",
               "--out", str(d)]
        run_isac(cmd)
    return json.loads((d / "summary.json").read_text())


def spread(values: list[float]) -> tuple[float, float, float, float, float]:
    v = sorted(values)
    if not v:  # every guess's value undefined (an infinite CRB): nothing to spread
        return (math.nan,) * 5
    q = statistics.quantiles(v, n=10, method="inclusive") if len(v) >= 2 else [v[0]] * 9
    return statistics.median(v), q[0], q[-1], v[0], v[-1]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--guesses", type=int, default=20)
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--radius", type=float, default=300.0)
    ap.add_argument("--energies", default="10,30")
    ap.add_argument("--methods", default="sca,direct")
    ap.add_argument("--horizon", choices=["stage", "mission"], default="stage",
                    help="design.horizon of every mission (default stage, the greedy design)")
    add_study_options(ap, "design_spread")
    a = ap.parse_args()
    mission = a.horizon == "mission"
    if mission and a.out == ap.get_default("out"):
        a.out = a.out.with_name("design_spread-mission")  # not the greedy runs' folder
    gs = guesses(a.guesses, a.radius)
    cmd = (f"python3 scripts/design_spread.py --guesses {a.guesses} --runs {a.runs} --radius "
           f"{a.radius:g} --energies {a.energies} --methods {a.methods}"
           + (" --horizon mission" if mission else ""))
    title = ("## Design variability with the mission horizon: the spread over initial guesses "
             "(issue 21 item 6)" if mission else
             "## Design variability: the spread over initial guesses (issue 21 item 6)")
    horizon_text = ("every mission designed with `design.horizon = \"mission\"` (isac's default), "
                    if mission else "every mission designed with `design.horizon = \"stage\"` "
                    "(the greedy design), ")
    lines = [title, "",
             f"Generated by `{cmd}` (do not edit by hand; rerun). The intervals elsewhere in "
             "this file are **conditional on the scenario**: a point's Monte Carlo redraws the "
             "measurement noise for one target, one initial guess and one design branch, and its "
             "bootstrap interval covers that noise only. Here the trade-off (eta 0.5, paper "
             f"scaling), {horizon_text}is designed from the default guess (1200, 700) m and from {a.guesses} "
             f"guesses drawn uniformly within {a.radius:g} m of it, each a Monte Carlo of "
             f"{a.runs} runs with its own seed; the spread of the guesses' means is what the "
             "design's variability adds. Gross errors (squared error > 25 x the run's CRB: a "
             "mirror image) are counted over all the guesses' runs. The last column's baseline: "
             f"with no design effect at all, {a.guesses} independent replicates of a mean span "
             "about 0.95 times its 95% interval's width (the expected range of 20 normal "
             "draws, 3.7 standard errors, against the interval's 3.92), so values near 1 are "
             "the noise alone and values far above it the design's variability.", "",
             "| E_tot (kJ) | method | metric | default guess [95% CI] | over the guesses: median "
             "| 10-90% | min-max | (max - min) / CI width |",
             "|---|---|---|---|---|---|---|---|"]
    try:
        for energy in energies_j(a.energies):
            for method in a.methods.split(","):
                base = a.out / f"{energy}J" / method
                ref = montecarlo(a, base / "default", energy, method, DEFAULT_GUESS, 1000)
                per = [montecarlo(a, base / f"guess{i}", energy, method, g, 1001 + i)
                       for i, g in enumerate(gs)]
                gross = sum(s.get("gross_errors", {}).get("runs", 0) for s in per)
                for name, key, scale, unit in (
                        ("mean CRB", "crb_m2_mean", 1, "m^2"),
                        ("MSE", "mse_m2", 1, "m^2"),
                        ("MSE without gross errors", None, 1, "m^2"),
                        ("mean rate", "rate_avg_bps_mean", 1e-6, "Mbit/s")):
                    if key is None:
                        vals = [s["gross_errors"]["mse_m2_without"] for s in per
                                if s["gross_errors"]["mse_m2_without"] is not None]
                        v0 = ref["gross_errors"]["mse_m2_without"]
                        ci_text, width = "-", math.nan
                    else:
                        vals = [s[key] for s in per if s[key] is not None]
                        v0 = ref[key]
                        c = ref["confidence_intervals"][key]
                        ci_text = f"[{c['lo'] * scale:.4g}, {c['hi'] * scale:.4g}]"
                        width = c["hi"] - c["lo"]
                    med, q1, q9, lo, hi = spread(vals)
                    if math.isnan(width):
                        ratio = "-"
                    elif width > 0:
                        ratio = f"{(hi - lo) / width:.3g}"
                    else:  # every run the same design: the interval is a point
                        ratio = "interval of width 0"
                    lines.append(
                        f"| {energy / 1000:g} | {method} | {name} ({unit}) | "
                        f"{v0 * scale:.4g} {ci_text} | {med * scale:.4g} | "
                        f"{q1 * scale:.4g}..{q9 * scale:.4g} | {lo * scale:.4g}..{hi * scale:.4g} "
                        f"| {ratio} |")
                lines.append(f"| {energy / 1000:g} | {method} | gross-error runs | "
                             f"{ref['gross_errors']['runs']} of {ref['runs']} | "
                             f"{gross} of {sum(s['runs'] for s in per)} over the guesses | | | |")
    except RuntimeError as err:
        print(f"design_spread: {err}", file=sys.stderr)
        return 1
    docs_name = "design_spread_mission.md" if mission else "design_spread.md"
    return publish(lines, docs_name if a.docs else None)

if __name__ == "__main__":
    sys.exit(main())
