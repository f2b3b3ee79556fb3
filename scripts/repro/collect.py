"""Collecting: the outputs of the isac commands (sweep.csv after `isac merge`, result.json)
read into the rows of a figure, the figure's CSVs written from them, and the selections of
rows that the claims and the plots share. Numbers are read as isac writes them (isac.number
for CSV cells and value texts, isac.json_number for JSON); a sweep's points are checked against
the planned ones (isac expanded its --values)."""
from __future__ import annotations

import csv
import json
import math
import subprocess
from pathlib import Path

from .common import ROOT, ratio
from .isac import json_number, number
from .plan import Figure, variant_of
from .run import CommandFailed

SWEEP_COLUMNS = ["figure", "sweep", "variant", "label", "key", "value", "approach", "method", "eta", "runs",
                 "mse_m2", "grid_mse_m2", "crb_m2_mean", "mse_over_crb", "rate_avg_bps_mean",
                 "energy_j_mean", "hover_points_mean", "waypoints_mean", "solve_s_mean",
                 "solver_failures", "source"] + [
                     "infeasible_runs", "successful_runs", "seed",
                     "mse_m2_ci_lo", "mse_m2_ci_hi", "crb_m2_mean_ci_lo", "crb_m2_mean_ci_hi",
                     "mse_over_crb_ci_lo", "mse_over_crb_ci_hi", "rate_avg_bps_mean_ci_lo",
                     "rate_avg_bps_mean_ci_hi", "mse_m2_successful", "crb_m2_mean_successful",
                     "mse_over_crb_successful", "rate_avg_bps_mean_successful",
                     "gross_error_runs", "mse_m2_without_gross"]

# ---- the statistics of a sweep row (issue 9: intervals, failures apart) -----------------------

STAT_FIELDS = ["mse_m2_ci_lo", "mse_m2_ci_hi", "crb_m2_mean_ci_lo", "crb_m2_mean_ci_hi",
               "mse_over_crb_ci_lo", "mse_over_crb_ci_hi", "rate_avg_bps_mean_ci_lo",
               "rate_avg_bps_mean_ci_hi", "mse_m2_successful", "crb_m2_mean_successful",
               "mse_over_crb_successful", "rate_avg_bps_mean_successful",
               "mse_m2_without_gross"]


def sweep_stats(r: dict) -> dict:
    """The counts, 95% bootstrap intervals and successful-run means of an isac sweep row
    (nan when the row comes from an older sweep.csv without them)."""
    out = {"infeasible_runs": int(r.get("infeasible_runs") or 0),
           "successful_runs": int(r["successful_runs"]) if r.get("successful_runs") else -1,
           "seed": r.get("seed", ""),
           # runs whose squared error passed 25 x their CRB (isac counts them: a mirror image)
           "gross_error_runs": int(r["gross_error_runs"]) if r.get("gross_error_runs") else -1}
    for f in STAT_FIELDS:
        out[f] = number(r[f]) if r.get(f) not in (None, "") else math.nan
    return out


