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

import argparse
import csv
import datetime as _dt
import json
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import threading
import time
import tomllib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reproduce_slurm  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
EXPERIMENTS = ROOT / "experiments"
ALL_FIGURES = [4, 5, 6, 7, 8, 9]
# Fig. 5 may reuse Fig. 6's sensing-only rows, so 6 runs first when both are asked for.
ORDER = [4, 6, 5, 7, 8, 9]
SMOKE_RUNS = 3

# ---- thresholds of the verdicts (RESULTS.md prints them) -------------------------------------
T = {
    # "about an order of magnitude": the median ratio comm-only / trade-off MSE in this band
    "order_low": 3.0, "order_high": 30.0,
    # "more than two orders of magnitude": straight / trade-off MSE ratio at least this
    "two_orders": 100.0,
    # "small loss in rate": the trade-off loses at most this fraction of comm-only's rate
    "small_rate_loss": 0.20,
    # monotone trends: steps against the trend smaller than this relative size are ignored
    "flat_tol": 0.01,
    # a noisy Monte Carlo trend (MSE) counts as falling when at least this share of steps fall
    # and the last value is below the first
    "trend_share": 2 / 3,
    # the MLE is called efficient when MSE/CRB lies within this band
    "eff_low": 0.5, "eff_high": 2.0,
}

# The robust check "a sensing design's CRB below straight's" holds from this energy on; below it,
# straight (more hovering points: it flies slower) can be as good (measured, see RESULTS.md).
CHECK_MIN_ENERGY = 25000

APPROACH_COLOR = {"tradeoff": "#0060c0", "comm-only": "#d02020", "sensing-only": "#108010",
                  "straight": "#000000", "one-stage": "#b000b0"}
METHOD_COLOR = {"sca": "#0060c0", "direct": "#e07000"}
PALETTE = ["#0060c0", "#d02020", "#108010", "#e07000", "#8000a0", "#606060"]


# ---- small helpers ---------------------------------------------------------------------------

def num(s) -> float:
    if s is None:
        return math.inf
    if isinstance(s, (int, float)):
        return float(s)
    s = s.strip()
    if s in ("", "null"):
        return math.nan
    if s in ("inf", "+inf", "Infinity"):
        return math.inf
    return float(s)


def fmt(x, digits=4) -> str:
    if x is None:
        return "-"
    if isinstance(x, str):
        return x
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf"
    if x == 0:
        return "0"
    if x == int(x) and abs(x) < 1e7:
        return str(int(x))
    if abs(x) >= 1e5 or abs(x) < 1e-3:
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}g}"


def gp_num(x) -> str:
    """A number for a gnuplot data file (NaN for what cannot be drawn)."""
    x = float(x)
    return "NaN" if not math.isfinite(x) else repr(x)


def toml_value(v) -> str:
    """A Python value from tomllib back to TOML text for `--set key=value`."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return v
    if isinstance(v, (list, tuple)):
        return "[" + ",".join(toml_value(x) for x in v) + "]"
    raise ValueError(f"cannot pass {v!r} as a scenario value")


def flatten(table: dict, prefix="") -> dict:
    out = {}
    for k, v in table.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def parse_values(text) -> list[str]:
    """The value list of a sweep, as isac parses --values (a,b,c or first:last:step)."""
    if isinstance(text, list):
        return [toml_value(v) for v in text]
    text = str(text)
    if text.count(":") == 2:
        first, last, step = (float(p) for p in text.split(":"))
        out, v = [], first
        while v <= last + 1e-9 * abs(step):
            out.append(f"{v:g}")
            v += step
        return out
    return [p for p in text.split(",") if p]


def md_table(header: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for r in rows:
        lines.append("| " + " | ".join(fmt(c) for c in r) + " |")
    return "\n".join(lines)


def ratio(a, b) -> float:
    if b == 0 or not math.isfinite(b) or not math.isfinite(a):
        return math.inf if (math.isinf(a) and math.isfinite(b)) else math.nan
    return a / b


def median(xs):
    xs = [x for x in xs if not math.isnan(x)]
    return statistics.median(xs) if xs else math.nan


def loadavg() -> str:
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "unknown"


class LoadSampler(threading.Thread):
    """The 1-minute load average every 15 s while the run lasts."""

    def __init__(self):
        super().__init__(daemon=True)
        self.samples: list[float] = []
        self.stop = threading.Event()

    def run(self):
        while True:
            try:
                self.samples.append(os.getloadavg()[0])
            except OSError:
                return
            if self.stop.wait(15):
                return

    def summary(self) -> str:
        if not self.samples:
            return "unknown"
        return (f"mean {statistics.mean(self.samples):.2f}, max {max(self.samples):.2f} over "
                f"{len(self.samples)} samples")


def uptime_text() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return "uptime unavailable; load " + loadavg()


# ---- running isac ----------------------------------------------------------------------------

class CommandFailed(RuntimeError):
    pass


class Task:
    def __init__(self, label, cmd, log, cost=1.0, key=None, per_run=True):
        self.label, self.cmd, self.log, self.cost = label, cmd, log, cost
        self.key = key or label      # identifies the command across runs (for TIMES_FILE)
        self.per_run = per_run       # its time scales with --runs
        self.rc = None
        self.seconds = 0.0


def run_tasks(tasks: list[Task], jobs: int, verbose: bool) -> None:
    """Runs the tasks, at most `jobs` at a time, the costliest first. Exit codes 0 and 3 are
    success (3: solver failures, counted from the outputs); anything else raises."""
    pending = sorted(tasks, key=lambda t: -t.cost)
    running: list[tuple[Task, subprocess.Popen, float, object]] = []
    failed = []
    while pending or running:
        while pending and len(running) < jobs and not failed:
            t = pending.pop(0)
            t.log.parent.mkdir(parents=True, exist_ok=True)
            fh = open(t.log, "w")
            fh.write("$ " + " ".join(t.cmd) + "\n")
            fh.flush()
            p = subprocess.Popen(t.cmd, stdout=fh, stderr=subprocess.STDOUT, cwd=ROOT)
            running.append((t, p, time.monotonic(), fh))
        if not running:
            break
        time.sleep(0.05)
        still = []
        for t, p, t0, fh in running:
            rc = p.poll()
            if rc is None:
                still.append((t, p, t0, fh))
                continue
            fh.close()
            t.rc, t.seconds = rc, time.monotonic() - t0
            if verbose:
                note = " (solver failures)" if rc == 3 else ""
                print(f"    {t.label}: {t.seconds:.1f} s{note}", flush=True)
            if rc not in (0, 3):
                failed.append(t)
        running = still
    if failed:
        t = failed[0]
        tail = "".join(open(t.log).readlines()[-15:])
        raise CommandFailed(f"{t.label} exited with {t.rc}; log {t.log}:\n{tail}")


# ---- a figure's configuration ----------------------------------------------------------------

class Figure:
    def __init__(self, number: int, args):
        path = EXPERIMENTS / f"fig{number}.toml"
        with open(path, "rb") as f:
            self.cfg = tomllib.load(f)
        self.number = number
        self.args = args
        self.title = self.cfg["figure"]["title"]
        self.overrides = flatten(self.cfg.get("scenario", {}))
        self.dir = args.out / f"fig{number}"
        self.raw = self.dir / "raw"
        self.checks_cfg = self.cfg.get("checks", {})
        self.sweep_rows: list[dict] = []   # rows of figN.csv (sweeps)
        self.missions: list[dict] = []     # mission summaries (paths)
        self.paths: dict = {}              # (name, method, value) -> result.json
        self.solves: dict = {}             # (name, method) -> result.json
        self.tasks: list[Task] = []
        self.failures = 0                  # solver failures (runs or missions)
        self.seconds = 0.0
        self.notes: list[str] = []

    def sets(self, extra: dict | None = None) -> list[str]:
        merged = dict(self.overrides)
        merged.update(extra or {})
        out = []
        for k, v in merged.items():
            out += ["--set", f"{k}={toml_value(v)}"]
        return out

    def effective(self, extra: dict | None = None) -> dict:
        merged = dict(self.overrides)
        merged.update(extra or {})
        return {k: toml_value(v) for k, v in merged.items()}

    def values(self, entry: dict) -> list[str]:
        text = entry.get("smoke_values", entry["values"]) if self.args.smoke else entry["values"]
        return parse_values(text)


TIMES_FILE = ROOT / "results" / ".reproduce-task-times.json"


def load_times() -> dict:
    try:
        return json.loads(TIMES_FILE.read_text())
    except (OSError, ValueError):
        return {}


def save_times(tasks: list[Task], runs: int) -> None:
    """Seconds per Monte Carlo run of every command, to start the long ones first next time."""
    times = load_times()
    for t in tasks:
        if t.rc in (0, 3):
            times[t.key] = t.seconds / (runs if t.per_run else 1)
    try:
        TIMES_FILE.parent.mkdir(parents=True, exist_ok=True)
        TIMES_FILE.write_text(json.dumps(times, indent=0, sort_keys=True))
    except OSError:
        pass


def estimate_cost(key_text: str, approach: str, method: str, key: str, value: str, extra: dict,
                  entry: dict, fig: Figure, runs: int) -> float:
    """Seconds: measured by an earlier run if known, else a rough guess (sensing-heavy SCA
    designs are the slowest), only to start the long shards first."""
    known = load_times().get(key_text)
    if known is not None:
        return known * runs
    energy = float(extra.get("uav.energy_j", fig.overrides.get("uav.energy_j", 35000)))
    if key == "uav.energy_j":
        energy = float(value)
    eta = float(value) if key == "design.eta" else float(entry.get("eta", 0.8))
    if approach == "sensing-only" or (approach == "tradeoff" and eta >= 0.99):
        weight = 10.0 if method == "sca" else 1.0
    else:
        weight = {"straight": 0.01, "one-stage": 0.05, "comm-only": 0.7}.get(approach, 1.0)
    return weight * energy / 10000 * runs


# ---- building the tasks ----------------------------------------------------------------------

def variant_of(entry: dict) -> str:
    return entry.get("variant", "paper scaling")


def sweep_dir(fig: Figure, entry: dict, method: str) -> Path:
    return fig.raw / f"sweep-{entry['name']}-{method}"


def reusable(fig: Figure, entry: dict, done: dict) -> list[dict] | None:
    """Rows of another figure's sweep this entry may reuse (same configuration), else None."""
    reuse = entry.get("reuse")
    if not reuse:
        return None
    other = done.get(reuse["figure"])
    if other is None:
        return None
    src = next((e for e in other.cfg.get("sweep", []) if e["name"] == reuse["sweep"]), None)
    if src is None:
        return None
    same = (fig.effective(entry.get("set")) == other.effective(src.get("set"))
            and entry["key"] == src["key"] and fig.values(entry) == other.values(src)
            and entry.get("n_total", 0) == src.get("n_total", 0)
            and set(entry["methods"]) <= set(src["methods"])
            and reuse["approach"] in src["approaches"] and set(entry["approaches"]) == {reuse["approach"]})
    if not same:
        fig.notes.append(f"sweep {entry['name']}: Fig. {reuse['figure']}'s rows differ in "
                         "configuration; run anew")
        return None
    rows = [dict(r) for r in other.sweep_rows
            if r["sweep"] == reuse["sweep"] and r["approach"] == reuse["approach"]
            and r["method"] in entry["methods"]]
    for r in rows:
        r["figure"] = fig.number
        r["sweep"] = entry["name"]
        r["label"] = entry.get("label", entry["name"])
        r["source"] = f"fig{reuse['figure']}/{reuse['sweep']} (reused)"
    return rows


