#!/usr/bin/env python3
"""The energy model's effect isolated (issue 9 item 5): Figs. 6 and 8 at 10 and 30 kJ with the
parasite power's speed exponent 3 (eq. 29) and 2 (uav.power.parasite_exponent).

    python3 scripts/parasite_exponent.py [--runs R] [--method M] [--out DIR] [--isac PATH]
                                         [--threads T] [--reuse]

Runs `isac sweep` with the settings of experiments/fig6.toml (N_stg = 25, a = 10, the
trade-off at eta = 0.5, paper scaling; approaches tradeoff, comm-only, sensing-only, straight,
at E_tot = 10 and 30 kJ) and experiments/fig8.toml (eta = 0, 0.25, 0.5, 0.75, 1 at 10 and
30 kJ), once per exponent, with one method (default direct), and prints the tables of
docs/RESULTS.md "The parasite exponent" (also written to DIR/parasite.md). A standalone
script rather than options of scripts/reproduce.py: it needs a scenario override on every
command and a subset of Fig. 6's energies, and it leaves reproduce.py's figures as they are.
Each (figure, exponent) sweep uses the same seed: the two exponents see the same noise draws
for the same run index, so their difference is the model's, not the noise's.

Exit 0, or 1 when an isac command failed (exit code other than 0 or 3; 3 means solver
failures or missed bounds, which the tables count).
"""
from __future__ import annotations

import argparse
import csv
import math
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXPONENTS = [3, 2]
ENERGIES = [10000, 30000]
ETAS = ["0", "0.25", "0.5", "0.75", "1"]
APPROACHES = ["tradeoff", "comm-only", "sensing-only", "straight"]
# The paper's greedy Algorithm 1 (design.horizon = "stage"; the default is the mission horizon).
COMMON = ["--set", "design.n_stage=25", "--set", "channel.a=10", "--set", "design.horizon=stage"]