def collect_sweep(fig: Figure, entry, method, out: Path, n_points: int) -> None:
    # All n shards by name: merge names a missing one instead of merging a partial sweep.
    shards = [out / f"sweep-shard-{p}-of-{n_points}.csv" for p in range(1, n_points + 1)]
    if n_points > 1 and not fig.args.report_only:
        subprocess.run([str(fig.args.isac), "merge", *map(str, shards), "--out", str(out)],
                       check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
    with open(out / "sweep.csv") as f:
        rows = list(csv.DictReader(f))
    if len(rows) != n_points:
        raise CommandFailed(f"{out}/sweep.csv has {len(rows)} rows, expected {n_points}")
    # isac sweep expanded the spec itself: its points must be the planned ones (the labels).
    planned = [(v, a) for v in fig.values(entry) for a in entry["approaches"]]
    got = [(r["value"], r["approach"]) for r in sorted(rows, key=lambda r: int(r["point"]))]
    if got != planned:
        raise CommandFailed(f"{out}/sweep.csv: isac sweep --values {fig.spec(entry)!r} gave the "
                            f"points {got}, reproduce planned {planned}")
    for r in rows:
        mse, crb = number(r["mse_m2"]), number(r["crb_m2_mean"])
        fig.failures += int(r["solver_failures"])
        fig.sweep_rows.append({
            "figure": fig.number, "sweep": entry["name"], "variant": variant_of(entry),
            "label": entry.get("label", entry["name"]), "key": r["key"], "value": r["value"],
            "approach": r["approach"],
            "method": "-" if entry.get("method_independent") else r["method"],
            "eta": number(r["eta"]), "runs": int(r["runs"]), "mse_m2": mse,
            "grid_mse_m2": number(r["grid_mse_m2"]), "crb_m2_mean": crb,
            "mse_over_crb": ratio(mse, crb), "rate_avg_bps_mean": number(r["rate_avg_bps_mean"]),
            "energy_j_mean": number(r["energy_j_mean"]),
            "hover_points_mean": number(r["hover_points_mean"]),
            "waypoints_mean": number(r["waypoints_mean"]), "solve_s_mean": number(r["solve_s_mean"]),
            "solver_failures": int(r["solver_failures"]),
            "source": str(out.relative_to(fig.args.out)) + "/sweep.csv", **sweep_stats(r)})


def path_stats(res: dict) -> dict:
    sc = res["scenario"]
    base = sc["uav"]["base"]
    user, target = sc["scene"]["user"], res["target_true"]
    pts = [base] + res["waypoints"]
    length = sum(math.dist(pts[i], pts[i + 1]) for i in range(len(pts) - 1))
    wps = res["waypoints"]
    mean_user = sum(math.dist(p, user) for p in wps) / len(wps) if wps else math.nan
    hov = [wps[i - 1] for i in res["hover_indices"]]
    dists = [math.dist(p, target) for p in hov]
    angles = sorted(math.degrees(math.atan2(p[1] - target[1], p[0] - target[0])) % 360 for p in hov)
    if len(angles) >= 2:
        gaps = [angles[i + 1] - angles[i] for i in range(len(angles) - 1)]
        gaps.append(360 - angles[-1] + angles[0])
        spread = 360 - max(gaps)
    else:
        spread = 0.0
    return {"path_length_m": length, "mean_dist_user_m": mean_user,
            "mean_hover_dist_target_m": sum(dists) / len(dists) if dists else math.nan,
            "min_hover_dist_target_m": min(dists) if dists else math.nan,
            "hover_angle_spread_deg": spread}


MISSION_COLUMNS = ["figure", "mission", "variant", "key", "value", "approach", "method", "eta", "seed",
                   "waypoints", "hover_points", "stages", "crb_m2", "estimate_error_m",
                   "rate_avg_bps", "energy_j", "path_length_m", "mean_dist_user_m",
                   "mean_hover_dist_target_m", "min_hover_dist_target_m",
                   "hover_angle_spread_deg", "iterations", "solve_s", "solver_failure"]


def collect_mission(fig: Figure, entry, method, value, out: Path) -> None:
    with open(out / "result.json") as f:
        res = json.load(f)
    m = res["metrics"]
    row = {"figure": fig.number, "mission": entry["name"], "variant": variant_of(entry),
           "key": entry["key"], "value": value,
           "approach": res["approach"], "method": method, "eta": res["eta"], "seed": res["seed"],
           "waypoints": m["waypoints"], "hover_points": m["hover_points"],
           "stages": len(res["stages"]), "crb_m2": json_number(m["crb_m2"]),
           "estimate_error_m": json_number(m["estimate_error_m"]), "rate_avg_bps": m["rate_avg_bps"],
           "energy_j": m["energy_j"],
           "iterations": sum(s["iterations"] for s in res["stages"]),
           "solve_s": sum(s["solve_s"] for s in res["stages"]),
           "solver_failure": bool(res.get("solver_failure", False))}
    row.update(path_stats(res))
    fig.failures += int(row["solver_failure"])
    fig.missions.append(row)
    fig.paths[(entry["name"], method, value)] = res


def collect_solve(fig: Figure, entry, method, out: Path) -> None:
    with open(out) as f:
        res = json.load(f)
    res["variant"] = variant_of(entry)
    fig.solves[(entry["name"], method)] = res
    fig.failures += int(bool(res.get("solver_failure")))


def write_csv(path: Path, columns: list[str], rows: list[dict]) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for r in rows:
            w.writerow([("inf" if isinstance(r[c], float) and math.isinf(r[c]) else
                         (f"{r[c]:.10g}" if isinstance(r[c], float) else r[c])) for c in columns])


def write_sweep_csv(fig: Figure) -> None:
    """figN.csv of a figure with sweeps: one row per sweep point."""
    if fig.sweep_rows:
        write_csv(fig.dir / f"fig{fig.number}.csv", SWEEP_COLUMNS,
                  sorted(fig.sweep_rows, key=lambda r: (r["sweep"], r["method"],
                                                        float(r["value"]), r["approach"])))


def write_paths_csv(fig: Figure, path: Path) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["mission", "method", "key", "value", "index", "x_m", "y_m", "hover"])
        for (name, method, value), res in fig.paths.items():
            key = next(e["key"] for e in fig.cfg["missions"] if e["name"] == name)
            hov = set(res["hover_indices"])
            for i, (x, y) in enumerate(res["waypoints"], start=1):
                w.writerow([name, method, key, value, i, f"{x:.6g}", f"{y:.6g}", int(i in hov)])


# ---- selections of the collected rows (claims and plots) --------------------------------------

def sweep_series(fig: Figure, **match) -> list[dict]:
    rows = [r for r in fig.sweep_rows if all(r[k] == v for k, v in match.items())]
    return sorted(rows, key=lambda r: float(r["value"]))


def by_value(rows: list[dict]) -> dict:
    return {r["value"]: r for r in rows}


def variants(entries: list[dict]) -> list[str]:
    out = []
    for e in entries:
        if variant_of(e) not in out:
            out.append(variant_of(e))
    return out


def tradeoff_entries(fig: Figure) -> list[dict]:
    return [e for e in fig.cfg.get("sweep", []) if "tradeoff" in e["approaches"]]


def fig9_pairs(fig: Figure) -> list[tuple[str, dict, dict]]:
    """(variant, multi-stage entry, one-stage entry) per variant."""
    out = []
    for var in variants(fig.cfg["sweep"]):
        ms = next((e for e in fig.cfg["sweep"] if variant_of(e) == var
                   and "tradeoff" in e["approaches"]), None)
        one = next((e for e in fig.cfg["sweep"] if variant_of(e) == var
                    and "one-stage" in e["approaches"]), None)
        if ms and one:
            out.append((var, ms, one))
    return out


def mission_rows(fig: Figure, entry: dict, method: str) -> list[dict]:
    return sorted([r for r in fig.missions if r["mission"] == entry["name"]
                   and r["method"] == method], key=lambda r: number(r["value"]))


def paths_of(fig: Figure, entry: dict, method: str, label) -> list[tuple[str, dict]]:
    return [(label(v), r) for (n, m, v), r in fig.paths.items()
            if n == entry["name"] and m == method]