def plan_sweeps(fig: Figure, done: dict) -> list[tuple]:
    """Creates the shard tasks of every sweep; returns what to merge afterwards."""
    runs = fig.args.runs
    isac = str(fig.args.isac)
    merges = []
    for entry in fig.cfg.get("sweep", []):
        reused = reusable(fig, entry, done)
        if reused is not None:
            fig.sweep_rows += reused
            fig.notes.append(f"sweep {entry['name']} ({entry.get('label', '')}): reuses Fig. "
                             f"{entry['reuse']['figure']}'s {entry['reuse']['approach']} rows "
                             "(same configuration)")
            continue
        values = fig.values(entry)
        approaches = entry["approaches"]
        n_points = len(values) * len(approaches)
        for method in entry["methods"]:
            out = sweep_dir(fig, entry, method)
            if out.exists() and not fig.args.report_only:
                shutil.rmtree(out)
            base = [isac, "sweep", "--quiet", "--threads", "1", "--runs", str(runs),
                    "--key", entry["key"], "--values", ",".join(values),
                    "--approaches", ",".join(approaches), "--method", method]
            if "eta" in entry:
                base += ["--eta", repr(float(entry["eta"]))]
            if entry.get("n_total"):
                base += ["--n-total", str(entry["n_total"])]
            if "seed" in entry:
                base += ["--seed", str(entry["seed"])]
            base += fig.sets(entry.get("set"))
            for p in range(n_points):
                v, a = values[p // len(approaches)], approaches[p % len(approaches)]
                # (one point: no shard, the sweep writes sweep.csv itself)
                shard = ["--shard", f"{p + 1}/{n_points}"] if n_points > 1 else []
                cmd = base + shard + ["--out", str(out)]
                label = f"fig{fig.number} {entry['name']} {method} {a} {entry['key']}={v}"
                key = label + (" smoke" if fig.args.smoke else "")
                cost = estimate_cost(key, a, method, entry["key"], v, entry.get("set", {}),
                                     entry, fig, runs)
                fig.tasks.append(Task(label, cmd, out / "logs" / f"point-{p}.log", cost, key))
            merges.append((entry, method, out, n_points))
    return merges


def plan_missions(fig: Figure) -> list[tuple]:
    isac = str(fig.args.isac)
    out_list = []
    for entry in fig.cfg.get("missions", []):
        for method in entry["methods"]:
            for v in parse_values(entry["values"]):
                out = fig.raw / f"mission-{entry['name']}-{method}-{v}"
                cmd = [isac, "mission", "--approach", entry.get("approach", "tradeoff"),
                       "--method", method, "--seed", str(entry.get("seed", 1))]
                if "eta" in entry:
                    cmd += ["--eta", repr(float(entry["eta"]))]
                if entry.get("n_total"):
                    cmd += ["--n-total", str(entry["n_total"])]
                extra = dict(entry.get("set", {}))
                extra[entry["key"]] = v  # already TOML text
                cmd += fig.sets(extra) + ["--out", str(out)]
                label = f"fig{fig.number} mission {entry['name']} {method} {entry['key']}={v}"
                fig.tasks.append(Task(label, cmd, out.with_suffix(".log"), 5.0, per_run=False))
                out_list.append((entry, method, v, out))
    return out_list


def plan_solves(fig: Figure) -> list[tuple]:
    isac = str(fig.args.isac)
    out_list = []
    for entry in fig.cfg.get("solve", []):
        for method in entry["methods"]:
            out = fig.raw / f"solve-{entry['name']}-{method}.json"  # noqa
            cmd = [isac, "solve", "--n", str(entry["n"]), "--eta", repr(float(entry["eta"])),
                   "--method", method] + fig.sets(entry.get("set")) + ["--out", str(out)]
            fig.tasks.append(Task(f"fig{fig.number} solve {entry['name']} {method}", cmd,
                                  out.with_suffix(".log"), 1.0, per_run=False))
            out_list.append((entry, method, out))
    return out_list


SWEEP_COLUMNS = ["figure", "sweep", "variant", "label", "key", "value", "approach", "method", "eta", "runs",
                 "mse_m2", "grid_mse_m2", "crb_m2_mean", "mse_over_crb", "rate_avg_bps_mean",
                 "energy_j_mean", "hover_points_mean", "waypoints_mean", "solve_s_mean",
                 "solver_failures", "source"]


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
    for r in rows:
        mse, crb = num(r["mse_m2"]), num(r["crb_m2_mean"])
        fig.failures += int(r["solver_failures"])
        fig.sweep_rows.append({
            "figure": fig.number, "sweep": entry["name"], "variant": variant_of(entry),
            "label": entry.get("label", entry["name"]), "key": r["key"], "value": r["value"],
            "approach": r["approach"],
            "method": "-" if entry.get("method_independent") else r["method"],
            "eta": num(r["eta"]), "runs": int(r["runs"]), "mse_m2": mse,
            "grid_mse_m2": num(r["grid_mse_m2"]), "crb_m2_mean": crb,
            "mse_over_crb": ratio(mse, crb), "rate_avg_bps_mean": num(r["rate_avg_bps_mean"]),
            "energy_j_mean": num(r["energy_j_mean"]),
            "hover_points_mean": num(r["hover_points_mean"]),
            "waypoints_mean": num(r["waypoints_mean"]), "solve_s_mean": num(r["solve_s_mean"]),
            "solver_failures": int(r["solver_failures"]),
            "source": str(out.relative_to(fig.args.out)) + "/sweep.csv"})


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
           "stages": len(res["stages"]), "crb_m2": num(m["crb_m2"]),
           "estimate_error_m": num(m["estimate_error_m"]), "rate_avg_bps": m["rate_avg_bps"],
           "energy_j": m["energy_j"],
           "iterations": sum(s["iterations"] for s in res["stages"]),
           "solve_s": sum(s["solve_s"] for s in res["stages"]),
           "solver_failure": bool(res.get("solver_failure", False))}
    row.update(path_stats(res))
    fig.failures += int(row["solver_failure"])
    fig.missions.append(row)
    fig.paths[(entry["name"], method, value)] = res


def write_csv(path: Path, columns: list[str], rows: list[dict]) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for r in rows:
            w.writerow([("inf" if isinstance(r[c], float) and math.isinf(r[c]) else
                         (f"{r[c]:.10g}" if isinstance(r[c], float) else r[c])) for c in columns])


def write_paths_csv(fig: Figure, path: Path) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["mission", "method", "key", "value", "index", "x_m", "y_m", "hover"])
        for (name, method, value), res in fig.paths.items():
            key = next(e["key"] for e in fig.cfg["missions"] if e["name"] == name)
            hov = set(res["hover_indices"])
            for i, (x, y) in enumerate(res["waypoints"], start=1):
                w.writerow([name, method, key, value, i, f"{x:.6g}", f"{y:.6g}", int(i in hov)])


# ---- gnuplot ---------------------------------------------------------------------------------

def gnuplot(fig: Figure, script: str, size=(1000, 800)) -> None:
    png = fig.dir / f"fig{fig.number}.png"
    gp = fig.dir / f"fig{fig.number}.gp"
    gp.write_text(f"set terminal pngcairo size {size[0]},{size[1]} noenhanced font ',10'\n"
                  f"set output '{png.name}'\n" + script)
    if shutil.which("gnuplot") is None:
        fig.notes.append("gnuplot missing: no PNG drawn")
        print("  warning: gnuplot missing, no PNG", file=sys.stderr)
        return
    r = subprocess.run(["gnuplot", gp.name], cwd=fig.dir, capture_output=True, text=True)
    if r.returncode != 0 or not png.exists():
        fig.notes.append("gnuplot failed: " + r.stderr.strip()[-300:])
        print(f"  warning: gnuplot failed on {gp}: {r.stderr.strip()[-300:]}", file=sys.stderr)


def write_dat(path: Path, rows: list[list]) -> str:
    with open(path, "w") as f:
        for r in rows:
            f.write(" ".join(gp_num(x) for x in r) + "\n")
    return path.name


def sweep_series(fig: Figure, **match) -> list[dict]:
    rows = [r for r in fig.sweep_rows if all(r[k] == v for k, v in match.items())]
    return sorted(rows, key=lambda r: float(r["value"]))


def variants(entries: list[dict]) -> list[str]:
    out = []
    for e in entries:
        if variant_of(e) not in out:
            out.append(variant_of(e))
    return out


def map_panel(fig: Figure, title: str, results: list[tuple[str, dict]], tag: str) -> str:
    """Paths of several missions on the area: base, user, target, hovering points."""
    if not results:
        return "set multiplot next\n"
    sc = results[0][1]["scenario"]
    lx, ly = sc["area"]["lx_m"], sc["area"]["ly_m"]
    base, user = sc["uav"]["base"], sc["scene"]["user"]
    target, guess = sc["scene"]["target"], sc["scene"]["target_guess"]
    marks = write_dat(fig.dir / f"{tag}_marks.dat",
                      [[base[0], base[1]], [user[0], user[1]], [target[0], target[1]],
                       [guess[0], guess[1]]])
    s = (f"set title '{title}'\nset xrange [0:{lx}]\nset yrange [0:{ly}]\nset size ratio -1\n"
         "set xlabel 'x (m)'\nset ylabel 'y (m)'\nunset logscale\nset format y '%g'\n"
         "set key below font ',8' maxrows 3\n")
    plots = []
    for i, (name, res) in enumerate(results):
        pts = [base] + res["waypoints"]
        hov = set(res["hover_indices"])
        d = write_dat(fig.dir / f"{tag}_{i}.dat",
                      [[p[0], p[1], 1 if (j in hov) else 0] for j, p in enumerate(pts)])
        c = PALETTE[i % len(PALETTE)]
        lw = 1.2 + 0.9 * (len(results) - 1 - i)  # earlier (shorter) paths wider, so they show
        plots.append(f"'{d}' u 1:2 w l lw {lw:.1f} lc rgb '{c}' title '{name}'")
        plots.append(f"'{d}' u ($3==1?$1:1/0):2 w p pt 7 ps 0.7 lc rgb '{c}' notitle")
    plots.append(f"'{marks}' every ::0::0 u 1:2 w p pt 5 ps 1.6 lc rgb 'black' title 'base'")
    plots.append(f"'{marks}' every ::1::1 u 1:2 w p pt 9 ps 2 lc rgb '#d02020' title 'user'")
    plots.append(f"'{marks}' every ::2::2 u 1:2 w p pt 3 ps 2.2 lw 2 lc rgb '#108010' "
                 "title 'target'")
    plots.append(f"'{marks}' every ::3::3 u 1:2 w p pt 2 ps 1.6 lc rgb '#808080' "
                 "title 'initial estimate'")
    return s + "plot " + ", \\\n  ".join(plots) + "\nset size noratio\nset autoscale\n"


