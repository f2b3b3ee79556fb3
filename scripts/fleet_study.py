#!/usr/bin/env python3
"""The fleet study of issue 10: at a fixed total energy, the target's CRB and the user's rate
against the number of UAVs (1, 2, 3) and, for two UAVs, against their least separation.

    python3 scripts/fleet_study.py [--runs R] [--energy-total J] [--method direct]
                                   [--jobs J] [--isac PATH] [--out DIR] [--docs]

The set-up (docs/MULTI_UAV.md "The study"): the default scene (Fig. 4: user at [1300, 1200] m,
target at [200, 1300] m, initial guess [1200, 700] m, eta 0.8, N_stg 25), one user served by
every UAV (each UAV its own channel of B Hz, so the user receives the sum of the UAVs' rates:
the table gives that sum and the rate per channel), the UAVs leaving one depot from bases
100 m apart along y = 100 m, and the total energy split evenly (E_tot / U each).
  - UAVs: U = 1, 2, 3 at a separation of 50 m, N_stg = 25; and again with N_stg = 25, 15, 10
    (about as many hovering points per stage for the fleet, so about as many re-plans).
  - Separation: U = 2 from bases 600 m apart, d_min = 0 ... 600 m.
Every point flies R missions (`isac mission`, measurement seeds of its own: a fresh seed per
point), and reports the mean CRB at the true target (m^2), the MSE of the fused estimate (m^2),
the user's received rate and the rate per channel (Mbit/s), and the least distance between
UAVs (m), with 95% percentile-bootstrap intervals (2000 resamples); missions with a solver
failure are counted apart and left out of the means (and shown).

Writes DIR/fleet_study.csv (one row per mission), DIR/fleet_study.md (the tables) and the
PNGs DIR/fleet_uavs.png, DIR/fleet_uavs_replan.png and DIR/fleet_separation.png (gnuplot); --docs also copies the
tables to docs/results/fleet_study.md and the PNGs to docs/figures/.
Exit 2: bad usage; 1: an isac command failed (exit other than 0 or 3).
"""
from __future__ import annotations

import argparse
import csv
import hashlib
import json
import math
import random
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from repro.common import ROOT  # noqa: E402
from repro.plot import gp_num  # noqa: E402
from repro.run import CommandFailed, Task, run_tasks, uptime_text  # noqa: E402
from repro.tables import fmt, md_table  # noqa: E402

DEPOT_Y = 100.0
DEPOT_X0 = 100.0
DEPOT_STEP = 100.0  # m between neighbouring bases at the depot
UAV_COUNTS = [1, 2, 3]
UAV_COUNT_SEPARATION = 50.0  # m
# The same study with shorter stages for more UAVs: about as many hovering points per stage
# (U = 1: 5, U = 2: 2 x 3, U = 3: 3 x 2), so the fleet re-plans about as often as one UAV
# (with N_stg = 25 each, three UAVs of 20 kJ fly two stages and re-plan once; one of 60 kJ six).
REPLAN_STAGE = {1: 25, 2: 15, 3: 10}
SEPARATION_BASES = [[100.0, 100.0], [700.0, 100.0]]  # 600 m apart: room for every d_min below
SEPARATIONS = [0.0, 100.0, 200.0, 300.0, 450.0, 600.0]
BOOTSTRAP_RESAMPLES = 2000


def scenario_toml(bases: list[list[float]], energy_each: float, separation: float,
                  n_stage: int) -> str:
    """A fleet scenario: the default scene with U UAVs at `bases` serving user 0."""
    lines = ["# written by scripts/fleet_study.py", "[design]",
             f"min_separation_m = {separation!r}", f"n_stage = {n_stage}", ""]
    for b in bases:
        lines += ["[[uav]]", f"base = [{b[0]!r}, {b[1]!r}]", f"energy_j = {energy_each!r}",
                  "user = 0", ""]
    lines += ["[[user]]", "position = [1300.0, 1200.0]", "",
              "[[target]]", "position = [200.0, 1300.0]", "guess = [1200.0, 700.0]", ""]
    return "\n".join(lines)


