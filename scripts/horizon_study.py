#!/usr/bin/env python3
"""The mission horizon against the greedy stage design (issue 21 item 2): design.horizon "stage"
and "mission" side by side at 10, 20, 30 and 35 kJ, with the parasite exponent 2 and 3, for the
weighted objective in every scaling (paper, reference, log; eta = 0.5), a rate floor and a CRB
cap, each point a Monte Carlo of --runs missions.

    python3 scripts/horizon_study.py [--runs R] [--method M (default sca)] [--threads T] [--out DIR]
                                     [--isac PATH] [--reuse]

Floors and caps: per energy and exponent, the floor is the midpoint of the mean rates of the
greedy comm-only and sensing-only missions (seed 1), the cap the geometric mean of their CRBs
at the true target; both horizons get the same bound. Seeds: every (energy, exponent,
objective) point has its own seed, and its two horizons share it (paired noise: the same
draws for the same run index, so their difference is the design's). Each point is one
`isac montecarlo --threads T`; the time per mission is its wall time times T over the runs
(the cores' time per mission; the design cache of each point serves stage 1 to every run).

Prints the tables of docs/METHODS.md "Mission-level design" and writes them to DIR/horizon.md,
with every point's summary.json and runs.csv under DIR. Exit 0, or 1 when an isac command
failed (an exit code other than 0 or 3; 3 means solver failures or missed bounds, which the
tables count).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from study_tools import add_study_options, run_isac

ENERGIES = [10000, 20000, 30000, 35000]
EXPONENTS = [2, 3]
HORIZONS = ["stage", "mission"]
ETA = "0.5"
# (label, the keys it sets); "floor" and "cap" get their bound per energy and exponent.
OBJECTIVES = [
    ("weighted paper", ["design.objective=weighted", "design.scaling=paper"]),
    ("weighted reference", ["design.objective=weighted", "design.scaling=reference"]),
    ("weighted log", ["design.objective=weighted", "design.scaling=log"]),
    ("rate floor", ["design.objective=rate-floor"]),
    ("crb cap", ["design.objective=crb-cap"]),
]


def sets(keys: list[str]) -> list[str]:
    out: list[str] = []
    for k in keys:
        out += ["--set", k]
    return out


def bounds(isac: str, out: Path, energy: int, exponent: int, method: str) -> tuple[float, float]:
    """The floor (bit/s) and cap (m^2) of one energy and exponent (the top of the file)."""
    metrics = {}
    for approach in ("comm-only", "sensing-only"):
        d = out / "bounds" / f"{energy}J-e{exponent}-{approach}"
        if not (d / "result.json").exists():
            run_isac([isac, "mission", "--quiet", "--approach", approach, "--method", method,
                 "--seed", "1", *sets([f"uav.energy_j={energy}",
                                      f"uav.power.parasite_exponent={exponent}"]),
                 "--out", str(d)])
        metrics[approach] = json.loads((d / "result.json").read_text())["metrics"]
    comm, sens = metrics["comm-only"], metrics["sensing-only"]
    floor = 0.5 * (comm["rate_avg_bps"] + sens["rate_avg_bps"])
    cap = math.sqrt(comm["crb_m2"] * sens["crb_m2"])
    return floor, cap


def point(isac: str, d: Path, keys: list[str], runs: int, seed: int, method: str, threads: int,
          reuse: bool) -> dict:
    if reuse and (d / "summary.json").exists() and (d / "time.json").exists():
        s = json.loads((d / "summary.json").read_text())
        if s["runs"] == runs:
            s["wall_s"] = json.loads((d / "time.json").read_text())["wall_s"]
            return s
    wall = run_isac([isac, "montecarlo", "--quiet", "--runs", str(runs), "--threads", str(threads),
                     "--method", method, "--seed", str(seed), *sets(keys), "--out", str(d)])
    (d / "time.json").write_text(json.dumps({"wall_s": wall, "threads": threads}))
    s = json.loads((d / "summary.json").read_text())
    s["wall_s"] = wall
    return s


def ci(s: dict, name: str, scale: float, fmt: str) -> str:
    c = s["confidence_intervals"].get(name) or {}
    lo, hi = c.get("lo"), c.get("hi")
    v = s.get(name)
    if v is None:
        return "inf"
    text = format(v * scale, fmt)
    if lo is not None and hi is not None:
        text += f" [{format(lo * scale, fmt)}, {format(hi * scale, fmt)}]"
    return text


def write_table(out: Path, lines: list[str]) -> str:
    text = "\n".join(lines) + "\n"
    tmp = out / "horizon.md.tmp"
    tmp.write_text(text)
    tmp.replace(out / "horizon.md")
    return text


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--method", default="sca")
    add_study_options(ap, "horizon", threads=2, docs=False)
    ap.add_argument("--reuse", action="store_true", help="keep points already run with --runs")
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    lines = [f"Monte Carlo of {a.runs} runs per point, method {a.method}, eta {ETA} for the "
             f"weighted objective; CRB at the true target (m^2) and MSE (m^2) and mean rate "
             f"(Mbit/s) with their 95% bootstrap intervals over the runs (conditional on the "
             f"scenario: the measurement noise only); infeasible, clipped and failed runs "
             f"counted apart; s/mission = wall time x {a.threads} threads / runs.", ""]
    seed = 1000
    try:
        for exponent in EXPONENTS:
            lines += [f"### Parasite exponent {exponent}", "",
                      "| E_tot | objective | horizon | CRB, m^2 | MSE, m^2 | rate, Mbit/s | "
                      "infeasible | clipped | failed | s/mission |",
                      "|---|---|---|---|---|---|---|---|---|---|"]
            for energy in ENERGIES:
                floor, cap = bounds(a.isac, a.out, energy, exponent, a.method)
                for label, keys in OBJECTIVES:
                    seed += 1
                    extra = [f"uav.energy_j={energy}", f"uav.power.parasite_exponent={exponent}",
                             f"design.eta={ETA}", *keys]
                    shown = label
                    if label == "rate floor":
                        extra.append(f"design.rate_floor_bps={floor:.6g}")
                        shown += f" {floor / 1e6:.4g} Mbit/s"
                    if label == "crb cap":
                        extra.append(f"design.crb_cap_m2={cap:.6g}")
                        shown += f" {cap:.4g} m^2"
                    for horizon in HORIZONS:
                        d = a.out / f"e{exponent}" / f"{energy}J" / label.replace(" ", "-") / horizon
                        s = point(a.isac, d, extra + [f"design.horizon={horizon}"], a.runs, seed,
                                  a.method, a.threads, a.reuse)
                        lines.append(
                            f"| {energy / 1000:g} kJ | {shown} | {horizon} | "
                            f"{ci(s, 'crb_m2_mean', 1, '.4g')} | {ci(s, 'mse_m2', 1, '.4g')} | "
                            f"{ci(s, 'rate_avg_bps_mean', 1e-6, '.4f')} | "
                            f"{s['infeasible_runs']} | {s.get('clipped_runs', 0)} | "
                            f"{s['solver_failures']} | "
                            f"{s['wall_s'] * a.threads / s['runs']:.2f} |")
                        write_table(a.out, lines)  # so far: a stopped study keeps its rows
            lines.append("")
    except RuntimeError as e:
        print(f"horizon_study: {e}", file=sys.stderr)
        return 1
    print(write_table(a.out, lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