SERIES_COLOR = {("sca", "paper scaling"): "#0060c0", ("direct", "paper scaling"): "#e07000",
                ("sca", "reference scaling"): "#10a0a0", ("direct", "reference scaling"): "#a000a0"}


def plot_fig4(fig: Figure) -> None:
    s = "set multiplot layout 3,1 title 'Fig. 4: convergence in stage 1'\nset grid\n" \
        "set key outside right font ',9'\nset xlabel 'iteration'\n"
    panels = [("Design CRB (at the estimate)", "m^2", 2, True), ("Mean rate", "Mbit/s", 3, False),
              ("Objective J (scalings differ: not comparable between them)", "", 4, False)]
    files = {}
    for (name, method), res in fig.solves.items():
        st = res["stages"][0]
        rows = [[i, num(c), num(r) / 1e6, num(o)] for i, (c, r, o) in
                enumerate(zip(st["crb_history_m2"], st["rate_history_bps"],
                              st["objective_history"]))]
        files[(name, method)] = (write_dat(fig.dir / f"fig4_{name}_{method}.dat", rows), rows,
                                 res["variant"])
    for title, unit, col, log in panels:
        s += f"set title '{title}'\nset ylabel '{unit}'\n"
        s += "set logscale y\nset format y '%.0e'\n" if log else \
            "unset logscale y\nset format y '%g'\n"
        plots = []
        for (name, method), (d, rows, var) in files.items():
            c = SERIES_COLOR.get((method, var), "black")
            if method == "sca":
                plots.append(f"'{d}' u 1:{col} w lp pt 7 lc rgb '{c}' title 'sca, {var}'")
            else:
                final = rows[-1][col - 1]
                plots.append(f"'{d}' every ::0::0 u 1:{col} w p pt 4 ps 1.5 lc rgb '{c}' "
                             f"title '{method} start, {var}'")
                plots.append(f"{gp_num(final)} w l dt 2 lw 2 lc rgb '{c}' "
                             f"title '{method} final, {var}'")
        s += "plot " + ", \\\n  ".join(plots) + "\n"
    s += "unset multiplot\n"
    gnuplot(fig, s, (1100, 1050))


def plot_sweep_panels(fig: Figure, columns: list[tuple[str, list]], rows_spec, xlabel, xscale,
                      size, title) -> None:
    """A grid of panels: rows_spec = [(title, ylabel, fields, log)], columns = [(title,
    [(name, color, rows)])]; the first field solid, the second (CRB) dashed."""
    s = (f"set multiplot layout {len(rows_spec)},{len(columns)} title '{title}'\nset grid\n"
         f"set key below font ',8'\nset xlabel '{xlabel}'\n")
    k = 0
    for ptitle, ylabel, fields, log in rows_spec:
        for ctitle, series in columns:
            s += f"set title '{ptitle} ({ctitle})'\nset ylabel '{ylabel}'\n"
            s += "set logscale y\nset format y '%.0e'\n" if log else \
                "unset logscale y\nset format y '%g'\n"
            plots = []
            for name, color, rows in series:
                if not rows:
                    continue
                k += 1
                data = [[float(r["value"]) * xscale] +
                        [r[f] * (1e-6 if f.startswith("rate") else 1) for f in fields]
                        for r in rows]
                d = write_dat(fig.dir / f"fig{fig.number}_{k}.dat", data)
                for fi, f in enumerate(fields):
                    dash, pt = ("dt 1", 7) if fi == 0 else ("dt 2", 6)
                    label = name if len(fields) == 1 else \
                        f"{name} {'MSE' if f == 'mse_m2' else 'CRB'}"
                    plots.append(f"'{d}' u 1:{fi + 2} w lp {dash} pt {pt} lc rgb '{color}' "
                                 f"title '{label}'")
            s += ("plot " + ", \\\n  ".join(plots) + "\n") if plots else "set multiplot next\n"
    s += "unset multiplot\n"
    gnuplot(fig, s, size)


def plot_fig5(fig: Figure) -> None:
    cols = []
    for method in ("sca", "direct"):
        series = []
        for i, entry in enumerate(fig.cfg["sweep"]):
            rows = sweep_series(fig, sweep=entry["name"], method=method)
            series.append((entry.get("label", entry["name"]), PALETTE[i], rows))
        cols.append((method, series))
    plot_sweep_panels(fig, cols, [("Sensing-only: MSE and CRB", "m^2",
                                   ["mse_m2", "crb_m2_mean"], True)],
                      "E_tot (kJ)", 1e-3, (1200, 600), "Fig. 5")


def tradeoff_entries(fig: Figure) -> list[dict]:
    return [e for e in fig.cfg.get("sweep", []) if "tradeoff" in e["approaches"]]


def plot_fig6(fig: Figure) -> None:
    cols = []
    for method in ("sca", "direct"):
        series = []
        for e in tradeoff_entries(fig):
            color = APPROACH_COLOR["tradeoff"] if variant_of(e) == "paper scaling" else "#10a0a0"
            series.append((f"tradeoff, {variant_of(e)}", color,
                           sweep_series(fig, sweep=e["name"], approach="tradeoff", method=method)))
        for a in ("comm-only", "sensing-only"):
            series.append((a, APPROACH_COLOR[a], sweep_series(fig, approach=a, method=method)))
        series.append(("straight", APPROACH_COLOR["straight"],
                       sweep_series(fig, approach="straight")))
        cols.append((method, series))
    plot_sweep_panels(fig, cols, [("MSE and CRB", "m^2", ["mse_m2", "crb_m2_mean"], True),
                                  ("Mean rate", "Mbit/s", ["rate_avg_bps_mean"], False),
                                  ("Hovering points", "count", ["hover_points_mean"], False)],
                      "E_tot (kJ)", 1e-3, (1300, 1600), "Fig. 6")


def paths_of(fig: Figure, entry: dict, method: str, label) -> list[tuple[str, dict]]:
    return [(label(v), r) for (n, m, v), r in fig.paths.items()
            if n == entry["name"] and m == method]


def plot_fig7(fig: Figure) -> None:
    entries = fig.cfg["missions"]
    s = (f"set multiplot layout {len(entries)},2 title 'Fig. 7: trade-off paths (eta = 0.5)'\n"
         "set grid\n")
    for e in entries:
        for method in ("sca", "direct"):
            s += map_panel(fig, f"{method}, {variant_of(e)}",
                           paths_of(fig, e, method, lambda v: f"E_tot = {float(v) / 1000:g} kJ"),
                           f"fig7_{e['name']}_{method}")
    s += "unset multiplot\n"
    gnuplot(fig, s, (1300, 700 * len(entries)))


def plot_fig8(fig: Figure) -> None:
    sweeps, missions = fig.cfg["sweep"], fig.cfg.get("missions", [])
    nrows = (len(sweeps) + 1) // 2 + len(missions)
    s = f"set multiplot layout {nrows},2 title 'Fig. 8: trade-off against eta'\nset grid\n"
    for entry in sweeps:
        s += (f"set title '{entry.get('label', entry['name'])}, {variant_of(entry)}: MSE (solid), "
              "CRB (dashed) against mean rate; labels: eta'\nset xlabel 'mean rate (Mbit/s)'\n"
              "set ylabel 'm^2'\nset logscale y\nset format y '%.0e'\nset key below font ',8'\n"
              "set size noratio\nset autoscale\n")
        plots = []
        for method in ("sca", "direct"):
            rows = sweep_series(fig, sweep=entry["name"], method=method)
            if not rows:
                continue
            d = write_dat(fig.dir / f"fig8_{entry['name']}_{method}.dat",
                          [[r["rate_avg_bps_mean"] / 1e6, r["mse_m2"], r["crb_m2_mean"],
                            float(r["value"])] for r in rows])
            c = METHOD_COLOR[method]
            plots.append(f"'{d}' u 1:2 w lp pt 7 lc rgb '{c}' title '{method} MSE'")
            plots.append(f"'{d}' u 1:3 w lp dt 2 pt 6 lc rgb '{c}' title '{method} CRB'")
            plots.append(f"'{d}' u 1:2:(sprintf('%g', $4)) w labels offset 1,0.7 font ',8' "
                         f"tc rgb '{c}' notitle")
        s += ("plot " + ", \\\n  ".join(plots) + "\n") if plots else "set multiplot next\n"
    if len(sweeps) % 2:
        s += "set multiplot next\n"
    for e in missions:
        for method in ("sca", "direct"):
            s += map_panel(fig, f"paths at E_tot = 30 kJ ({method}, {variant_of(e)})",
                           paths_of(fig, e, method, lambda v: f"eta = {v}"),
                           f"fig8_{e['name']}_{method}")
    s += "unset multiplot\n"
    gnuplot(fig, s, (1300, 650 * nrows))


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


def plot_fig9(fig: Figure) -> None:
    pairs = fig9_pairs(fig)
    s = (f"set multiplot layout 2,{len(pairs)} title 'Fig. 9: multi-stage against one-stage "
         "(N_tot = 80, E_tot = 40 kJ, eta = 0.5)'\nset grid\nset key below font ',8'\n"
         "set xlabel 'N_stg'\n")
    for what in ("sensing", "rate"):
        for var, ms_e, one_e in pairs:
            if what == "sensing":
                s += (f"set title 'MSE (solid) and CRB (dashed), {var}'\nset ylabel 'm^2'\n"
                      "set logscale y\nset format y '%.0e'\n")
            else:
                s += (f"set title 'Mean rate, {var}'\nset ylabel 'Mbit/s'\nunset logscale y\n"
                      "set format y '%g'\n")
            plots = []
            for method in ("sca", "direct"):
                c = METHOD_COLOR[method]
                rows = sweep_series(fig, sweep=ms_e["name"], method=method)
                one = sweep_series(fig, sweep=one_e["name"], method=method)
                if rows:
                    d = write_dat(fig.dir / f"fig9_{ms_e['name']}_{method}.dat",
                                  [[float(r["value"]), r["mse_m2"], r["crb_m2_mean"],
                                    r["rate_avg_bps_mean"] / 1e6] for r in rows])
                    if what == "sensing":
                        plots.append(f"'{d}' u 1:2 w lp pt 7 lc rgb '{c}' "
                                     f"title 'multi-stage {method} MSE'")
                        plots.append(f"'{d}' u 1:3 w lp dt 2 pt 6 lc rgb '{c}' "
                                     f"title 'multi-stage {method} CRB'")
                    else:
                        plots.append(f"'{d}' u 1:4 w lp pt 7 lc rgb '{c}' "
                                     f"title 'multi-stage {method}'")
                if one:
                    o = one[0]
                    if what == "sensing":
                        plots.append(f"{gp_num(o['mse_m2'])} w l lw 2 dt 3 lc rgb '{c}' "
                                     f"title 'one-stage {method} MSE'")
                        plots.append(f"{gp_num(o['crb_m2_mean'])} w l lw 1 dt 4 lc rgb '{c}' "
                                     f"title 'one-stage {method} CRB'")
                    else:
                        plots.append(f"{gp_num(o['rate_avg_bps_mean'] / 1e6)} w l lw 2 dt 3 "
                                     f"lc rgb '{c}' title 'one-stage {method}'")
            s += ("plot " + ", \\\n  ".join(plots) + "\n") if plots else "set multiplot next\n"
    s += "unset multiplot\n"
    gnuplot(fig, s, (650 * max(1, len(pairs)), 1050))