def point_seed(label: str) -> int:
    """A fresh seed per study point (runs use seed + run), independent of the point order."""
    return int.from_bytes(hashlib.sha256(label.encode()).digest()[:6], "big")


def bootstrap_ci(values: list[float], seed: int) -> tuple[float, float]:
    """95% percentile bootstrap of the mean."""
    if len(values) < 2:
        return (math.nan, math.nan)
    rng = random.Random(seed)
    n = len(values)
    means = sorted(statistics.fmean(rng.choices(values, k=n)) for _ in range(BOOTSTRAP_RESAMPLES))
    return (means[int(0.025 * BOOTSTRAP_RESAMPLES)], means[int(0.975 * BOOTSTRAP_RESAMPLES) - 1])


def run_row(result_path: Path, point: dict, run: int, seed: int) -> dict:
    r = json.loads(result_path.read_text())
    # The fields every result.json has from schema_version 2 on, for one UAV as for several.
    target = r["targets"][0]
    n_uavs = len(r["uavs"])
    received = sum(u["rate_avg_bps"] for u in r["uavs"] if u["user"] == 0)
    err = target.get("estimate_error_m")
    min_distance = r["metrics"].get("min_distance_m")  # a fleet's; none for one UAV
    return {
        "study": point["study"], "uavs": n_uavs, "separation_m": point["separation"],
        "n_stage": point["n_stage"],
        "energy_each_j": point["energy_each"], "run": run, "seed": seed,
        "solver_failure": int(bool(r["solver_failure"])),
        "crb_m2": target["crb_m2"] if target["crb_m2"] is not None else math.inf,
        "sq_error_m2": err * err if err is not None else math.nan,
        "received_rate_bps": received,
        "rate_per_channel_bps": received / n_uavs,
        "min_distance_m": min_distance if min_distance is not None else math.inf,
        "energy_j": r["metrics"]["energy_j"],
        "stages": len(r["stages"]),
    }


def summarise(rows: list[dict], seed: int) -> dict:
    ok = [r for r in rows if not r["solver_failure"]]
    out = {"runs": len(rows), "failures": len(rows) - len(ok)}
    for name in ["crb_m2", "sq_error_m2", "received_rate_bps", "rate_per_channel_bps",
                 "min_distance_m", "energy_j", "stages"]:
        vals = [r[name] for r in ok if math.isfinite(r[name])]
        out[name] = statistics.fmean(vals) if vals else math.nan
        out[name + "_ci"] = bootstrap_ci(vals, seed)
    return out


def with_ci(s: dict, name: str, scale=1.0) -> str:
    lo, hi = s[name + "_ci"]
    if math.isnan(lo):
        return fmt(s[name] * scale)
    return f"{fmt(s[name] * scale)} [{fmt(lo * scale)}, {fmt(hi * scale)}]"


def gnuplot(script: str, png: Path) -> bool:
    if shutil.which("gnuplot") is None:
        print("warning: gnuplot missing, no PNG", file=sys.stderr)
        return False
    r = subprocess.run(["gnuplot"], input=script, text=True, capture_output=True)
    if r.returncode != 0:
        print(f"warning: gnuplot failed for {png.name}: {r.stderr.strip()[:300]}", file=sys.stderr)
        return False
    return True