def sweep(isac: str, out: Path, args: list[str], runs: int, method: str, threads: int,
          exponent: int, reuse: bool) -> list[dict]:
    if reuse and (out / "sweep.csv").exists():
        with open(out / "sweep.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        if rows and all(int(r["runs"]) == runs for r in rows):
            print(f"  reused {out}/sweep.csv", file=sys.stderr)
            return rows
    cmd = [isac, "sweep", "--quiet", "--runs", str(runs), "--threads", str(threads),
           "--method", method, "--seed", "1", *COMMON,
           "--set", f"uav.power.parasite_exponent={exponent}", *args, "--out", str(out)]
    t0 = time.monotonic()
    rc = subprocess.run(cmd, stdout=subprocess.DEVNULL).returncode
    print(f"  {time.monotonic() - t0:6.1f} s  {' '.join(cmd[1:])}", file=sys.stderr)
    if rc not in (0, 3):
        raise RuntimeError(f"isac sweep exited {rc}")
    with open(out / "sweep.csv", newline="") as f:
        return list(csv.DictReader(f))


def num(row: dict, column: str) -> float:
    return float(row[column])


def fmt(x: float, digits: int = 4) -> str:
    return f"{x:.{digits}g}"


def paired_table(rows: dict, label: str, values) -> list[str]:
    """One row per (energy, value): each metric under e = 3 beside e = 2 (Figs. 6 and 8)."""
    out = [f"| E_tot | {label} | MSE e=3 (m^2) | MSE e=2 | CRB e=3 (m^2) | CRB e=2 | rate e=3 "
           "(Mbit/s) | rate e=2 | hovers e=3 | hovers e=2 |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for energy in ENERGIES:
        for v in values:
            r3, r2 = rows[3][(energy, v)], rows[2][(energy, v)]
            out.append(f"| {energy // 1000} kJ | {v} | {fmt(num(r3, 'mse_m2'))} | "
                       f"{fmt(num(r2, 'mse_m2'))} | {fmt(num(r3, 'crb_m2_mean'))} | "
                       f"{fmt(num(r2, 'crb_m2_mean'))} | "
                       f"{fmt(num(r3, 'rate_avg_bps_mean') / 1e6, 5)} | "
                       f"{fmt(num(r2, 'rate_avg_bps_mean') / 1e6, 5)} | "
                       f"{fmt(num(r3, 'hover_points_mean'))} | {fmt(num(r2, 'hover_points_mean'))} |")
    return out


def fig6_table(rows: dict) -> list[str]:
    return paired_table(rows, "approach", APPROACHES)


def fig6_shape(rows: dict) -> list[str]:
    """What Fig. 6 shows, per exponent: the gain of 10 -> 30 kJ and the ratios between designs."""
    out = ["| shape of Fig. 6 | e = 3 | e = 2 |", "|---|---|---|"]
    def metric(e, energy, a, col):
        return num(rows[e][(energy, a)], col)
    lines = []
    for a in APPROACHES:
        lines.append((f"{a}: CRB 10 kJ / 30 kJ",
                      lambda e, a=a: metric(e, 10000, a, "crb_m2_mean") /
                      metric(e, 30000, a, "crb_m2_mean")))
        lines.append((f"{a}: hovering points 30 kJ / 10 kJ",
                      lambda e, a=a: metric(e, 30000, a, "hover_points_mean") /
                      metric(e, 10000, a, "hover_points_mean")))
    for energy in ENERGIES:
        lines.append((f"{energy // 1000} kJ: CRB comm-only / tradeoff",
                      lambda e, en=energy: metric(e, en, "comm-only", "crb_m2_mean") /
                      metric(e, en, "tradeoff", "crb_m2_mean")))
        lines.append((f"{energy // 1000} kJ: CRB straight / sensing-only",
                      lambda e, en=energy: metric(e, en, "straight", "crb_m2_mean") /
                      metric(e, en, "sensing-only", "crb_m2_mean")))
        lines.append((f"{energy // 1000} kJ: rate loss of tradeoff vs comm-only (%)",
                      lambda e, en=energy: 100 * (1 - metric(e, en, "tradeoff", "rate_avg_bps_mean") /
                                                  metric(e, en, "comm-only", "rate_avg_bps_mean"))))
    for name, f in lines:
        out.append(f"| {name} | {fmt(f(3), 3)} | {fmt(f(2), 3)} |")
    return out


def fig8_table(rows: dict) -> list[str]:
    return paired_table(rows, "eta", ETAS)


def fig8_shape(rows: dict) -> list[str]:
    """Fig. 8's claims: a sharp change from eta 0 to 0.25, smooth after; the trade-off's span."""
    out = ["| shape of Fig. 8 | e = 3 | e = 2 |", "|---|---|---|"]
    def series(e, energy, col):
        return [num(rows[e][(energy, eta)], col) for eta in ETAS]
    for energy in ENERGIES:
        def sharp(e, en=energy):
            c = [math.log10(x) for x in series(e, en, "crb_m2_mean")]
            first = abs(c[1] - c[0])
            later = max(abs(c[i + 1] - c[i]) for i in range(1, len(c) - 1))
            return first / later if later > 0 else math.inf
        def crb_span(e, en=energy):
            c = series(e, en, "crb_m2_mean")
            return c[0] / c[-1]
        def rate_span(e, en=energy):
            r = series(e, en, "rate_avg_bps_mean")
            return 100 * (1 - r[-1] / r[0])
        for name, f in [("CRB eta 0 / eta 1", crb_span),
                        ("rate loss eta 0 -> 1 (%)", rate_span),
                        ("abs(dlog10 CRB) 0->0.25 over the largest later step", sharp)]:
            out.append(f"| {energy // 1000} kJ: {name} | {fmt(f(3), 3)} | {fmt(f(2), 3)} |")
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=10, help="Monte Carlo runs per point (default 10)")
    ap.add_argument("--method", default="direct", help="stage method (default direct)")
    ap.add_argument("--threads", type=int, default=1, help="isac sweep --threads (default 1)")
    ap.add_argument("--out", default=str(ROOT / "results/parasite"), help="output folder")
    ap.add_argument("--isac", default=str(ROOT / "build/release/app/isac"), help="the isac program")
    ap.add_argument("--reuse", action="store_true",
                    help="read a sweep's DIR/.../sweep.csv of an earlier run with the same --runs "
                         "instead of running it again")
    args = ap.parse_args()
    if args.runs < 1:
        ap.error("--runs must be >= 1")
    out = Path(args.out)
    t0 = time.monotonic()
    fig6: dict = {}
    fig8: dict = {}
    failures = {}
    try:
        for e in EXPONENTS:
            rows = sweep(args.isac, out / f"e{e}" / "fig6",
                         ["--key", "uav.energy_j", "--values", ",".join(map(str, ENERGIES)),
                          "--approaches", ",".join(APPROACHES), "--eta", "0.5"],
                         args.runs, args.method, args.threads, e, args.reuse)
            fig6[e] = {(int(float(r["value"])), r["approach"]): r for r in rows}
            fig8[e] = {}
            for energy in ENERGIES:
                rows8 = sweep(args.isac, out / f"e{e}" / f"fig8-{energy // 1000}kJ",
                              ["--key", "design.eta", "--values", ",".join(ETAS),
                               "--approaches", "tradeoff", "--set", f"uav.energy_j={energy}"],
                              args.runs, args.method, args.threads, e, args.reuse)
                for r in rows8:
                    fig8[e][(energy, f"{float(r['value']):g}")] = r
                rows += rows8
            failures[e] = (sum(int(r["solver_failures"]) for r in rows),
                           sum(int(r["infeasible_runs"]) for r in rows))
    except (RuntimeError, OSError) as err:
        print(f"parasite_exponent: {err}", file=sys.stderr)
        return 1
    text = [f"{args.runs} runs a point, method {args.method}, "
            f"{time.monotonic() - t0:.0f} s wall (this invocation; reused sweeps not timed); "
            "solver failures / infeasible runs: "
            + ", ".join(f"e = {e}: {failures[e][0]} / {failures[e][1]}" for e in EXPONENTS), "",
            "Fig. 6 (eta = 0.5 for the trade-off):", "", *fig6_table(fig6), "",
            *fig6_shape(fig6), "", "Fig. 8:", "", *fig8_table(fig8), "", *fig8_shape(fig8)]
    (out / "parasite.md").write_text("\n".join(text) + "\n")
    print("\n".join(text))
    return 0


if __name__ == "__main__":
    sys.exit(main())