PLOTS = {4: plot_fig4, 5: plot_fig5, 6: plot_fig6, 7: plot_fig7, 8: plot_fig8, 9: plot_fig9}


# ---- claims and checks -----------------------------------------------------------------------

class Verdicts:
    def __init__(self):
        self.claims: list[dict] = []   # figure, claim, measured, verdict, reason
        self.checks: list[dict] = []   # figure, check, ok, detail (robust checks)

    def claim(self, figure, text, measured, verdict, reason, variant=""):
        if variant:
            text = f"{text} [{variant}]"
        self.claims.append({"figure": figure, "claim": text, "measured": measured,
                            "verdict": verdict, "reason": reason})

    def check(self, figure, text, ok, detail):
        self.checks.append({"figure": figure, "check": text, "ok": bool(ok), "detail": detail})


def steps(values: list[float]) -> list[float]:
    return [values[i + 1] - values[i] for i in range(len(values) - 1)]


def falls(values, tol=0.0) -> bool:
    """Non-increasing, ignoring rises smaller than tol relative."""
    return len(values) >= 2 and all(b <= a * (1 + tol) if math.isfinite(a) else True
                                    for a, b in zip(values, values[1:]))


def rises(values, tol=0.0) -> bool:
    return len(values) >= 2 and all(b >= a * (1 - tol) for a, b in zip(values, values[1:]))


def share_falling(values) -> float:
    s = [d < 0 for d in steps(values) if not math.isnan(d)]
    return sum(s) / len(s) if s else math.nan


def trend_falls(values) -> bool:
    return (len(values) >= 2 and values[-1] < values[0]
            and share_falling(values) >= T["trend_share"] - 1e-12)


def verdict_of(n_ok: int, n: int) -> str:
    return "confirmed" if n_ok == n else "partly confirmed" if n_ok else "not confirmed"


def arrow(xs, f=lambda x: fmt(x)) -> str:
    return " -> ".join(f(x) for x in xs)


def claims_fig4(fig: Figure, V: Verdicts) -> str:
    within = fig.checks_cfg.get("converge_within", 0.01)
    its = fig.checks_cfg.get("converge_iterations", 5)
    tol = fig.checks_cfg.get("objective_tolerance", 1e-9)
    table, csv_rows, text = [], [], []
    for entry in fig.cfg["solve"]:
        var = variant_of(entry)
        measured, ok_metrics = [], []
        for method in entry["methods"]:
            res = fig.solves.get((entry["name"], method))
            if res is None:
                continue
            st = res["stages"][0]
            hist = {"objective": [num(x) for x in st["objective_history"]],
                    "design CRB": [num(x) for x in st["crb_history_m2"]],
                    "rate": [num(x) for x in st["rate_history_bps"]]}
            for name, h in hist.items():
                final = h[-1]
                dev = [abs(x - final) / abs(final) for x in h]
                first_in = next((i for i in range(len(dev)) if all(d <= within for d in dev[i:])),
                                None)
                at = dev[its] if len(dev) > its else 0.0
                table.append([var, method, name, h[0], final, st["iterations"],
                              f"{100 * at:.3g}%" if method == "sca" else "-",
                              first_in if method == "sca" else "-"])
                if method == "sca":
                    ok_metrics.append((name, first_in is not None and first_in <= its))
                    measured.append(f"{name}: {100 * at:.2g}% off at iteration {its}, within "
                                    f"{100 * within:g}% from iteration {first_in} "
                                    f"(of {len(h) - 1})")
            if method == "sca":
                obj = hist["objective"]
                bad = [i for i in range(1, len(obj)) if obj[i] > obj[i - 1] + tol * abs(obj[i - 1])]
                V.check(4, f"SCA objective history non-increasing ({var})", not bad,
                        f"{len(obj) - 1} iterations" + (f"; rises at {bad}" if bad else ""))
            for i, (o, c, r) in enumerate(zip(st["objective_history"], st["crb_history_m2"],
                                              st["rate_history_bps"])):
                csv_rows.append({"variant": var, "method": method, "iteration": i,
                                 "objective": num(o), "crb_design_m2": num(c), "rate_bps": num(r),
                                 "kind": "history" if method == "sca" else
                                 ("start" if i == 0 else "final"),
                                 "crb_true_m2": num(res["metrics"]["crb_m2"]),
                                 "status": st["status"], "solver_iterations": st["iterations"],
                                 "solve_s": st["solve_s"]})
        if ok_metrics:
            failing = [n for n, ok in ok_metrics if not ok]
            V.claim(4, f"SCA reaches within {100 * within:g}% of its final value in {its} "
                    "iterations", "; ".join(measured),
                    verdict_of(len(ok_metrics) - len(failing), len(ok_metrics)),
                    f"objective, design CRB and rate must all stay within {100 * within:g}% from "
                    f"iteration {its} on" + (f"; not: {', '.join(failing)}" if failing else ""),
                    var)
        s_res = fig.solves.get((entry["name"], "sca"))
        d_res = fig.solves.get((entry["name"], "direct"))
        if s_res and d_res:
            js = num(s_res["stages"][0]["objective_history"][-1])
            jd = num(d_res["stages"][0]["objective_history"][-1])
            text.append(f"{var}: final objective sca {js:.6g}, direct {jd:.6g} (sca - direct = "
                        f"{100 * (js - jd) / abs(jd):.3g}% of |direct|); solve time sca "
                        f"{s_res['stages'][0]['solve_s']:.3g} s, direct "
                        f"{d_res['stages'][0]['solve_s']:.3g} s")
    write_csv(fig.dir / "fig4.csv", list(csv_rows[0].keys()) if csv_rows else ["method"], csv_rows)
    hist_tables = []
    for entry in fig.cfg["solve"]:
        rows = [r for r in csv_rows if r["variant"] == variant_of(entry) and r["method"] == "sca"]
        if rows:
            hist_tables.append(f"SCA history, {variant_of(entry)} (design CRB at the estimate, "
                               "with the weak prior):\n\n" + md_table(
                                   ["iteration", "objective", "design CRB (m^2)", "rate (Mbit/s)"],
                                   [[r["iteration"], r["objective"], r["crb_design_m2"],
                                     r["rate_bps"] / 1e6] for r in rows]))
    return ("Per metric: start, final, solver iterations (SCA iterations; Ipopt iterations for "
            f"direct), deviation from the final value at iteration {its} and the first iteration "
            f"from which it stays within {100 * within:g}% (SCA; direct has only start and final "
            "values). CRB: the design CRB at the stage's target estimate (with the weak prior); "
            "rate in bit/s. The objective's scale depends on design.scaling.\n\n"
            + md_table(["scaling", "method", "metric", "start", "final", "iterations",
                        f"rel. dev. at it. {its}", f"within {100 * within:g}% from it."], table)
            + "\n\n" + "\n\n".join(hist_tables) + "\n\n" + "\n".join(f"- {t}" for t in text))


def sweep_table(rows: list[dict], key_title: str, scale=1.0) -> str:
    return md_table([key_title, "series", "scaling", "approach", "method", "runs", "MSE (m^2)",
                     "CRB (m^2)", "MSE/CRB", "rate (Mbit/s)", "hover pts", "waypoints",
                     "energy (kJ)", "solve s/run", "failures"],
                    [[fmt(float(r["value"]) * scale), r["label"], r["variant"], r["approach"],
                      r["method"], r["runs"], r["mse_m2"], r["crb_m2_mean"], r["mse_over_crb"],
                      r["rate_avg_bps_mean"] / 1e6, r["hover_points_mean"], r["waypoints_mean"],
                      r["energy_j_mean"] / 1e3, r["solve_s_mean"], r["solver_failures"]]
                     for r in rows])


def claims_fig5(fig: Figure, V: Verdicts) -> str:
    labels = {e["name"]: e.get("label", e["name"]) for e in fig.cfg["sweep"]}
    crb_ok, mse_ok, mse_end, meas = [], [], [], []
    for name in labels:
        for method in ("sca", "direct"):
            rows = sweep_series(fig, sweep=name, method=method)
            if len(rows) < 2:
                continue
            crb = [r["crb_m2_mean"] for r in rows]
            mse = [r["mse_m2"] for r in rows]
            crb_ok.append(falls(crb, T["flat_tol"]))
            mse_ok.append(trend_falls(mse))
            mse_end.append(mse[-1] < mse[0])
            meas.append(f"{labels[name]} {method}: CRB x{crb[-1] / crb[0]:.3g}, MSE "
                        f"x{mse[-1] / mse[0]:.3g} from {float(rows[0]['value']) / 1e3:g} to "
                        f"{float(rows[-1]['value']) / 1e3:g} kJ (MSE falls in "
                        f"{100 * share_falling(mse):.0f}% of steps)")
            V.check(5, f"sensing-only CRB falls as E_tot grows ({labels[name]}, {method})",
                    falls(crb, T["flat_tol"]), arrow(crb))
    if crb_ok:
        verdict = ("confirmed" if all(crb_ok) and all(mse_ok) else
                   "partly confirmed" if all(mse_end) or all(crb_ok) else "not confirmed")
        V.claim(5, "MSE and CRB fall as E_tot grows (sensing-only)", "; ".join(meas), verdict,
                f"CRB non-increasing (rises under {100 * T['flat_tol']:g}% ignored) in "
                f"{sum(crb_ok)}/{len(crb_ok)} series; MSE last < first and falling in "
                f">= {100 * T['trend_share']:.0f}% of steps in {sum(mse_ok)}/{len(mse_ok)}")
    names = list(labels)
    if len(names) >= 2:
        lo, hi = names[0], names[1]
        c_up = m_up = n = 0
        rat_c, rat_m = [], []
        for method in ("sca", "direct"):
            a = {r["value"]: r for r in sweep_series(fig, sweep=lo, method=method)}
            b = {r["value"]: r for r in sweep_series(fig, sweep=hi, method=method)}
            for v in a:
                if v not in b:
                    continue
                n += 1
                c_up += b[v]["crb_m2_mean"] > a[v]["crb_m2_mean"]
                m_up += b[v]["mse_m2"] > a[v]["mse_m2"]
                rat_c.append(ratio(b[v]["crb_m2_mean"], a[v]["crb_m2_mean"]))
                rat_m.append(ratio(b[v]["mse_m2"], a[v]["mse_m2"]))
                V.check(5, f"CRB({labels[hi]}) > CRB({labels[lo]}) at E_tot = "
                        f"{float(v) / 1e3:g} kJ ({method})",
                        b[v]["crb_m2_mean"] > a[v]["crb_m2_mean"],
                        f"{fmt(b[v]['crb_m2_mean'])} vs {fmt(a[v]['crb_m2_mean'])}")
        if n:
            verdict = ("confirmed" if c_up == n and m_up >= 0.8 * n else
                       "partly confirmed" if c_up + m_up >= n else "not confirmed")
            V.claim(5, f"the estimation error rises with a ({labels[hi]} against {labels[lo]})",
                    f"CRB higher at {c_up}/{n} points (ratio median {median(rat_c):.3g}, "
                    f"{min(rat_c):.3g}..{max(rat_c):.3g}); MSE higher at {m_up}/{n} (ratio median "
                    f"{median(rat_m):.3g}, {min(rat_m):.3g}..{max(rat_m):.3g})", verdict,
                    "confirmed: CRB higher everywhere and MSE at >= 80% of the points")
    rows = sorted(fig.sweep_rows, key=lambda r: (r["sweep"], r["method"], float(r["value"])))
    return sweep_table(rows, "E_tot (kJ)", 1e-3)