def plot(points: list[dict], study: str, xname: str, xlabel: str, png: Path) -> None:
    data = png.with_suffix(".dat")
    with open(data, "w") as f:
        for p in points:
            if p["study"] != study:
                continue
            s = p["summary"]
            f.write(" ".join(gp_num(v) for v in [
                p[xname], s["crb_m2"], *s["crb_m2_ci"], s["sq_error_m2"], *s["sq_error_m2_ci"],
                s["received_rate_bps"] / 1e6, *(v / 1e6 for v in s["received_rate_bps_ci"]),
                s["rate_per_channel_bps"] / 1e6,
                *(v / 1e6 for v in s["rate_per_channel_bps_ci"])]) + "\n")
    q = str(data).replace("'", "''")
    script = f"""set terminal pngcairo size 900,800 font ',11'
set output '{str(png).replace("'", "''")}'
set multiplot layout 2,1
set grid
set key outside right
set offsets graph 0.04, graph 0.04, 0, 0
set xlabel '{xlabel}'
set logscale y
set ylabel 'm^2'
set title 'Target: CRB at the true position and MSE of the fused MLE (95% bootstrap CI)'
plot '{q}' using 1:2:3:4 with yerrorlines lw 2 pt 7 title 'CRB', \\
     '{q}' using 1:5:6:7 with yerrorlines lw 2 pt 5 dt 2 title 'MSE'
unset logscale y
set ylabel 'Mbit/s'
set title 'User: received rate (sum over its UAVs) and rate per UAV channel'
plot '{q}' using 1:8:9:10 with yerrorlines lw 2 pt 7 title 'received', \\
     '{q}' using 1:11:12:13 with yerrorlines lw 2 pt 5 dt 2 title 'per channel'
unset multiplot
"""
    gnuplot(script, png)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=20, help="missions per point (default 20)")
    ap.add_argument("--energy-total", type=float, default=60000.0,
                    help="energy of the whole fleet, J, split evenly (default 60000)")
    ap.add_argument("--method", default="direct", choices=["direct", "sca"])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--isac", default=str(ROOT / "build" / "release" / "app" / "isac"))
    ap.add_argument("--out", default=str(ROOT / "results" / "fleet_study"))
    ap.add_argument("--docs", action="store_true",
                    help="also write docs/results/fleet_study.md and docs/figures/fleet_*.png")
    args = ap.parse_args()
    if args.runs < 2 or args.runs > 10000:
        ap.error(f"--runs {args.runs}: expected 2 to 10000 (an interval needs two runs)")
    if not (args.energy_total > 0 and math.isfinite(args.energy_total)):
        ap.error(f"--energy-total {args.energy_total}: expected a positive number of J")
    if args.jobs < 1:
        ap.error(f"--jobs {args.jobs}: expected >= 1")
    if not Path(args.isac).is_file():
        ap.error(f"--isac {args.isac}: no such program (build first: scripts/run.sh)")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    points = []
    for u in UAV_COUNTS:
        bases = [[DEPOT_X0 + i * DEPOT_STEP, DEPOT_Y] for i in range(u)]
        points.append({"study": "uavs", "uavs": u, "separation": UAV_COUNT_SEPARATION,
                       "bases": bases, "n_stage": 25})
        points.append({"study": "uavs-replan", "uavs": u, "separation": UAV_COUNT_SEPARATION,
                       "bases": bases, "n_stage": REPLAN_STAGE[u]})
    for d in SEPARATIONS:
        points.append({"study": "separation", "uavs": 2, "separation": d,
                       "bases": SEPARATION_BASES, "n_stage": 25})
    tasks, plan = [], []
    for p in points:
        p["energy_each"] = args.energy_total / p["uavs"]
        label = f"{p['study']}-u{p['uavs']}-d{p['separation']:g}-n{p['n_stage']}"
        p["label"] = label
        folder = out / label
        folder.mkdir(parents=True, exist_ok=True)
        scenario = folder / "scenario.toml"
        scenario.write_text(scenario_toml(p["bases"], p["energy_each"], p["separation"],
                                          p["n_stage"]))
        base_seed = point_seed(f"{label};energy={args.energy_total!r};method={args.method}")
        for run in range(args.runs):
            seed = base_seed + run
            run_dir = folder / f"run{run:04d}"
            cmd = [args.isac, "mission", "--scenario", str(scenario), "--method", args.method,
                   "--seed", str(seed), "--set", "design.horizon=stage",  # as measured
                   "--quiet", "--out", str(run_dir)]
            tasks.append(Task(f"{label} run {run}", cmd, run_dir / "log.txt",
                              cost=p["uavs"]))
            plan.append((p, run, seed, run_dir))
    t0 = time.monotonic()
    print(f"fleet study: {len(points)} points x {args.runs} missions ({len(tasks)}), "
          f"{args.jobs} jobs", file=sys.stderr)
    try:
        run_tasks(tasks, args.jobs, verbose=False)
    except CommandFailed as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    wall = time.monotonic() - t0

    rows = [run_row(d / "result.json", p, run, seed) for p, run, seed, d in plan]
    with open(out / "fleet_study.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    for p in points:
        mine = [r for r, (q, *_) in zip(rows, plan) if q is p]
        p["summary"] = summarise(mine, point_seed(p["label"] + ";bootstrap"))

    def table(study: str, first: str, key: str) -> str:
        body = []
        for p in points:
            if p["study"] != study:
                continue
            s = p["summary"]
            body.append([fmt(p[key]), fmt(p["energy_each"]), p["n_stage"], fmt(s["stages"]),
                         with_ci(s, "crb_m2"),
                         with_ci(s, "sq_error_m2"), with_ci(s, "received_rate_bps", 1e-6),
                         with_ci(s, "rate_per_channel_bps", 1e-6), with_ci(s, "min_distance_m"),
                         f"{s['runs'] - s['failures']}/{s['runs']}", s["failures"]])
        return md_table([first, "energy per UAV (J)", "N_stg", "stages", "CRB (m^2)", "MSE (m^2)",
                         "received rate (Mbit/s)", "per channel (Mbit/s)",
                         "least distance (m)", "runs used", "solver failures"], body)

    cmd_line = (f"python3 scripts/fleet_study.py --runs {args.runs} --energy-total "
                f"{args.energy_total:g} --method {args.method}" + (" --docs" if args.docs else ""))
    md = "\n".join([
        "# Fleet study (issue 10): number of UAVs and separation at a fixed total energy", "",
        f"Reproduce: `{cmd_line}` ({len(tasks)} missions, {wall:.0f} s wall with "
        f"{args.jobs} jobs; {uptime_text()}).", "",
        f"Total energy {args.energy_total:g} J split evenly; method {args.method}; every point "
        f"{args.runs} missions with its own seeds; means over the missions without a solver "
        "failure, 95% percentile-bootstrap intervals (2000 resamples); one user served by every "
        "UAV (received = sum over the UAVs' channels, per channel = received / U); CRB at the "
        "true target over every UAV's hovering points; MSE of the fused MLE.", "",
        f"## Number of UAVs (bases 100 m apart at the depot, separation "
        f"{UAV_COUNT_SEPARATION:g} m)", "",
        table("uavs", "UAVs", "uavs"), "",
        "![CRB, MSE and rate against the number of UAVs](../figures/fleet_uavs.png)", "",
        "## Number of UAVs, re-planning about as often (N_stg 25, 15, 10: about 5-6 hovering "
        "points per stage for the whole fleet)", "",
        table("uavs-replan", "UAVs", "uavs"), "",
        "![CRB, MSE and rate against the number of UAVs, shorter stages]"
        "(../figures/fleet_uavs_replan.png)", "",
        "## Separation (two UAVs from bases 600 m apart)", "",
        table("separation", "d_min (m)", "separation"), "",
        "![CRB, MSE and rate against the separation](../figures/fleet_separation.png)", ""])
    (out / "fleet_study.md").write_text(md)
    plot(points, "uavs", "uavs", "number of UAVs", out / "fleet_uavs.png")
    plot(points, "uavs-replan", "uavs", "number of UAVs (N_stg 25, 15, 10)",
         out / "fleet_uavs_replan.png")
    plot(points, "separation", "separation", "least separation between the UAVs (m)",
         out / "fleet_separation.png")
    print(md)
    if args.docs:
        (ROOT / "docs" / "results").mkdir(parents=True, exist_ok=True)
        (ROOT / "docs" / "results" / "fleet_study.md").write_text(md)
        for name in ["fleet_uavs.png", "fleet_uavs_replan.png", "fleet_separation.png"]:
            if (out / name).is_file():
                shutil.copy(out / name, ROOT / "docs" / "figures" / name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
