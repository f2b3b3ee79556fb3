"""Planning: a figure's configuration (experiments/figN.toml) turned into the isac commands
that produce it (sweep shards, missions, solves), each a run.Task, and what to collect from
their outputs afterwards.

Every scenario value of a command is isac's own (isac.py): the figure's [scenario] overrides,
an entry's `set`, a mission's value and the key flags' values (--eta, --n) are read by
`isac keys --json` and written into the command in the text isac gives back; two entries have
the same configuration when isac reads the same scenario from them; the energy and eta of a
command's cost estimate are the scenario's. Nothing here formats, parses or defaults a value
by itself; the one exception, the expansion of a sweep's first:last:step for the labels and
the shard count, is isac.sweep_values, checked against isac's sweep.csv by collect."""
from __future__ import annotations

import shutil
import tomllib
from pathlib import Path

from .common import EXPERIMENTS
from .isac import Scenario, sweep_values, toml_literal, values_argument
from .run import Task, load_times


def flatten(table: dict, prefix="") -> dict:
    out = {}
    for k, v in table.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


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

    def assignments(self, extra: dict | None = None, texts: dict | None = None) -> dict:
        """key -> TOML text: the figure's [scenario] overrides, then `extra` (values as tomllib
        read them), then `texts` (TOML text already: a sweep's value), in that order."""
        merged = {k: toml_literal(v) for k, v in self.overrides.items()}
        merged.update({k: toml_literal(v) for k, v in (extra or {}).items()})
        merged.update(texts or {})
        return merged

    def resolve(self, extra: dict | None = None, texts: dict | None = None,
                flags: dict | None = None) -> tuple[Scenario, list[str]]:
        """The --set arguments of the assignments in isac's text, and isac's reading of the
        command's scenario: the assignments, then the key flags' values (key -> value, e.g.
        {"design.eta": 0.5} for --eta), applied after --set as isac applies a key flag."""
        assigned = self.assignments(extra, texts)
        scenario = self.args.program.scenario(assigned)
        sets = []
        for k in assigned:
            sets += ["--set", f"{k}={scenario.text(k)}"]
        if flags:
            full = dict(assigned)
            full.update({k: toml_literal(v) for k, v in flags.items()})
            scenario = self.args.program.scenario(full)
        return scenario, sets

    def spec(self, entry: dict):
        """The values of a sweep entry as written (smoke_values in a smoke run)."""
        return entry.get("smoke_values", entry["values"]) if self.args.smoke else entry["values"]

    def values(self, entry: dict) -> list[str]:
        return sweep_values(self.spec(entry))


def variant_of(entry: dict) -> str:
    return entry.get("variant", "paper scaling")


def estimate_cost(key_text: str, approach: str, method: str, scenario: Scenario,
                  runs: int) -> float:
    """Seconds: measured by an earlier run if known, else a rough guess from the command's
    scenario (sensing-heavy SCA designs are the slowest), only to start the long shards first."""
    known = load_times().get(key_text)
    if known is not None:
        return known * runs
    energy = float(scenario.value("uav.energy_j"))
    eta = float(scenario.value("design.eta"))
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
    same = (fig.resolve(entry.get("set"))[0] == other.resolve(src.get("set"))[0]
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
        flags = {"design.eta": entry["eta"]} if "eta" in entry else {}
        scenario, sets = fig.resolve(entry.get("set"), flags=flags)
        for method in entry["methods"]:
            out = sweep_dir(fig, entry, method)
            if out.exists() and not fig.args.report_only:
                shutil.rmtree(out)
            base = [isac, "sweep", "--quiet", "--threads", "1", "--runs", str(runs),
                    "--key", entry["key"], "--values", values_argument(fig.spec(entry)),
                    "--approaches", ",".join(approaches), "--method", method]
            if "eta" in entry:
                base += ["--eta", scenario.text("design.eta")]
            if entry.get("n_total"):
                base += ["--n-total", str(entry["n_total"])]
            if "seed" in entry:
                base += ["--seed", str(entry["seed"])]
            base += sets
            for p in range(n_points):
                v, a = values[p // len(approaches)], approaches[p % len(approaches)]
                # (one point: no shard, the sweep writes sweep.csv itself)
                shard = ["--shard", f"{p + 1}/{n_points}"] if n_points > 1 else []
                cmd = base + shard + ["--out", str(out)]
                label = f"fig{fig.number} {entry['name']} {method} {a} {entry['key']}={v}"
                key = label + (" smoke" if fig.args.smoke else "")
                point = fig.resolve(entry.get("set"), {entry["key"]: v}, flags)[0]
                cost = estimate_cost(key, a, method, point, runs)
                fig.tasks.append(Task(label, cmd, out / "logs" / f"point-{p}.log", cost, key))
            merges.append((entry, method, out, n_points))
    return merges


def plan_missions(fig: Figure) -> list[tuple]:
    isac = str(fig.args.isac)
    out_list = []
    for entry in fig.cfg.get("missions", []):
        flags = {"design.eta": entry["eta"]} if "eta" in entry else {}
        for method in entry["methods"]:
            for text in sweep_values(entry["values"]):
                scenario, sets = fig.resolve(entry.get("set"), {entry["key"]: text}, flags)
                v = scenario.text(entry["key"])  # the value as isac writes it
                out = fig.raw / f"mission-{entry['name']}-{method}-{v}"
                cmd = [isac, "mission", "--approach", entry.get("approach", "tradeoff"),
                       "--method", method, "--seed", str(entry.get("seed", 1))]
                if "eta" in entry:
                    cmd += ["--eta", scenario.text("design.eta")]
                if entry.get("n_total"):
                    cmd += ["--n-total", str(entry["n_total"])]
                cmd += sets + ["--out", str(out)]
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
            scenario, sets = fig.resolve(entry.get("set"),
                                         flags={"design.n_stage": entry["n"],
                                                "design.eta": entry["eta"]})
            cmd = [isac, "solve", "--n", scenario.text("design.n_stage"),
                   "--eta", scenario.text("design.eta"), "--method", method] + sets + [
                       "--out", str(out)]
            fig.tasks.append(Task(f"fig{fig.number} solve {entry['name']} {method}", cmd,
                                  out.with_suffix(".log"), 1.0, per_run=False))
            out_list.append((entry, method, out))
    return out_list