def by_value(rows: list[dict]) -> dict:
    return {r["value"]: r for r in rows}


def claims_fig6(fig: Figure, V: Verdicts) -> str:
    straight = by_value(sweep_series(fig, approach="straight"))
    rate_ok, rate_meas, hover_ok = [], [], []
    for method in ("sca", "direct"):
        for r in sweep_series(fig, approach="sensing-only", method=method):
            v = r["value"]
            if v in straight and float(v) >= CHECK_MIN_ENERGY:
                V.check(6, f"sensing-only CRB below straight's at E_tot = {float(v) / 1e3:g} kJ "
                        f"({method})", r["crb_m2_mean"] < straight[v]["crb_m2_mean"],
                        f"{fmt(r['crb_m2_mean'])} vs {fmt(straight[v]['crb_m2_mean'])}")
        for a in ("comm-only", "sensing-only"):
            ser = sweep_series(fig, approach=a, method=method)
            rates = [r["rate_avg_bps_mean"] for r in ser]
            if len(rates) >= 2:
                rate_ok.append(rises(rates, 1e-3))
                rate_meas.append(f"{a} {method}: {fmt(rates[0] / 1e6)} -> {fmt(rates[-1] / 1e6)} "
                                 "Mbit/s" + ("" if rate_ok[-1] else " (not monotone)"))
                hover_ok.append(rises([r["hover_points_mean"] for r in ser]))
            if a == "comm-only" and len(rates) >= 2:
                V.check(6, f"comm-only rate grows with E_tot ({method})", rises(rates, 1e-3),
                        arrow(rates, lambda x: fmt(x / 1e6)) + " Mbit/s")
    for e in tradeoff_entries(fig):
        var = variant_of(e)
        r_comm, r_str, losses, meas_comm, meas_str, meas_loss = [], [], [], [], [], []
        sens_ok, sens_meas, t_rate_ok, t_rate_meas = [], [], [], []
        for method in ("sca", "direct"):
            tr = by_value(sweep_series(fig, sweep=e["name"], approach="tradeoff", method=method))
            co = by_value(sweep_series(fig, approach="comm-only", method=method))
            if not tr:
                continue
            vals = [v for v in sorted(tr, key=float)]
            rc = [ratio(co[v]["mse_m2"], tr[v]["mse_m2"]) for v in vals if v in co]
            rcc = [ratio(co[v]["crb_m2_mean"], tr[v]["crb_m2_mean"]) for v in vals if v in co]
            rs = [ratio(straight[v]["mse_m2"], tr[v]["mse_m2"]) for v in vals if v in straight]
            lo = [1 - tr[v]["rate_avg_bps_mean"] / co[v]["rate_avg_bps_mean"]
                  for v in vals if v in co]
            r_comm += rc
            r_str += rs
            losses += lo
            if rc:
                meas_comm.append(f"{method}: median x{median(rc):.3g} ({min(rc):.3g}..{max(rc):.3g});"
                                 f" CRB ratio median x{median(rcc):.3g}")
            if rs:
                meas_str.append(f"{method}: median x{median(rs):.3g} ({min(rs):.3g}..{max(rs):.3g})")
            if lo:
                meas_loss.append(f"{method}: {100 * min(lo):.3g}%..{100 * max(lo):.3g}% "
                                 f"(median {100 * median(lo):.3g}%)")
            for v in vals:
                if v in straight and var == "reference scaling" and float(v) >= CHECK_MIN_ENERGY:
                    V.check(6, f"trade-off ({var}) CRB below straight's at E_tot = "
                            f"{float(v) / 1e3:g} kJ ({method})",
                            tr[v]["crb_m2_mean"] < straight[v]["crb_m2_mean"],
                            f"{fmt(tr[v]['crb_m2_mean'])} vs {fmt(straight[v]['crb_m2_mean'])}")
                if v in co:
                    V.check(6, f"comm-only rate >= trade-off ({var}) rate at E_tot = "
                            f"{float(v) / 1e3:g} kJ ({method})",
                            co[v]["rate_avg_bps_mean"] >= tr[v]["rate_avg_bps_mean"] * (1 - 1e-4),
                            f"{fmt(co[v]['rate_avg_bps_mean'] / 1e6)} vs "
                            f"{fmt(tr[v]['rate_avg_bps_mean'] / 1e6)} Mbit/s")
            mse = [tr[v]["mse_m2"] for v in vals]
            crb = [tr[v]["crb_m2_mean"] for v in vals]
            rates = [tr[v]["rate_avg_bps_mean"] for v in vals]
            if len(mse) >= 2:
                sens_ok.append(trend_falls(mse) and falls(crb, T["flat_tol"]))
                sens_meas.append(f"{method}: MSE x{mse[-1] / mse[0]:.3g}, CRB "
                                 f"x{crb[-1] / crb[0]:.3g} (MSE falls in "
                                 f"{100 * share_falling(mse):.0f}% of steps)")
                t_rate_ok.append(rises(rates, 1e-3))
                t_rate_meas.append(f"tradeoff {method}: {fmt(rates[0] / 1e6)} -> "
                                   f"{fmt(rates[-1] / 1e6)} Mbit/s"
                                   + ("" if t_rate_ok[-1] else " (not monotone)"))
                hover_ok.append(rises([tr[v]["hover_points_mean"] for v in vals]))
        if r_comm:
            m = median(r_comm)
            V.claim(6, "trade-off's estimation error about an order of magnitude below comm-only",
                    "MSE(comm-only)/MSE(trade-off) " + "; ".join(meas_comm),
                    "confirmed" if T["order_low"] <= m <= T["order_high"] and min(r_comm) > 1
                    else "partly confirmed" if m > 1.5 else "not confirmed",
                    f"confirmed: median ratio in [{T['order_low']:g}, {T['order_high']:g}] and "
                    "every ratio > 1; partly: median > 1.5 but outside the band", var)
        if r_str:
            V.claim(6, "trade-off's estimation error more than two orders of magnitude below "
                    "straight", "MSE(straight)/MSE(trade-off) " + "; ".join(meas_str),
                    "confirmed" if min(r_str) >= T["two_orders"] else "partly confirmed"
                    if median(r_str) >= T["two_orders"] or min(r_str) > 10 else "not confirmed",
                    f"confirmed: every ratio >= {T['two_orders']:g}; partly: the median is, or "
                    "every ratio > 10", var)
        if losses:
            V.claim(6, "the trade-off costs a (small) loss in rate against comm-only",
                    "rate loss 1 - R(trade-off)/R(comm-only): " + "; ".join(meas_loss),
                    "confirmed" if min(losses) >= -1e-4 and 0 < median(losses) <= T["small_rate_loss"]
                    else "partly confirmed" if median(losses) > 0 else "not confirmed",
                    f"confirmed: loss >= 0 everywhere, median in (0, "
                    f"{100 * T['small_rate_loss']:g}%]; partly: median loss > 0", var)
        if sens_ok:
            V.claim(6, "the trade-off's sensing improves as E_tot grows", "; ".join(sens_meas),
                    verdict_of(sum(sens_ok), len(sens_ok)),
                    "MSE trend falling and CRB non-increasing (Fig. 5's rule), per method", var)
        if t_rate_ok:
            V.claim(6, "the trade-off's mean rate grows with E_tot", "; ".join(t_rate_meas),
                    verdict_of(sum(t_rate_ok), len(t_rate_ok)),
                    "non-decreasing per method (drops under 0.1% ignored)", var)
    if rate_ok:
        V.claim(6, "the mean rate of the benchmarks grows with E_tot", "; ".join(rate_meas),
                verdict_of(sum(rate_ok), len(rate_ok)),
                "non-decreasing (drops under 0.1% ignored); the paper states it for the proposed "
                "design, shown here for comm-only and sensing-only")
    if hover_ok and straight:
        st_more = [straight[r["value"]]["hover_points_mean"] >= r["hover_points_mean"]
                   for r in fig.sweep_rows if r["approach"] != "straight" and r["value"] in straight]
        V.claim(6, "more hovering points with larger E_tot; straight hovers at the most points",
                f"hovering points non-decreasing in {sum(hover_ok)}/{len(hover_ok)} designed "
                f"series; straight >= the design at {sum(st_more)}/{len(st_more)} points",
                "confirmed" if all(hover_ok) and all(st_more) else "partly confirmed"
                if any(hover_ok) else "not confirmed", "both parts must hold everywhere")
    rows = sorted(fig.sweep_rows, key=lambda r: (float(r["value"]), r["approach"], r["variant"],
                                                 r["method"]))
    return sweep_table(rows, "E_tot (kJ)", 1e-3)


def mission_table(rows: list[dict], key_title: str, scale=1.0) -> str:
    return md_table([key_title, "scaling", "method", "waypoints", "hover pts", "CRB (m^2)",
                     "error (m)", "rate (Mbit/s)", "energy (kJ)", "path (m)",
                     "mean dist. user (m)", "mean hover dist. target (m)",
                     "hover angle spread (deg)", "failure"],
                    [[fmt(num(r["value"]) * scale), r["variant"], r["method"], r["waypoints"],
                      r["hover_points"], r["crb_m2"], r["estimate_error_m"],
                      r["rate_avg_bps"] / 1e6, r["energy_j"] / 1e3, r["path_length_m"],
                      r["mean_dist_user_m"], r["mean_hover_dist_target_m"],
                      r["hover_angle_spread_deg"], r["solver_failure"]] for r in rows])


