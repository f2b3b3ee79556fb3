"""Planning: a figure's configuration (experiments/figN.toml) turned into the isac commands
that produce it (sweep shards, missions, solves), each a run.Task, and what to collect from
their outputs afterwards."""
from __future__ import annotations

import shutil
import tomllib
from pathlib import Path

from .common import EXPERIMENTS
from .run import Task, load_times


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


def variant_of(entry: dict) -> str:
    return entry.get("variant", "paper scaling")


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


# ---- the tasks of a figure -------------------------------------------------------------------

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
                # (not out.with_suffix: a value like 0.75 would lose its ".75")
                log = out.parent / f"{out.name}.log"
                fig.tasks.append(Task(label, cmd, log, 5.0, per_run=False))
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
