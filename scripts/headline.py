#!/usr/bin/env python3
"""The paper's headline tested as one claim (issue 9, item 4).

    python3 scripts/headline.py [--runs 100] [--screen-runs 20] [--energies 10000,30000]
                                [--method direct] [--jobs 2] [--isac PATH] [--out DIR] [--docs]

Claim 1 (abstract, Fig. 6): "the target estimation error obtained by the trade-off approach is
about an order of magnitude better than a communication-only approach with a slight decrease on
communication performance", tested as: at each energy, is there a design whose mean CRB is at
least 10x below comm-only's at a mean-rate loss of at most 5%? Per energy, for
  - the constrained method (design.objective = rate-floor) with the floor at 95% of comm-only's
    rate, under two rules (see METHODS.md "Missions: how the bound is shared"):
      fraction: design.rate_floor_fraction = 0.95, each stage's floor 95% of the running mean
                rate of that stage's own comm-only design (every stage can meet it);
      fixed:    design.rate_floor_bps = 0.95 x comm-only's Monte Carlo mean rate on the running
                mission mean (early stages cannot reach it and fly their comm-only design,
                counted as infeasible stages);
  - each weighted scaling (paper, reference, log): the eta of a small grid with the lowest CRB
    among those whose screened rate loss is at most 5%.
Claim 2 (conclusion): "the trade-off designs can considerably improve both the C&S performance
comparing with a simple straight path": at which energies and etas does a trade-off design beat
the straight path on both mean rate and mean CRB, with the 95% intervals apart?

Steps (each an `isac sweep`, one shard per point, --threads 1, `--jobs` at a time):
  1. comm-only and straight at every energy, `--runs` runs;
  2. screening: every scaling's eta grid at every energy, `--screen-runs` runs;
  3. confirmation at `--runs` runs with another base seed (--seed 2, so the selected point's
     numbers are not the ones it was selected on): the selected eta of each scaling and both
     constrained rules.
Every point takes its own noise (isac sweep's per-point seeds). Intervals: the 95% percentile
bootstrap intervals of isac (over all runs of a point). A ratio or loss between two independent
points gets the interval from the ends of the two intervals (conservative: its coverage is at
least about 90%, usually more). Writes DIR/headline.md and DIR/headline.csv; --docs also puts
the section into docs/RESULTS.md (between its markers, kept by scripts/reproduce.py).
Python 3.11+ standard library only.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# Fig. 6's scenario (experiments/fig6.toml): N_stg = 25, a = 10.
# The paper's headline with its greedy Algorithm 1 (scripts/headline_horizon.py: the horizon's).
SCENARIO = {"design.n_stage": "25", "channel.a": "10", "design.horizon": "stage"}
ETA_GRID = {
    # Probed with one mission each at 30 kJ (direct, seed 11): every scaling jumps from designs
    # near comm-only (loss <= 5%) to sensing-heavy ones (loss 15-25%) within a small eta step;
    # each grid spans its scaling's jump. paper: 0.7 loses 5.3%, 0.8 14%; reference: 0.05 loses
    # 5.3%, 0.1 15%; log: 0.05 loses 3.3%, 0.07 25%.
    "paper": [0.5, 0.6, 0.7, 0.8],
    "reference": [0.01, 0.02, 0.03, 0.05],
    "log": [0.02, 0.04, 0.05, 0.06],
}
LOSS_MAX = 0.05       # "a slight decrease": at most 5% of comm-only's mean rate
CRB_FACTOR = 10.0     # "about an order of magnitude": CRB at least 10x below comm-only's
FLOOR_FRACTION = 0.95
MARK_BEGIN = "<!-- headline: begin (scripts/headline.py writes this section) -->"
MARK_END = "<!-- headline: end -->"


def num(s: str) -> float:
    s = s.strip()
    return math.nan if s in ("", "nan", "null") else float(s)


def run_all(cmds: list[tuple[str, list[str], Path]], jobs: int) -> float:
    """Runs (label, argv, log) `jobs` at a time; exit 0 or 3 (solver failures, counted) pass."""
    t0 = time.monotonic()
    pending, running = list(cmds), []
    while pending or running:
        while pending and len(running) < jobs:
            label, argv, log = pending.pop(0)
            log.parent.mkdir(parents=True, exist_ok=True)
            fh = open(log, "w")
            fh.write("$ " + " ".join(argv) + "\n")
            fh.flush()
            running.append((label, subprocess.Popen(argv, stdout=fh, stderr=subprocess.STDOUT,
                                                    cwd=ROOT), fh, log))
        time.sleep(0.05)
        still = []
        for label, p, fh, log in running:
            rc = p.poll()
            if rc is None:
                still.append((label, p, fh, log))
                continue
            fh.close()
            if rc not in (0, 3):
                sys.exit(f"headline: {label} exited with {rc}; see {log}")
        running = still
    return time.monotonic() - t0


class Sweep:
    """One `isac sweep` split into one shard per point, then merged."""

    def __init__(self, isac: str, out: Path, name: str, key: str, values: list[str],
                 approaches: list[str], runs: int, method: str, seed: int, sets: dict):
        self.isac, self.dir, self.name = isac, out / "raw" / name, name
        self.points = len(values) * len(approaches)
        base = [isac, "sweep", "--quiet", "--threads", "1", "--runs", str(runs), "--key", key,
                "--values", ",".join(values), "--approaches", ",".join(approaches),
                "--method", method, "--seed", str(seed)]
        for k, v in {**SCENARIO, **sets}.items():
            base += ["--set", f"{k}={v}"]
        self.cmds = []
        for p in range(self.points):
            shard = ["--shard", f"{p + 1}/{self.points}"] if self.points > 1 else []
            self.cmds.append((f"{name} point {p}", base + shard + ["--out", str(self.dir)],
                              self.dir / "logs" / f"point-{p}.log"))

    def rows(self) -> list[dict]:
        if self.points > 1:
            shards = [str(self.dir / f"sweep-shard-{p}-of-{self.points}.csv")
                      for p in range(1, self.points + 1)]
            subprocess.run([self.isac, "merge", *shards, "--out", str(self.dir)], check=True,
                           cwd=ROOT, stdout=subprocess.DEVNULL)
        with open(self.dir / "sweep.csv") as f:
            return list(csv.DictReader(f))


def stats(r: dict) -> dict:
    """The numbers of one sweep row: means over all runs and their 95% intervals."""
    out = {"runs": int(r["runs"]), "failures": int(r["solver_failures"]),
           "infeasible": int(r["infeasible_runs"]), "successful": int(r["successful_runs"]),
           "seed": r["seed"]}
    for name, col in (("rate", "rate_avg_bps_mean"), ("crb", "crb_m2_mean"), ("mse", "mse_m2"),
                      ("ratio", "mse_over_crb")):
        out[name] = num(r[col])
        if name == "ratio":
            out[name + "_ci"] = (num(r["mse_over_crb_ci_lo"]), num(r["mse_over_crb_ci_hi"]))
        else:
            out[name + "_ci"] = (num(r[col + "_ci_lo"]), num(r[col + "_ci_hi"]))
    return out


def g(x: float, digits: int = 4) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if math.isinf(x):
        return "inf"
    return f"{x:.{digits}g}"


def ci(pair, scale=1.0, digits=4) -> str:
    lo, hi = pair
    if math.isnan(lo) or math.isnan(hi):
        return "[-]"
    return f"[{g(lo / scale, digits)}, {g(hi / scale, digits)}]"


def against_comm(s: dict, comm: dict) -> dict:
    """Rate loss and CRB factor against comm-only, with conservative intervals."""
    loss = 1 - s["rate"] / comm["rate"]
    loss_ci = (1 - s["rate_ci"][1] / comm["rate_ci"][0], 1 - s["rate_ci"][0] / comm["rate_ci"][1])
    factor = comm["crb"] / s["crb"]
    factor_ci = (comm["crb_ci"][0] / s["crb_ci"][1], comm["crb_ci"][1] / s["crb_ci"][0])
    mse_factor = comm["mse"] / s["mse"]
    mse_factor_ci = (comm["mse_ci"][0] / s["mse_ci"][1], comm["mse_ci"][1] / s["mse_ci"][0])
    return {"loss": loss, "loss_ci": loss_ci, "factor": factor, "factor_ci": factor_ci,
            "mse_factor": mse_factor, "mse_factor_ci": mse_factor_ci}


def verdict(c: dict) -> str:
    """yes: both bounds met with the intervals; no: one missed with the intervals; else open."""
    if c["loss_ci"][1] <= LOSS_MAX and c["factor_ci"][0] >= CRB_FACTOR:
        return "**yes**"
    if c["loss_ci"][0] > LOSS_MAX or c["factor_ci"][1] < CRB_FACTOR:
        return "no"
    return "undecided (an interval straddles a bound)"


def beats(s: dict, straight: dict) -> str:
    """Both rate and CRB better than straight with the 95% intervals apart."""
    rate = s["rate_ci"][0] > straight["rate_ci"][1]
    crb = s["crb_ci"][1] < straight["crb_ci"][0]
    rate_worse = s["rate_ci"][1] < straight["rate_ci"][0]
    crb_worse = s["crb_ci"][0] > straight["crb_ci"][1]
    if rate and crb:
        return "**both better**"
    parts = [("rate better" if rate else "rate worse" if rate_worse else "rate tied"),
             ("CRB better" if crb else "CRB worse" if crb_worse else "CRB tied")]
    return ", ".join(parts)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=100, help="runs of the confirmed points")
    ap.add_argument("--screen-runs", type=int, default=20, help="runs of the eta screening")
    ap.add_argument("--energies", default="10000,30000", help="E_tot values, J")
    ap.add_argument("--method", default="direct", choices=["sca", "direct", "sca+direct"])
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--isac", default=str(ROOT / "build" / "release" / "app" / "isac"))
    ap.add_argument("--out", default=str(ROOT / "results" / "headline"))
    ap.add_argument("--docs", action="store_true", help="also write the section of docs/RESULTS.md")
    ap.add_argument("--report-only", action="store_true",
                    help="run nothing: rebuild the report from the outputs of an earlier run")
    args = ap.parse_args()
    if args.runs < 2 or args.screen_runs < 2 or args.jobs < 1:
        ap.error("--runs and --screen-runs must be >= 2 (an interval needs two runs), --jobs >= 1")
    energies = [e for e in args.energies.split(",") if e]
    try:
        [float(e) for e in energies]
    except ValueError:
        ap.error(f"--energies = '{args.energies}': expected numbers separated by commas")
    if not Path(args.isac).is_file():
        ap.error(f"--isac {args.isac}: no such program (build first: cmake --build --preset release)")
    out = Path(args.out)
    if (out / "raw").exists() and not args.report_only:
        shutil.rmtree(out / "raw")
    times_file = out / "raw" / "times.json"
    isac, m, t_start = args.isac, args.method, time.monotonic()
    load_start = " ".join(f"{x:.2f}" for x in os.getloadavg())

    # 1. benchmarks, and 2. the eta screening (independent of step 1's numbers).
    bench = Sweep(isac, out, "benchmarks", "uav.energy_j", energies, ["comm-only", "straight"],
                  args.runs, m, 1, {})
    screen = {(sc, e): Sweep(isac, out, f"screen-{sc}-{e}", "design.eta",
                             [repr(x) for x in ETA_GRID[sc]], ["tradeoff"], args.screen_runs, m,
                             1, {"uav.energy_j": e, "design.scaling": sc})
              for sc in ETA_GRID for e in energies}
    wall1 = 0.0 if args.report_only else run_all(
        bench.cmds + [c for s in screen.values() for c in s.cmds], args.jobs)
    base = {}
    for r in bench.rows():
        base[(r["value"], r["approach"])] = stats(r)
    comm = {e: base[(e, "comm-only")] for e in energies}
    straight = {e: base[(e, "straight")] for e in energies}
    screened = {}  # (scaling, energy) -> [(eta, stats)]
    for (sc, e), s in screen.items():
        screened[(sc, e)] = [(float(r["value"]), stats(r)) for r in s.rows()]

    # Selection: the eta with the lowest CRB among the screened rate losses <= 5%.
    chosen = {}
    for (sc, e), rows in screened.items():
        ok = [(eta, s) for eta, s in rows if 1 - s["rate"] / comm[e]["rate"] <= LOSS_MAX]
        chosen[(sc, e)] = min(ok, key=lambda t: t[1]["crb"])[0] if ok else None

    # 3. confirmation (base seed 2): chosen etas and both constrained rules.
    confirm = {}
    for (sc, e), eta in chosen.items():
        if eta is not None:
            confirm[(sc, e)] = Sweep(isac, out, f"confirm-{sc}-{e}", "design.eta", [repr(eta)],
                                     ["tradeoff"], args.runs, m, 2,
                                     {"uav.energy_j": e, "design.scaling": sc})
    for e in energies:
        confirm[("fraction", e)] = Sweep(
            isac, out, f"confirm-floor-fraction-{e}", "uav.energy_j", [e], ["tradeoff"],
            args.runs, m, 2, {"design.objective": "rate-floor",
                              "design.rate_floor_fraction": repr(FLOOR_FRACTION)})
        floor = FLOOR_FRACTION * comm[e]["rate"]
        confirm[("fixed", e)] = Sweep(
            isac, out, f"confirm-floor-fixed-{e}", "uav.energy_j", [e], ["tradeoff"], args.runs, m,
            2, {"design.objective": "rate-floor", "design.rate_floor_bps": f"{floor:.6g}"})
    wall2 = 0.0 if args.report_only else run_all(
        [c for s in confirm.values() for c in s.cmds], args.jobs)
    confirmed = {k: stats(s.rows()[0]) for k, s in confirm.items()}
    wall = time.monotonic() - t_start
    load_end = " ".join(f"{x:.2f}" for x in os.getloadavg())
    if args.report_only:  # the times and loads of the run that made the outputs
        t = json.loads(times_file.read_text())
        wall, wall1, wall2, load_start, load_end = (t["wall"], t["wall1"], t["wall2"],
                                                    t["load_start"], t["load_end"])
    else:
        times_file.write_text(json.dumps({"wall": wall, "wall1": wall1, "wall2": wall2,
                                          "load_start": load_start, "load_end": load_end}))

    # ---- the report --------------------------------------------------------------------------
    cmd = ("python3 scripts/headline.py" + (f" --runs {args.runs}" if args.runs != 100 else "")
           + (f" --screen-runs {args.screen_runs}" if args.screen_runs != 20 else "")
           + (f" --energies {args.energies}" if args.energies != "10000,30000" else "")
           + (f" --method {m}" if m != "direct" else "") + (" --docs" if args.docs else ""))
    md = ["## The headline tested as one claim (issue 9)", "",
          MARK_BEGIN, "",
          f"Generated by `{cmd}` (do not edit by hand; rerun). Method `{m}`, Fig. 6's scenario "
          f"(N_stg = 25, a = 10), E_tot = {', '.join(f'{float(e) / 1e3:g} kJ' for e in energies)} "
          f"(the energies of Fig. 8, within Fig. 6's 10-40 kJ). Runs per point: comm-only, "
          f"straight and every confirmed design {args.runs}; eta screening {args.screen_runs}. "
          "Every point has its own noise seed (isac sweep's per-point seeds); the confirmed "
          "designs are rerun with base seed 2, apart from the screening (base seed 1) that chose "
          "them. Brackets: 95% percentile bootstrap intervals over a point's runs (2000 "
          "resamples). Loss and CRB factor against comm-only: the point value, and in brackets "
          "the range the two points' 95% intervals allow (conservative). MSE and CRB in m^2, "
          f"rate in Mbit/s. Wall time {wall:.0f} s ({wall1:.0f} s benchmarks and screening, "
          f"{wall2:.0f} s confirmation; {args.jobs} isac processes at a time on "
          f"{os.cpu_count()} cores; load average {load_start} at the start, {load_end} at the "
          "end).", "",
          f"**Claim 1**: a design with CRB <= comm-only's / {CRB_FACTOR:g} at a rate loss "
          f"<= {100 * LOSS_MAX:g}%. Verdict yes when both bounds hold over the whole "
          "conservative ranges, no when one fails over its whole range.", ""]
    rows_csv = []
    header = ["E_tot (kJ)", "design", "eta / floor", "runs", "rate (Mbit/s)", "rate loss",
              "CRB (m^2)", "comm-only CRB / CRB", "MSE (m^2)", "comm-only MSE / MSE",
              "failures / infeasible", "verdict"]
    md.append("| " + " | ".join(header) + " |")
    md.append("|" + "---|" * len(header))
    answers = {}
    for e in energies:
        c = comm[e]
        md.append(f"| {float(e) / 1e3:g} | comm-only | - | {c['runs']} | {g(c['rate'] / 1e6)} "
                  f"{ci(c['rate_ci'], 1e6)} | 0 | {g(c['crb'])} {ci(c['crb_ci'])} | 1 | "
                  f"{g(c['mse'])} {ci(c['mse_ci'])} | 1 | {c['failures']} / {c['infeasible']} | - |")
        designs = [("rate-floor, fraction rule", "fraction",
                    f"{FLOOR_FRACTION:g} x each stage's comm-only"),
                   ("rate-floor, fixed floor", "fixed",
                    f"{FLOOR_FRACTION * c['rate'] / 1e6:.4g} Mbit/s")]
        designs += [(f"weighted, {sc} scaling", sc,
                     f"eta {g(chosen[(sc, e)])}" if chosen[(sc, e)] is not None else None)
                    for sc in ETA_GRID]
        for label, key, what in designs:
            if what is None:
                md.append(f"| {float(e) / 1e3:g} | {label} | no eta of {ETA_GRID[key]} within "
                          f"{100 * LOSS_MAX:g}% (screening) | - | - | - | - | - | - | - | - | no |")
                answers[(key, e)] = "no"
                continue
            s = confirmed[(key, e)]
            a = against_comm(s, c)
            v = verdict(a)
            answers[(key, e)] = v
            md.append(
                f"| {float(e) / 1e3:g} | {label} | {what} | {s['runs']} | {g(s['rate'] / 1e6)} "
                f"{ci(s['rate_ci'], 1e6)} | {100 * a['loss']:.2f}% "
                f"[{100 * a['loss_ci'][0]:.2f}, {100 * a['loss_ci'][1]:.2f}]% | {g(s['crb'])} "
                f"{ci(s['crb_ci'])} | {g(a['factor'], 3)} {ci(a['factor_ci'], 1, 3)} | "
                f"{g(s['mse'])} {ci(s['mse_ci'])} | {g(a['mse_factor'], 3)} "
                f"{ci(a['mse_factor_ci'], 1, 3)} | {s['failures']} / {s['infeasible']} | {v} |")
            rows_csv.append({"claim": 1, "energy_j": e, "design": label, "setting": what,
                             "runs": s["runs"], "rate_avg_bps_mean": s["rate"],
                             "rate_ci_lo": s["rate_ci"][0], "rate_ci_hi": s["rate_ci"][1],
                             "crb_m2_mean": s["crb"], "crb_ci_lo": s["crb_ci"][0],
                             "crb_ci_hi": s["crb_ci"][1], "mse_m2": s["mse"],
                             "rate_loss": a["loss"], "crb_factor": a["factor"],
                             "solver_failures": s["failures"],
                             "infeasible_runs": s["infeasible"], "verdict": v.strip("*")})
    md.append("")
    md.append(
        "The two floor rules (docs/METHODS.md, \"Missions: how the bound is shared\"): the fixed "
        "floor binds the running mission mean at every stage, so stages that cannot reach it "
        "(the first ones: stage 1 flies from the base) are infeasible and fly their comm-only "
        "design (every such run counts as infeasible, column failures / infeasible), and the "
        "final mean meets the floor; the fraction rule (design.rate_floor_fraction) keeps every "
        "stage feasible, but its loss of up to 5% per stage, each measured from where the "
        "earlier stages left the UAV, compounds over the mission. Comm-only's MSE is dominated by "
        "runs whose MLE lands on the mirror image of the target (its hovering points lie nearly "
        "on a line; the CRB, a local bound, does not see this): the MSE factors are large for "
        "every design, the CRB factors are the test. At 10 kJ the mission is one stage, "
        "designed at the initial estimate (1200, 700) m, 1.16 km from the true target: sensing "
        "there barely changes the CRB at the truth.")
    md.append("")
    md.append("Screening (" + str(args.screen_runs) + " runs per eta, base seed 1): rate loss "
              "against comm-only and CRB factor comm-only / CRB, per scaling and eta; the "
              "selected eta (lowest CRB with a loss <= 5%) in bold.")
    md.append("")
    sh = ["E_tot (kJ)", "scaling"] + [f"eta {i + 1}" for i in range(4)]
    md.append("| " + " | ".join(sh) + " |")
    md.append("|" + "---|" * len(sh))
    for e in energies:
        for sc in ETA_GRID:
            cells = []
            for eta, s in screened[(sc, e)]:
                loss = 1 - s["rate"] / comm[e]["rate"]
                text = (f"{g(eta)}: loss {100 * loss:.1f}%, factor "
                        f"{g(comm[e]['crb'] / s['crb'], 3)}")
                cells.append(f"**{text}**" if eta == chosen[(sc, e)] else text)
            md.append(f"| {float(e) / 1e3:g} | {sc} | " + " | ".join(cells) + " |")
    md.append("")

    # Claim 2: against straight, every screened and confirmed trade-off design.
    md.append("**Claim 2** (the conclusion): \"the trade-off designs can considerably improve "
              "both the C&S performance comparing with a simple straight path\". A design is "
              "better (worse) on a metric when its 95% interval lies wholly above (below) "
              "straight's, tied when they overlap; the screened designs have "
              f"{args.screen_runs} runs, straight {args.runs}.")
    md.append("")
    h2 = ["E_tot (kJ)", "straight: rate (Mbit/s), CRB (m^2)", "design", "runs", "rate (Mbit/s)",
          "CRB (m^2)", "rate gain", "straight CRB / CRB", "against straight"]
    md.append("| " + " | ".join(h2) + " |")
    md.append("|" + "---|" * len(h2))
    n_both, n_all, best_both = 0, 0, {}
    for e in energies:
        st = straight[e]
        st_text = (f"{g(st['rate'] / 1e6)} {ci(st['rate_ci'], 1e6)}, {g(st['crb'])} "
                   f"{ci(st['crb_ci'])}")
        entries = [(f"{sc}, eta {g(eta)}", s) for sc in ETA_GRID for eta, s in screened[(sc, e)]]
        entries += [("rate-floor, fraction rule (confirmed)", confirmed[("fraction", e)]),
                    ("rate-floor, fixed floor (confirmed)", confirmed[("fixed", e)])]
        for label, s in entries:
            b = beats(s, st)
            n_all += 1
            gain, factor = s["rate"] / st["rate"] - 1, st["crb"] / s["crb"]
            if b.startswith("**both"):
                n_both += 1
                best_both[e] = max(best_both.get(e, (0, 0, "")), (factor, gain, label))
            md.append(f"| {float(e) / 1e3:g} | {st_text} | {label} | {s['runs']} | "
                      f"{g(s['rate'] / 1e6)} {ci(s['rate_ci'], 1e6)} | {g(s['crb'])} "
                      f"{ci(s['crb_ci'])} | {100 * gain:+.2f}% | {g(factor, 3)} | {b} |")
            rows_csv.append({"claim": 2, "energy_j": e, "design": label, "setting": "",
                             "runs": s["runs"], "rate_avg_bps_mean": s["rate"],
                             "rate_ci_lo": s["rate_ci"][0], "rate_ci_hi": s["rate_ci"][1],
                             "crb_m2_mean": s["crb"], "crb_ci_lo": s["crb_ci"][0],
                             "crb_ci_hi": s["crb_ci"][1], "mse_m2": s["mse"],
                             "rate_loss": math.nan, "crb_factor": math.nan,
                             "solver_failures": s["failures"],
                             "infeasible_runs": s["infeasible"], "verdict": b.strip("*")})
    md.append("")
    md.append("**Summary.** Claim 1: " + "; ".join(
        f"{float(e) / 1e3:g} kJ: " + (", ".join(k for k in ("fraction", "fixed", *ETA_GRID)
                                               if answers.get((k, e), "").startswith("**yes"))
                                      or "no design")
        + " meets both bounds (largest CRB factor at <= 5% loss: "
        + best_factor(confirmed, comm[e], e) + ")" for e in energies)
        + f". Claim 2: {n_both} of {n_all} trade-off designs beat straight on both metrics"
        + ("; the largest CRB factor among them: " + "; ".join(
            f"{float(e) / 1e3:g} kJ {best_both[e][2]}: straight CRB / CRB {g(best_both[e][0], 3)} "
            f"at {100 * best_both[e][1]:+.2f}% rate" for e in energies if e in best_both)
           if best_both else "") + ". The intervals cover the Monte Carlo noise only: the "
        "designs barely depend on the noise (many intervals have zero width), so \"better\" "
        "here can mean a difference of 0.1%; the factor and gain columns show the size.")
    md.append("")
    md.append(MARK_END)
    text = "\n".join(md) + "\n"
    out.mkdir(parents=True, exist_ok=True)
    (out / "headline.md").write_text(text)
    with open(out / "headline.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows_csv[0].keys()))
        w.writeheader()
        w.writerows(rows_csv)
    if args.docs:
        write_docs_section(ROOT / "docs" / "RESULTS.md", text)
    print(text)
    print(f"headline: {out}/headline.md, headline.csv ({wall:.0f} s)")
    return 0


def best_factor(confirmed: dict, comm: dict, e: str) -> str:
    """The confirmed design with the largest CRB factor among those within the rate loss."""
    best = None
    for (key, energy), s in confirmed.items():
        if energy != e:
            continue
        a = against_comm(s, comm)
        if a["loss"] <= LOSS_MAX and (best is None or a["factor"] > best[0]):
            best = (a["factor"], a["loss"], key)
    if best is None:
        return "none within the loss"
    name = {"fraction": "rate-floor, fraction rule",
            "fixed": "rate-floor, fixed floor"}.get(best[2], f"{best[2]} scaling")
    return f"{g(best[0], 3)}x, {name}, loss {100 * best[1]:.2f}%"


def write_docs_section(path: Path, section: str) -> None:
    """Replaces the marked section of docs/RESULTS.md (with its heading), or appends it."""
    old = path.read_text() if path.exists() else ""
    begin = old.find(MARK_BEGIN)
    if begin >= 0:
        head = old.rfind("\n## ", 0, begin)
        end = old.find(MARK_END, begin)
        end = len(old) if end < 0 else end + len(MARK_END) + 1
        new = old[:head + 1 if head >= 0 else begin] + section + old[end:]
    else:
        new = old.rstrip("\n") + "\n\n" + section
    tmp = path.with_suffix(".md.tmp")
    tmp.write_text(new)
    os.replace(tmp, path)


if __name__ == "__main__":
    sys.exit(main())