def mission_rows(fig: Figure, entry: dict, method: str) -> list[dict]:
    return sorted([r for r in fig.missions if r["mission"] == entry["name"]
                   and r["method"] == method], key=lambda r: num(r["value"]))


def claims_fig7(fig: Figure, V: Verdicts) -> str:
    for e in fig.cfg["missions"]:
        longer, closer, meas = [], [], []
        for method in ("sca", "direct"):
            rows = mission_rows(fig, e, method)
            if len(rows) < 2:
                continue
            length = [r["path_length_m"] for r in rows]
            du = [r["mean_dist_user_m"] for r in rows]
            longer.append(rises(length))
            closer.append(falls(du))
            meas.append(f"{method}: path {arrow(length, lambda x: f'{x:.0f}')} m; mean distance "
                        f"to the user {arrow(du, lambda x: f'{x:.0f}')} m; rate "
                        f"{arrow([r['rate_avg_bps'] for r in rows], lambda x: f'{x / 1e6:.3g}')}"
                        f" Mbit/s; CRB {arrow([r['crb_m2'] for r in rows])} m^2")
        if longer:
            V.claim(7, "with larger E_tot the UAV flies a longer path", "; ".join(meas),
                    verdict_of(sum(longer), len(longer)),
                    "path length (from the base) non-decreasing in E_tot, per method",
                    variant_of(e))
            V.claim(7, "the mean distance to the user falls as E_tot grows (better rate)",
                    "see the previous row", verdict_of(sum(closer), len(closer)),
                    "mean horizontal distance of the waypoints to the user non-increasing, per "
                    "method", variant_of(e))
    rows = sorted(fig.missions, key=lambda r: (r["variant"], r["method"], num(r["value"])))
    write_csv(fig.dir / "fig7.csv", MISSION_COLUMNS, rows)
    write_paths_csv(fig, fig.dir / "fig7_paths.csv")
    return "One mission per energy and method (seed 1).\n\n" + mission_table(rows, "E_tot (kJ)",
                                                                            1e-3)


def claims_fig8(fig: Figure, V: Verdicts) -> str:
    factor = fig.checks_cfg.get("sharp_factor", 3.0)
    for var in variants(fig.cfg["sweep"]):
        entries = [e for e in fig.cfg["sweep"] if variant_of(e) == var]
        sharp, meas_sharp, tradeoff_ok, meas_tr, spread = [], [], [], [], {}
        for entry in entries:
            for method in ("sca", "direct"):
                rows = sweep_series(fig, sweep=entry["name"], method=method)
                if len(rows) < 3:
                    continue
                eta = [float(r["value"]) for r in rows]
                lm = [math.log10(r["mse_m2"]) if r["mse_m2"] > 0 else math.nan for r in rows]
                rate = [r["rate_avg_bps_mean"] for r in rows]
                lab = f"{entry.get('label')} {method}"
                if eta[0] == 0 and eta[1] == 0.25:
                    first = abs(lm[1] - lm[0])
                    later = max(abs(d) for d in steps(lm[1:])) if len(lm) > 2 else 0.0
                    sharp.append(first >= factor * later)
                    drop1 = 1 - rate[1] / rate[0]
                    later_r = max(abs(d) for d in steps(rate[1:])) / rate[0] if len(rate) > 2 else 0
                    odd = [f"eta = {r['value']} (MSE/CRB {fmt(r['mse_over_crb'], 3)})"
                           for r in rows if r["mse_over_crb"] > 10]
                    meas_sharp.append(
                        f"{lab}: |dlog10 MSE| {first:.2f} from eta 0 to 0.25, at most {later:.2f} "
                        f"per later step; rate change {-100 * drop1:+.2g}% from 0 to 0.25, at most "
                        f"{100 * later_r:.2g}% per later step"
                        + (f" [MSE dominated by a mirror-image run at {', '.join(odd)}: see 'How "
                           "close the MLE comes to the CRB']" if odd else ""))
                tradeoff_ok.append(rate[0] > rate[-1] and rows[0]["mse_m2"] > rows[-1]["mse_m2"])
                spread[lab] = (max(rate) - min(rate)) / max(rate)
                meas_tr.append(f"{lab}: rate {fmt(rate[0] / 1e6)} -> {fmt(rate[-1] / 1e6)} Mbit/s, "
                               f"MSE {fmt(rows[0]['mse_m2'])} -> {fmt(rows[-1]['mse_m2'])} m^2 "
                               "(eta 0 -> 1)")
        if tradeoff_ok:
            small, large = entries[0], entries[-1]
            small_more = all(spread.get(f"{small.get('label')} {m}", 0) >=
                             spread.get(f"{large.get('label')} {m}", 0) for m in ("sca", "direct"))
            V.claim(8, "a trade-off between rate and estimation error, mostly at small E_tot",
                    "; ".join(meas_tr) + "; relative rate spread over eta: " +
                    ", ".join(f"{k} {100 * v:.2g}%" for k, v in spread.items()),
                    "confirmed" if all(tradeoff_ok) and small_more else "partly confirmed"
                    if any(tradeoff_ok) else "not confirmed",
                    "rate and MSE both lower at eta = 1 than at eta = 0 in every series "
                    f"(partly: in some), and the rate spread at {small.get('label')} >= at "
                    f"{large.get('label')}", var)
        if sharp:
            V.claim(8, "sharp change from eta = 0 to 0.25, smooth from 0.25 to 1",
                    "; ".join(meas_sharp), verdict_of(sum(sharp), len(sharp)),
                    f"per series, the |log10 MSE| step 0 -> 0.25 >= {factor:g} x the largest "
                    f"later step: {sum(sharp)}/{len(sharp)} series", var)
    for e in fig.cfg.get("missions", []):
        closer, meas = [], []
        for method in ("sca", "direct"):
            rows = mission_rows(fig, e, method)
            if len(rows) < 2:
                continue
            d = [r["mean_hover_dist_target_m"] for r in rows]
            sp = [r["hover_angle_spread_deg"] for r in rows]
            closer.append((falls(d, 0.02), d[-1] < d[0], sp[-1] >= sp[0]))
            meas.append(f"{method}: mean hover distance to the target "
                        f"{arrow(d, lambda x: f'{x:.0f}')} m, angular spread of the hovering "
                        f"points seen from the target {arrow(sp, lambda x: f'{x:.0f}')} deg")
        if closer:
            V.claim(8, "a larger eta flies closer to the target, hovering points seen from more "
                    "directions (Fig. 8c)", "; ".join(meas),
                    "confirmed" if all(a and c for a, b, c in closer) else "partly confirmed"
                    if all(b for a, b, c in closer) else "not confirmed",
                    "confirmed: distance non-increasing in eta (2% slack) and spread at eta = 1 "
                    ">= at eta = 0; partly: only the distance at eta = 1 below eta = 0",
                    variant_of(e))
    rows = sorted(fig.sweep_rows, key=lambda r: (r["variant"], r["sweep"], r["method"],
                                                 float(r["value"])))
    mrows = sorted(fig.missions, key=lambda r: (r["variant"], r["method"], num(r["value"])))
    write_csv(fig.dir / "fig8_missions.csv", MISSION_COLUMNS, mrows)
    write_paths_csv(fig, fig.dir / "fig8_paths.csv")
    return (sweep_table(rows, "eta") + "\n\nPaths at E_tot = 30 kJ (one mission each, seed 1):\n\n"
            + mission_table(mrows, "eta"))


def claims_fig9(fig: Figure, V: Verdicts) -> str:
    for var, ms_e, one_e in fig9_pairs(fig):
        better_mse, better_crb, lower_rate, meas, trend = [], [], [], [], []
        for method in ("sca", "direct"):
            ms = sweep_series(fig, sweep=ms_e["name"], method=method)
            one = sweep_series(fig, sweep=one_e["name"], method=method)
            if not ms or not one:
                continue
            o = one[0]
            bm = [r["mse_m2"] < o["mse_m2"] for r in ms]
            bc = [r["crb_m2_mean"] < o["crb_m2_mean"] for r in ms]
            lr = [r["rate_avg_bps_mean"] < o["rate_avg_bps_mean"] for r in ms]
            better_mse += bm
            better_crb += bc
            lower_rate += lr
            meas.append(f"{method}: one-stage MSE {fmt(o['mse_m2'])}, CRB {fmt(o['crb_m2_mean'])}, "
                        f"rate {fmt(o['rate_avg_bps_mean'] / 1e6)} Mbit/s; multi-stage MSE lower "
                        f"at {sum(bm)}/{len(bm)} N_stg (MSE ratio multi/one "
                        + ", ".join(fmt(ratio(r["mse_m2"], o["mse_m2"]), 3) for r in ms)
                        + f"), CRB lower at {sum(bc)}/{len(bc)}, rate lower at "
                        f"{sum(lr)}/{len(lr)}")
            trend.append((share_falling([r["mse_m2"] for r in ms]),
                          share_falling([r["crb_m2_mean"] for r in ms]), method))
        if not better_mse:
            continue
        n = len(better_mse)
        V.claim(9, "multi-stage improves sensing over one-stage", "; ".join(meas),
                "confirmed" if all(better_mse) else "partly confirmed"
                if sum(better_mse) + sum(better_crb) >= n else "not confirmed",
                "confirmed: MSE lower at every N_stg for both methods; partly: MSE or CRB lower "
                "at half the points or more", var)
        V.claim(9, "multi-stage lowers the rate against one-stage",
                f"rate lower at {sum(lower_rate)}/{n} points (see the row above)",
                verdict_of(sum(lower_rate), n), "multi-stage rate below one-stage's, per N_stg",
                var)
        V.claim(9, "the estimation error falls as N_stg grows (the paper hedges: 'in some cases' "
                "more stages help)", "; ".join(f"{m}: MSE falls in {100 * a:.0f}% of the N_stg "
                                               f"steps, CRB in {100 * b:.0f}%" for a, b, m in trend),
                "confirmed" if all(a >= T["trend_share"] for a, b, m in trend) else
                "partly confirmed" if any(a >= 0.5 or b >= 0.5 for a, b, m in trend)
                else "not confirmed",
                f"MSE falls in >= {100 * T['trend_share']:.0f}% of the steps, per method", var)
    rows = sorted(fig.sweep_rows, key=lambda r: (r["variant"], r["sweep"], r["method"],
                                                 float(r["value"])))
    return ("`value` is N_stg for the multi-stage rows and E_tot (J) for one-stage.\n\n"
            + sweep_table(rows, "N_stg / E_tot (J)"))


