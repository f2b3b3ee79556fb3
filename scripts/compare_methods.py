#!/usr/bin/env python3
"""Markdown tables from the runs of scripts/compare_methods.sh (standard library only).

    compare_methods.py RUNS_TSV [--update docs/METHODS.md]

RUNS_TSV lists one `isac solve` run per line (n, energy_j, eta, method, exit, wall_s, json,
log). Each result JSON (MODEL.md schema) gives stages[0].objective_history (its last entry is
the final objective), crb_history_m2, energy_j, iterations, solve_s, status, and metrics.crb_m2
(the CRB at the true target, null when singular) and metrics.rate_avg_bps. The Ipopt iteration
total comes from the log line "... N iterations (M Ipopt) ...".

Prints two tables: every run, and per (N, eta) the direct-vs-SCA ratios. With --update FILE,
replaces the text between "<!-- compare_methods:begin -->" and "<!-- compare_methods:end -->"
in FILE with the same tables.
"""
import csv
import json
import math
import re
import sys

BEGIN = "<!-- compare_methods:begin -->"
END = "<!-- compare_methods:end -->"


def fmt(x, spec):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "inf"
    return format(x, spec)


def load(row):
    r = {"n": int(row["n"]), "energy_j": float(row["energy_j"]), "eta": float(row["eta"]),
         "method": row["method"], "exit": int(row["exit"]), "wall_s": float(row["wall_s"])}
    try:
        with open(row["json"]) as f:
            d = json.load(f)
    except (OSError, ValueError):
        r["error"] = "no result"
        return r
    s = d["stages"][0]
    r["status"] = s["status"] + (" (fell back)" if s.get("fell_back") else "")
    r["objective"] = s["objective_history"][-1]
    r["objective_start"] = s["objective_history"][0]
    r["crb_design"] = s["crb_history_m2"][-1]
    r["crb_true"] = d["metrics"]["crb_m2"]
    r["rate"] = d["metrics"]["rate_avg_bps"]
    r["energy_used_j"] = s["energy_j"]
    r["iterations"] = s["iterations"]
    r["solve_s"] = s["solve_s"]
    r["ipopt"] = None
    with open(row["log"]) as f:
        m = re.search(r"(\d+) iterations \((\d+) Ipopt\)", f.read())
    if m:
        r["ipopt"] = int(m.group(2))
    return r


def separator(head):
    return "|" + "|".join(["---"] * (head.count("|") - 1)) + "|"


def runs_table(runs):
    head = ("| N | E (kJ) | eta | method | status | J | CRB design (m^2) | CRB true (m^2) | "
            "rate (Mbit/s) | energy (kJ) | SCA it. | Ipopt it. | solve (s) | wall (s) |")
    lines = [head, separator(head)]
    for r in runs:
        if "error" in r:
            lines.append(f"| {r['n']} | {r['energy_j'] / 1e3:g} | {r['eta']:g} | {r['method']} | "
                         f"{r['error']} (exit {r['exit']}) |" + " |" * 9)
            continue
        sca_it = str(r["iterations"]) if r["method"] == "sca" else "-"
        lines.append(
            f"| {r['n']} | {r['energy_j'] / 1e3:g} | {r['eta']:g} | {r['method']} | {r['status']} | "
            f"{fmt(r['objective'], '.6g')} | {fmt(r['crb_design'], '.4g')} | "
            f"{fmt(r['crb_true'], '.4g')} | {r['rate'] / 1e6:.4f} | "
            f"{r['energy_used_j'] / 1e3:.2f} | {sca_it} | {fmt(r['ipopt'], 'd')} | "
            f"{r['solve_s']:.2f} | {r['wall_s']:.2f} |")
    return "\n".join(lines)


def ratio_table(runs):
    by = {}
    for r in runs:
        if "error" not in r:
            by.setdefault((r["n"], r["eta"]), {})[r["method"]] = r
    head = ("| N | eta | J sca | J direct | (J direct - J sca) / abs(J sca) | "
            "time direct / sca | Ipopt it. direct / sca |")
    lines = [head, separator(head)]
    for (n, eta), m in sorted(by.items()):
        if "sca" not in m or "direct" not in m:
            continue
        s, d = m["sca"], m["direct"]
        rel = (d["objective"] - s["objective"]) / abs(s["objective"]) if s["objective"] else math.nan
        t = d["solve_s"] / s["solve_s"] if s["solve_s"] > 0 else math.nan
        it = d["ipopt"] / s["ipopt"] if d["ipopt"] and s["ipopt"] else math.nan
        lines.append(f"| {n} | {eta:g} | {s['objective']:.6g} | {d['objective']:.6g} | "
                     f"{rel:+.2e} | {t:.2f} | {it:.2f} |")
    return "\n".join(lines)


def main(argv):
    if len(argv) not in (2, 4) or (len(argv) == 4 and argv[2] != "--update"):
        print(__doc__, file=sys.stderr)
        return 2
    with open(argv[1]) as f:
        runs = [load(row) for row in csv.DictReader(f, delimiter="\t")]
    text = (runs_table(runs) + "\n\nDirect against SCA (negative: direct found the lower "
            "objective; ratios above 1: direct took longer):\n\n" + ratio_table(runs))
    print(text)
    if len(argv) == 4:
        path = argv[3]
        with open(path) as f:
            doc = f.read()
        if BEGIN not in doc or END not in doc:
            print(f"compare_methods.py: {path} has no {BEGIN} ... {END} section", file=sys.stderr)
            return 2
        head, rest = doc.split(BEGIN, 1)
        _, tail = rest.split(END, 1)
        with open(path, "w") as f:
            f.write(head + BEGIN + "\n" + text + "\n" + END + tail)
        print(f"\n(tables written to {path})", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