CLAIMS = {4: claims_fig4, 5: claims_fig5, 6: claims_fig6, 7: claims_fig7, 8: claims_fig8,
          9: claims_fig9}


def efficiency_section(figs: dict, V: Verdicts) -> str:
    """MSE/CRB over every sweep row (reused rows once)."""
    rows = [r for n, fig in sorted(figs.items()) for r in fig.sweep_rows
            if not r["source"].endswith("(reused)")]
    by = {}
    for r in rows:
        by.setdefault((r["approach"], r["variant"] if r["approach"] in
                       ("tradeoff", "one-stage") else "-", r["method"]), []).append(r)
    table = []
    for (a, var, m), rs in sorted(by.items()):
        f = [r["mse_over_crb"] for r in rs if math.isfinite(r["mse_over_crb"])]
        table.append([a, var, m, len(rs), len(f), median(f) if f else math.nan,
                      min(f) if f else math.nan, max(f) if f else math.nan,
                      sum(T["eff_low"] <= x <= T["eff_high"] for x in f)])
    designed = [r["mse_over_crb"] for r in rows
                if r["approach"] in ("tradeoff", "sensing-only", "one-stage")
                and math.isfinite(r["mse_over_crb"])]
    runs = sorted({r["runs"] for r in rows})
    if designed:
        inside = sum(T["eff_low"] <= x <= T["eff_high"] for x in designed)
        V.claim("all", "(implicit in Fig. 5) the MLE's MSE comes close to the CRB",
                f"MSE/CRB median {median(designed):.3g}, {min(designed):.3g}..{max(designed):.3g};"
                f" {inside}/{len(designed)} points in [{T['eff_low']:g}, {T['eff_high']:g}] "
                f"(trade-off, sensing-only, one-stage; {'/'.join(map(str, runs))} runs per point)",
                "confirmed" if inside >= 0.8 * len(designed) else "partly confirmed"
                if inside >= 0.5 * len(designed) else "not confirmed",
                "confirmed when >= 80% of the points lie in the band (the band allows for the "
                "Monte Carlo noise of the MSE)")
    text = md_table(["approach", "scaling", "method", "points", "finite", "median MSE/CRB",
                     "min", "max", f"in [{T['eff_low']:g}, {T['eff_high']:g}]"], table)
    outliers = [r for r in rows if math.isfinite(r["mse_over_crb"]) and r["mse_over_crb"] > 10]
    if outliers:
        text += ("\n\nPoints with MSE/CRB > 10: the CRB is a local bound; with hovering points "
                 "nearly on one line the range measurements cannot tell the target from its "
                 "mirror image across that line (isac warns), and a single run whose MLE lands on "
                 "the mirror image dominates the mean:\n\n" + md_table(
                     ["fig.", "sweep", "scaling", "key", "value", "approach", "method", "runs",
                      "MSE (m^2)", "CRB (m^2)", "MSE/CRB"],
                     [[r["figure"], r["sweep"], r["variant"], r["key"], r["value"], r["approach"],
                       r["method"], r["runs"], r["mse_m2"], r["crb_m2_mean"], r["mse_over_crb"]]
                      for r in outliers]))
    return text


# ---- the report ------------------------------------------------------------------------------

def report(figs: dict, V: Verdicts, args, info: dict, image_prefix: str) -> str:
    smoke = args.smoke
    out = []
    out.append("# Reproduction of the paper's evaluation (Section V, Figs. 4-9)\n")
    if smoke:
        out.append("> **SMOKE RUN** (`--smoke`): reduced grids and "
                   f"{args.runs} Monte Carlo runs per point. These numbers only check that the "
                   "pipeline works and that the robust qualitative claims hold; they are not the "
                   "reproduction.\n")
    elif args.runs != 100:
        out.append(f"> **{args.runs} Monte Carlo runs per point**, not the paper's 100 (see the "
                   "wall times and the extrapolation to 100 runs below). "
                   f"The MSE carries a relative standard error of roughly 1/sqrt({args.runs}) = "
                   f"{100 / math.sqrt(args.runs):.0f}%.\n")
    out.append("Generated by `scripts/reproduce.py` from the measured CSVs "
               f"(`{args.out_rel}/figN/figN.csv`); do not edit by hand, rerun instead.\n")
    out.append(f"- Command: `{info['command']}` (everything: `scripts/reproduce.sh --runs 100`)")
    out.append(f"- Monte Carlo runs per point: {args.runs}; noise seed 1 (common random numbers "
               "across the points of a sweep); both stage solvers, `sca` and `direct`")
    out.append(f"- Figures: {', '.join(str(n) for n in sorted(figs))}")
    out.append(f"- Date: {info['date']}; isac `{info['isac']}`; git `{info['git']}`"
               + (f" (report regenerated {info['regenerated']} with `--report-only` from that "
                  "run's outputs)" if info.get("regenerated") else ""))
    if info.get("scheduler") == "slurm":
        out.append("- Run on a Slurm cluster (`--slurm`, docs/CLUSTER.md): one job array per "
                   "figure (each `--threads 1`; sweeps split into one shard per point), then "
                   "`isac merge` and this report as dependent jobs; wall times are not "
                   "measured (0 s below)")
    else:
        out.append(f"- Machine: {info['cores']} cores ({info['machine']}), shared with other "
                   f"work: load average (1, 5, 15 min) {info['load_start']} at the start, "
                   f"{info['load_end']} at the end; 1-minute load during the run "
                   f"{info['load_during']} (this run itself adds about {args.jobs}); `uptime` "
                   f"at the end: {info['uptime_end']}")
        out.append(f"- Wall time of the whole run: **{info['total_s']:.0f} s "
                   f"({info['total_s'] / 60:.1f} min)**, {args.jobs} isac processes at a time "
                   "(each `--threads 1`; sweeps split into one shard per point, then `isac "
                   "merge`)")
    if args.runs < 100 and not smoke and info.get("scheduler") != "slurm":
        est = sum(sum(t.seconds * (100 / args.runs if t.per_run else 1) for t in f.tasks)
                  for f in figs.values()) / args.jobs
        out.append(f"- Extrapolated to the paper's 100 runs (command times scale with the runs; "
                   f"{args.jobs} at a time, same load): about {est / 60:.0f} min")
    fails = sum(f.failures for f in figs.values())
    out.append(f"- Solver failures (runs or missions with a failed stage; exit code 3, results "
               f"kept): {fails} in total\n")
    scale = 100 / args.runs if args.runs < 100 and not smoke else None

    def at100(f: Figure) -> str:
        return f"{sum(t.seconds * (scale if t.per_run else 1) for t in f.tasks) / args.jobs:.0f}"

    out.append(md_table(["figure", "wall time (s)", "isac commands", "sum of command times (s)",
                         "solver failures"] + (["est. wall at 100 runs (s)"] if scale else []),
                        [[f"Fig. {n}", f"{f.seconds:.1f}", len(f.tasks),
                          f"{sum(t.seconds for t in f.tasks):.1f}", f.failures]
                         + ([at100(f)] if scale else [])
                         for n, f in sorted(figs.items())]))
    out.append("")
    out.append("Choices (see `experiments/README.md`): Fig. 6's trade-off uses eta = 0.5 (its "
               "caption gives none; Fig. 7, which the text uses to explain Fig. 6, fixes 0.5). "
               "Every trade-off design runs twice: with the default objective scaling "
               "`design.scaling = \"paper\"` (J = eta CRB[m^2] - (1 - eta) Rbar/B, MODEL.md "
               "clarification 3) and with `\"reference\"` (both terms divided by their value on "
               "the stage's straight initial path); rows and claims say which (`scaling`). "
               "Comm-only and sensing-only have one term, so they do not depend on the scaling "
               "and run once. Straight has no design and runs once (method `-`). Fig. 5's a = 10 "
               "series reuses Fig. 6's sensing-only rows when both figures run together (same "
               "configuration). CRB: trace of the inverse FIM at the true target over all "
               "hovering points (m^2, mean over the runs); MSE: mean squared error of the MLE "
               "(grid search, then Levenberg-Marquardt).\n")

    out.append("## Claims of the paper against the measurements\n")
    out.append("Thresholds (in `scripts/reproduce.py`, `T`): " + ", ".join(
        f"{k} = {v:.3g}" for k, v in T.items()) + ".\n")
    out.append(md_table(["fig.", "claim", "measured", "verdict", "reason"],
                        [[c["figure"], c["claim"], c["measured"], f"**{c['verdict']}**",
                          c["reason"]] for c in V.claims]))
    out.append("")
    if V.checks:
        n_bad = sum(not c["ok"] for c in V.checks)
        out.append(f"### Robust checks ({'smoke: the run fails on any' if smoke else 'informational'})"
                   f": {len(V.checks) - n_bad}/{len(V.checks)} pass\n")
        out.append(md_table(["fig.", "check", "result", "detail"],
                            [[c["figure"], c["check"], "pass" if c["ok"] else "**FAIL**",
                              c["detail"]] for c in V.checks]))
        out.append("")
    out.append("## How close the MLE comes to the CRB\n")
    out.append("MSE/CRB per sweep point is the column `MSE/CRB` of each table below (1 means the "
               "MLE attains the bound; with R runs the MSE itself has a relative standard error "
               "of roughly 1/sqrt(R)). Summary over all sweep points (reused rows counted once):\n")
    out.append(info["efficiency"])
    out.append("")
    for n in sorted(figs):
        f = figs[n]
        out.append(f"## Fig. {n}: {f.title}\n")
        out.append(f"![Fig. {n}]({image_prefix}fig{n}.png)\n")
        out.append(f"Data: `{args.out_rel}/fig{n}/fig{n}.csv`. Wall time {f.seconds:.0f} s, "
                   f"solver failures {f.failures}.\n")
        out.append(info["tables"][n])
        if f.notes:
            out.append("\nNotes:\n" + "\n".join(f"- {x}" for x in f.notes))
        out.append("")
    out += separate_studies()
    return "\n".join(out) + "\n"


def separate_studies() -> list[str]:
    """docs/results/*.md verbatim, in name order: studies run by their own scripts (each file
    says its command), kept when this report is regenerated."""
    out = []
    for path in sorted((ROOT / "docs" / "results").glob("*.md")):
        out.append(path.read_text().rstrip() + "\n")
    return out


# ---- main ------------------------------------------------------------------------------------

def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, allow_abbrev=False,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=None,
                    help="Monte Carlo runs per point (default 100; --smoke: 3)")
    ap.add_argument("--figures", default=",".join(map(str, ALL_FIGURES)),
                    help="comma-separated figure numbers (default 4,5,6,7,8,9)")
    ap.add_argument("--out", default=None,
                    help="output folder (default results/paper; --smoke: results/smoke)")
    ap.add_argument("--smoke", action="store_true",
                    help="reduced run that checks the robust claims; never writes docs/")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2,
                    help="isac processes at a time (default: the number of cores)")
    ap.add_argument("--isac", default=str(ROOT / "build/release/app/isac"), help="the isac program")
    ap.add_argument("--no-docs", action="store_true", help="do not write docs/RESULTS.md")
    ap.add_argument("--verbose", action="store_true", help="print every command's time")
    ap.add_argument("--report-only", action="store_true",
                    help="run nothing: rebuild the CSVs, PNGs and RESULTS.md from the outputs of "
                         "an earlier run in --out (same --runs, --smoke, --figures); its wall "
                         "times come from DIR/run.json")
    ap.add_argument("--slurm", action="store_true",
                    help="submit to Slurm instead of running here: one job array per figure, "
                         "merge and report jobs after it (docs/CLUSTER.md); arguments this "
                         "script does not know are passed to every sbatch, e.g. "
                         "--partition=short --time=02:00:00")
    ap.add_argument("--no-wait", action="store_true",
                    help="--slurm: return once the jobs are submitted (default: wait for the "
                         "report job)")
    ap.add_argument("--sbatch", default="sbatch", help="--slurm: the sbatch program")
    args, extra = ap.parse_known_args()
    if extra and not args.slurm:
        ap.error(f"unrecognized arguments: {' '.join(extra)} (sbatch options need --slurm)")
    args.sbatch_options = extra
    if args.slurm and args.report_only:
        ap.error("--slurm and --report-only exclude each other")
    try:
        wanted = sorted({int(x) for x in args.figures.split(",") if x.strip()})
    except ValueError:
        ap.error(f"--figures = {args.figures!r}: expected numbers like 4,5,6")
    bad = [n for n in wanted if n not in ALL_FIGURES]
    if bad or not wanted:
        ap.error(f"--figures: {bad or 'none'} not among {ALL_FIGURES}")
    if args.runs is None:
        args.runs = SMOKE_RUNS if args.smoke else 100
    if args.runs < 1 or args.jobs < 1:
        ap.error("--runs and --jobs must be positive")
    args.out = Path(args.out or ("results/smoke" if args.smoke else "results/paper"))
    if not args.out.is_absolute():
        args.out = ROOT / args.out
    try:
        args.out_rel = str(args.out.relative_to(ROOT))
    except ValueError:
        args.out_rel = str(args.out)
    earlier = None
    if args.report_only:
        try:
            earlier = json.loads((args.out / "run.json").read_text())
        except (OSError, ValueError):
            print(f"reproduce: --report-only: no {args.out_rel}/run.json (run first)",
                  file=sys.stderr)
            return 2
        if (earlier["runs"], earlier["smoke"], earlier["figures"]) != (args.runs, args.smoke,
                                                                      wanted):
            print(f"reproduce: --report-only: {args.out_rel} holds a run with --runs "
                  f"{earlier['runs']}, smoke {earlier['smoke']}, figures {earlier['figures']}",
                  file=sys.stderr)
            return 2
        args.isac = str(args.out / "bin" / "isac")
    isac_src = Path(args.isac).resolve()
    if not isac_src.exists():
        print(f"reproduce: {isac_src} not found; build it first (scripts/reproduce.sh does)",
              file=sys.stderr)
        return 2
    # Run a private copy: a rebuild of the tree during a long run must not swap the program.
    args.out.mkdir(parents=True, exist_ok=True)
    args.isac = args.out / "bin" / "isac"
    args.isac.parent.mkdir(exist_ok=True)
    if not args.report_only:
        shutil.copy2(isac_src, args.isac)
    if subprocess.run([str(args.isac), "--help"], capture_output=True).returncode != 0:
        print(f"reproduce: {isac_src} does not run (is a build writing it?)", file=sys.stderr)
        return 2
    isac_built = _dt.datetime.fromtimestamp(isac_src.stat().st_mtime).strftime("%Y-%m-%d %H:%M")

    info = {"date": _dt.datetime.now().strftime("%Y-%m-%d %H:%M"),
            "command": "python3 scripts/reproduce.py " + " ".join(sys.argv[1:]),
            "cores": os.cpu_count(), "machine": platform.processor() or platform.machine(),
            "load_start": loadavg(),
            "isac": f"{os.path.relpath(isac_src, ROOT)}, built {isac_built}",
            "tables": {}}
    try:
        info["git"] = subprocess.run(["git", "describe", "--always", "--dirty"], cwd=ROOT,
                                     capture_output=True, text=True).stdout.strip() or "unknown"
    except OSError:
        info["git"] = "unknown"
    print(f"reproduce: figures {wanted}, {args.runs} runs, out {args.out_rel}"
          f"{' (smoke)' if args.smoke else ''}; load {info['load_start']}", flush=True)
    t_all = time.monotonic()
    sampler = LoadSampler()
    if not earlier:
        sampler.start()
    figs: dict[int, Figure] = {}
    planned = []
    V = Verdicts()
    try:
        for n in [x for x in ORDER if x in wanted]:
            fig = Figure(n, args)
            fig.dir.mkdir(parents=True, exist_ok=True)
            t0 = time.monotonic()
            merges = plan_sweeps(fig, figs)
            missions = plan_missions(fig)
            solves = plan_solves(fig)
            if args.slurm:  # planned here, run by the cluster (reproduce_slurm.submit below)
                planned.append((n, fig.tasks, merges))
                figs[n] = fig
                continue
            if earlier:
                seconds = {lab: sec for lab, sec, rc in earlier["figs"][str(n)]["tasks"]}
                for t in fig.tasks:
                    t.seconds, t.rc = seconds.get(t.label, 0.0), 0
            else:
                print(f"Fig. {n}: {len(fig.tasks)} isac commands ...", flush=True)
                run_tasks(fig.tasks, args.jobs, args.verbose)
            for entry, method, out, n_points in merges:
                collect_sweep(fig, entry, method, out, n_points)
            for entry, method, value, out in missions:
                collect_mission(fig, entry, method, value, out)
            for entry, method, out in solves:
                with open(out) as f:
                    res = json.load(f)
                res["variant"] = variant_of(entry)
                fig.solves[(entry["name"], method)] = res
                fig.failures += int(bool(res.get("solver_failure")))
            if not earlier:
                save_times(fig.tasks, args.runs)
            if fig.sweep_rows:
                write_csv(fig.dir / f"fig{n}.csv", SWEEP_COLUMNS,
                          sorted(fig.sweep_rows, key=lambda r: (r["sweep"], r["method"],
                                                                float(r["value"]), r["approach"])))
            info["tables"][n] = CLAIMS[n](fig, V)
            PLOTS[n](fig)
            fig.seconds = earlier["figs"][str(n)]["seconds"] if earlier else time.monotonic() - t0
            figs[n] = fig
            print(f"Fig. {n}: {fig.seconds:.1f} s wall ({sum(t.seconds for t in fig.tasks):.1f} s "
                  f"of commands), {fig.failures} solver failures", flush=True)
    except CommandFailed as e:
        print(f"reproduce: {e}", file=sys.stderr)
        return 1
    except subprocess.CalledProcessError as e:
        print(f"reproduce: {' '.join(e.cmd)} exited with {e.returncode}", file=sys.stderr)
        return 1
    if args.slurm:
        sampler.stop.set()
        # What --report-only (the report job) expects of a run; times are not measured there.
        keep = ("date", "command", "cores", "machine", "load_start", "isac", "git")
        run = {k: info[k] for k in keep}
        run.update({"total_s": 0.0, "load_end": "(Slurm)", "uptime_end": "(Slurm)",
                    "load_during": "(Slurm: not measured)", "runs": args.runs,
                    "smoke": args.smoke, "figures": wanted, "scheduler": "slurm",
                    "figs": {str(n): {"seconds": 0.0,
                                      "tasks": [[t.label, 0.0, 0] for t in f.tasks]}
                             for n, f in figs.items()}})
        (args.out / "run.json").write_text(json.dumps(run, indent=1) + "\n")
        try:
            return reproduce_slurm.submit(planned, args, wanted, ROOT)
        except reproduce_slurm.SubmitFailed as e:
            print(f"reproduce: {e}", file=sys.stderr)
            return 1
    info["total_s"] = time.monotonic() - t_all
    sampler.stop.set()
    info["load_during"] = sampler.summary()
    info["load_end"] = loadavg()
    info["uptime_end"] = uptime_text()
    keep = ("date", "command", "cores", "machine", "load_start", "isac", "git", "total_s",
            "load_end", "uptime_end", "load_during")
    if earlier:
        info.update({k: earlier[k] for k in keep})
        info["scheduler"] = earlier.get("scheduler", "local")
        info["regenerated"] = _dt.datetime.now().strftime("%Y-%m-%d %H:%M")
    else:
        run = {k: info[k] for k in keep}
        run.update({"runs": args.runs, "smoke": args.smoke, "figures": wanted,
                    "figs": {str(n): {"seconds": f.seconds,
                                      "tasks": [[t.label, t.seconds, t.rc] for t in f.tasks]}
                             for n, f in figs.items()}})
        (args.out / "run.json").write_text(json.dumps(run, indent=1) + "\n")
    info["efficiency"] = efficiency_section(figs, V)

    # Reports: always in the output folder; docs/ only for a full (non-smoke) run.
    (args.out / "RESULTS.md").write_text(report(figs, V, args, info, ""))
    for n in figs:  # the PNGs next to the report
        src = args.out / f"fig{n}" / f"fig{n}.png"
        if src.exists():
            shutil.copy(src, args.out / f"fig{n}.png")
    if not args.smoke and not args.no_docs and wanted != ALL_FIGURES:
        print("reproduce: docs/ not updated (only a full run of every figure writes it)")
    elif not args.smoke and not args.no_docs:
        figdir = ROOT / "docs" / "figures"
        figdir.mkdir(parents=True, exist_ok=True)
        for n in figs:
            src = args.out / f"fig{n}" / f"fig{n}.png"
            if src.exists():
                shutil.copy(src, figdir / f"fig{n}.png")
        (ROOT / "docs" / "RESULTS.md").write_text(report(figs, V, args, info, "figures/"))
        print("reproduce: wrote docs/RESULTS.md and docs/figures/")

    print("\nClaims:")
    for c in V.claims:
        print(f"  Fig. {c['figure']}: {c['claim']}: {c['verdict'].upper()}")
    bad = [c for c in V.checks if not c["ok"]]
    print(f"\nRobust checks: {len(V.checks) - len(bad)}/{len(V.checks)} pass")
    for c in bad:
        print(f"  FAIL Fig. {c['figure']}: {c['check']}: {c['detail']}")
    print(f"\nWall time: {info['total_s']:.1f} s total; " + ", ".join(
        f"Fig. {n} {f.seconds:.1f} s" for n, f in sorted(figs.items())))
    print(f"Report: {args.out_rel}/RESULTS.md; load {info['load_start']} -> {info['load_end']}")
    if args.smoke and bad:
        print("reproduce: smoke checks failed", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
