#!/usr/bin/env python3
"""The golden battery: record today's outputs of `isac`, or check a build against them.

    tests/golden/golden.py --record --isac build/release/app/isac     # write tests/golden/expected/
    tests/golden/golden.py --check  --isac build/release/app/isac     # ctest golden_battery
    tests/golden/golden.py --self-test     # the comparison reports mutations of the records

The cases are defined once, in tests/golden/cases.toml: `[[case]]` (recorded and asserted) and
`[[refused]]` (what today's code refuses; recorded, reported, never asserted), and `[battery]
set`, settings every case runs with first. Each case runs `isac <subcommand> --set <battery
setting>... <args...>` with an output flag added (`--out DIR`, for `solve` `--out
DIR/result.json`; `--quiet` where the subcommand has it), with the repository root as the
working directory (so args name files as `scenarios/two-uav.toml`) and gnuplot hidden (PATH
empty: plots are no part of the battery, and skipping them halves its time).

What is stored per case (tests/golden/expected/<group>.json, group = the name up to the first
'/'): the exit code and the output files of the subcommand (OUTPUTS below) with every field
whose name is in TIME_FIELDS removed (wall times); JSON files as parsed, CSV files by column,
{"columns": [...], "values": {column: [cells]}}, cells as integers, reals or strings.
Non-finite reals (CSV `inf`, `nan`) are stored as {"$nonfinite": "inf"} (strict JSON has no
such numbers; isac's own JSON writes them as null, stored as null).
Reals are written in Python's shortest round-trip form, so the stored numbers are the output's
bit for bit.

The check compares every stored value with the new output (README.md "Tolerance"):
  - reals: |got - expected| <= RTOL max(|expected|, |got|) + ATOL scale, RTOL = 1e-9,
    ATOL = 1e-12, scale = the typical size of the same quantity in the case's file (the lower
    median of its nonzero magnitudes; a quantity is a JSON path with array indices replaced by
    *: all coordinates of `waypoints`, every stage's `objective_history`, one CSV column): a
    coordinate near 0 among coordinates of 1e3 m may move by 1e-9 m, while a lone scalar that
    is 0 must stay 0; integers (counts,
    seeds, exit codes) exactly, an integer against a real as reals; `--exact`: every real bit
    for bit;
  - strings, booleans and null exactly, array lengths exactly, every stored key must be present
    (keys the new output adds are listed, not failed: the switch may add fields);
  - every mismatch is reported with the case, the file, the JSON path, expected and got.
Exit status: 0 when every [[case]] agrees, 1 on a mismatch, 2 on bad usage or a broken case file.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import csv
import json
import math
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
RTOL = 1e-9
ATOL = 1e-12

# The files each subcommand's case stores, by name in its output folder.
OUTPUTS = {
    "mission": ["result.json"],
    "solve": ["result.json"],
    "montecarlo": ["summary.json", "runs.csv"],
    "sweep": ["sweep.csv"],
    "pareto": ["pareto.csv"],
}
# Subcommands that take --quiet.
QUIET = {"mission", "montecarlo", "sweep"}
# Fields (JSON keys, CSV columns) that are wall times: never stored, never compared.
TIME_FIELDS = {"solve_s", "solve_s_mean"}
# A case that runs longer than this is a failure (a hang must not eat the CI's time).
CASE_TIMEOUT_S = 300


class CaseFileError(Exception):
    pass


# ---- the cases ---------------------------------------------------------------------------------


def load_cases(path: Path) -> tuple[list[dict], list[dict]]:
    with open(path, "rb") as f:
        data = tomllib.load(f)
    unknown = set(data) - {"battery", "case", "refused"}
    if unknown:
        raise CaseFileError(f"{path}: unknown tables {sorted(unknown)} "
                            "(only [battery], [[case]] and [[refused]])")
    battery = data.get("battery", {})
    if set(battery) - {"set"}:
        raise CaseFileError(f"{path}: [battery]: unknown keys {sorted(set(battery) - {'set'})} "
                            "(only 'set')")
    pinned = battery.get("set", [])
    if not all(isinstance(a, str) and "=" in a for a in pinned):
        raise CaseFileError(f"{path}: [battery] set: a list of 'key=value' strings")
    cases, refused = data.get("case", []), data.get("refused", [])
    seen = set()
    for c in cases + refused:
        for key in ("name", "subcommand", "args"):
            if key not in c:
                raise CaseFileError(f"{path}: a case without '{key}': {c}")
        if set(c) - {"name", "subcommand", "args"}:
            unknown = sorted(set(c) - {"name", "subcommand", "args"})
            raise CaseFileError(f"{path}: case {c['name']}: unknown keys {unknown}")
        if c["name"] in seen:
            raise CaseFileError(f"{path}: case {c['name']} defined twice")
        seen.add(c["name"])
        if c["subcommand"] not in OUTPUTS:
            raise CaseFileError(f"{path}: case {c['name']}: subcommand '{c['subcommand']}' "
                                f"is not one of {sorted(OUTPUTS)}")
        if not all(isinstance(a, str) for a in c["args"]):
            raise CaseFileError(f"{path}: case {c['name']}: args must be strings")
        if "--out" in c["args"] or "--quiet" in c["args"]:
            raise CaseFileError(f"{path}: case {c['name']}: golden.py adds --out and --quiet "
                                "itself")
        if "/" not in c["name"]:
            raise CaseFileError(f"{path}: case {c['name']}: names are <group>/<rest>")
    for c in refused:
        if not c["name"].startswith("refused/"):
            raise CaseFileError(f"{path}: refused case {c['name']} must be in the group 'refused'")
    for c in cases:
        if c["name"].startswith("refused/"):
            raise CaseFileError(f"{path}: case {c['name']}: the group 'refused' is for [[refused]]")
    # The battery's settings come first, so that a case's own --set of the same key wins.
    for c in cases + refused:
        c["args"] = [a for kv in pinned for a in ("--set", kv)] + c["args"]
    return cases, refused


def group_of(name: str) -> str:
    return name.split("/", 1)[0]


def with_threads(args: list[str], threads: int | None) -> list[str]:
    """args with the value of --threads replaced (for the thread-count determinism check)."""
    if threads is None:
        return list(args)
    out = list(args)
    for i, a in enumerate(out[:-1]):
        if a == "--threads":
            out[i + 1] = str(threads)
    return out


# ---- running one case ----------------------------------------------------------------------------


def command_of(isac: str, case: dict, out_dir: Path, threads: int | None) -> list[str]:
    sub = case["subcommand"]
    cmd = [isac, sub] + with_threads(case["args"], threads)
    cmd += ["--out", str(out_dir / "result.json") if sub == "solve" else str(out_dir)]
    if sub in QUIET:
        cmd.append("--quiet")
    return cmd


def parse_cell(text: str):
    if re.fullmatch(r"-?[0-9]+", text):
        return int(text)
    try:
        return float(text)  # also inf, -inf, nan
    except ValueError:
        return text


def read_csv(path: Path) -> dict:
    """{"columns": [names in order], "values": {name: [the column's cells, row by row]}}:
    stored by column, so that a cell's JSON path names its column (/values/crb_m2[2]) and the
    scale of the tolerance is the column's (a seed column of 1e19 must not widen the others)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0] if rows else []
    keep = [i for i, c in enumerate(header) if c not in TIME_FIELDS]
    return {"columns": [header[i] for i in keep],
            "values": {header[i]: [parse_cell(r[i]) if i < len(r) else None for r in rows[1:]]
                       for i in keep}}


def without_times(x):
    if isinstance(x, dict):
        return {k: without_times(v) for k, v in x.items() if k not in TIME_FIELDS}
    if isinstance(x, list):
        return [without_times(v) for v in x]
    return x


def read_output(path: Path):
    if path.suffix == ".csv":
        return read_csv(path)
    with open(path) as f:
        return without_times(json.load(f))


def run_case(isac: str, case: dict, threads: int | None, env: dict) -> dict:
    """Runs the case; returns {"exit", "files", "stderr_first_line", "seconds", "missing"}."""
    with tempfile.TemporaryDirectory(prefix="isac-golden-") as tmp:
        out_dir = Path(tmp) / "out"
        start = time.monotonic()
        try:
            p = subprocess.run(command_of(isac, case, out_dir, threads), cwd=REPO, env=env,
                               stdin=subprocess.DEVNULL, capture_output=True, text=True,
                               timeout=CASE_TIMEOUT_S)
            code, stderr = p.returncode, p.stderr
        except subprocess.TimeoutExpired:
            code, stderr = "timeout", f"golden.py: timed out after {CASE_TIMEOUT_S} s"
        seconds = time.monotonic() - start
        files, missing = {}, []
        for name in OUTPUTS[case["subcommand"]]:
            path = out_dir / name
            if path.exists():
                files[name] = read_output(path)
            else:
                missing.append(name)
    # The first line that says something: not the warning of the plot golden.py suppresses.
    first = next((line for line in stderr.splitlines()
                  if line.strip() and "not drawn: cannot run 'gnuplot'" not in line), "")
    return {"exit": code, "files": files, "missing": missing, "stderr_first_line": first,
            "stderr": stderr, "seconds": seconds}


def run_all(isac: str, cases: list[dict], jobs: int, threads: int | None) -> dict[str, dict]:
    env = dict(os.environ)
    with tempfile.TemporaryDirectory(prefix="isac-golden-path-") as empty_path:
        env["PATH"] = empty_path  # no gnuplot: plots are skipped (a warning on stderr)
        with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
            futures = {c["name"]: pool.submit(run_case, isac, c, threads, env) for c in cases}
            return {name: f.result() for name, f in futures.items()}


# ---- stored form -------------------------------------------------------------------------------


def encode(x):
    if isinstance(x, float) and not math.isfinite(x):
        return {"$nonfinite": "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf")}
    if isinstance(x, dict):
        return {k: encode(v) for k, v in x.items()}
    if isinstance(x, list):
        return [encode(v) for v in x]
    return x


def decode_hook(d: dict):
    if set(d) == {"$nonfinite"}:
        return float(d["$nonfinite"])
    return d


def write_group(path: Path, entries: dict[str, dict]) -> None:
    """One case a line (readable diffs), compact, keys in case order."""
    lines = [json.dumps(name) + ":" + json.dumps(encode(entries[name]), separators=(",", ":"),
                                                allow_nan=False) for name in entries]
    text = "{\n" + ",\n".join(lines) + "\n}\n"
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(text)
    tmp.replace(path)


def read_group(path: Path) -> dict[str, dict]:
    if not path.exists():
        return {}
    with open(path) as f:
        return json.load(f, object_hook=decode_hook)


# ---- comparison ----------------------------------------------------------------------------------


def pattern_of(path: tuple) -> tuple:
    return tuple("*" if isinstance(p, int) else p for p in path)


def magnitudes_of(x, path=(), out=None) -> dict:
    """The nonzero finite magnitudes of each quantity (path pattern) in x."""
    if out is None:
        out = {}
    if isinstance(x, dict):
        for k, v in x.items():
            magnitudes_of(v, path + (k,), out)
    elif isinstance(x, list):
        for i, v in enumerate(x):
            magnitudes_of(v, path + (i,), out)
    elif isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and x != 0:
        out.setdefault(pattern_of(path), []).append(abs(float(x)))
    return out


def scales_of(x) -> dict:
    """The scale of each quantity (path pattern) in x: the lower median of its nonzero
    magnitudes, its typical size. Not the largest: a history that starts at a prior-bounded
    CRB~ of 2e6 m^2 and ends at 0.04 m^2 must not give its last entries a floor of 2e-6."""
    return {pat: statistics.median_low(m) for pat, m in magnitudes_of(x).items()}


def show_path(path: tuple) -> str:
    return "".join(f"[{p}]" if isinstance(p, int) else f"/{p}" for p in path) or "/"


def kind(x) -> str:
    if x is None:
        return "null"
    if isinstance(x, bool):
        return "bool"
    if isinstance(x, int):
        return "int"
    if isinstance(x, float):
        return "real"
    if isinstance(x, str):
        return "string"
    if isinstance(x, list):
        return "array"
    return "object"


def reals_agree(e: float, g: float, scale: float, exact: bool) -> bool:
    if math.isnan(e) or math.isnan(g):
        return math.isnan(e) and math.isnan(g)
    if math.isinf(e) or math.isinf(g):
        return e == g
    if exact:
        return e == g and math.copysign(1.0, e) == math.copysign(1.0, g)
    return abs(g - e) <= RTOL * max(abs(e), abs(g)) + ATOL * scale


def compare(e, g, path: tuple, scales: dict, exact: bool, out: list, extra: list) -> None:
    ke, kg = kind(e), kind(g)
    numeric = {"int", "real"}
    if ke in numeric and kg in numeric:
        if ke == "int" and kg == "int":
            if e != g:
                out.append((path, e, g))
        elif not reals_agree(float(e), float(g), scales.get(pattern_of(path), 0.0), exact):
            out.append((path, e, g))
        return
    if ke != kg:
        out.append((path, e, g))
        return
    if ke == "object":
        for k, v in e.items():
            if k not in g:
                out.append((path + (k,), v, "<missing>"))
            else:
                compare(v, g[k], path + (k,), scales, exact, out, extra)
        extra.extend(show_path(path + (k,)) for k in g if k not in e)
    elif ke == "array":
        if len(e) != len(g):
            out.append((path, f"<array of {len(e)}>", f"<array of {len(g)}>"))
            return
        for i, (a, b) in enumerate(zip(e, g)):
            compare(a, b, path + (i,), scales, exact, out, extra)
    elif e != g:
        out.append((path, e, g))


def short(x, width=60) -> str:
    text = x if isinstance(x, str) else json.dumps(encode(x), allow_nan=False)
    return text if len(text) <= width else text[: width - 3] + "..."


def relative_difference(e, g) -> float | None:
    """|g - e| / max(|e|, |g|) of two finite numbers, else None."""
    if isinstance(e, (int, float)) and isinstance(g, (int, float)) and not isinstance(e, bool) \
            and not isinstance(g, bool) and math.isfinite(e) and math.isfinite(g):
        return abs(g - e) / max(abs(e), abs(g)) if max(abs(e), abs(g)) > 0 else 0.0
    return None


def relative(e, g) -> str:
    d = relative_difference(e, g)
    return "" if d is None else f" (relative {d:.3g})"


# ---- self-test: the check can fail, and where its tolerance is wider than 1e-8 -------------------


def real_leaves(x, path=()):
    """(path, value) of every finite real (not an integer, not a bool) in x."""
    if isinstance(x, dict):
        for k, v in x.items():
            yield from real_leaves(v, path + (k,))
    elif isinstance(x, list):
        for i, v in enumerate(x):
            yield from real_leaves(v, path + (i,))
    elif isinstance(x, float) and math.isfinite(x):
        yield path, x


def leaves_of_kind(x, want, path=()):
    if isinstance(x, dict):
        for k, v in x.items():
            yield from leaves_of_kind(v, want, path + (k,))
    elif isinstance(x, list):
        if want is list:
            yield path, x
        for i, v in enumerate(x):
            yield from leaves_of_kind(v, want, path + (i,))
    elif want is not list and type(x) is want:
        yield path, x


def replaced(x, path: tuple, fn):
    """A copy of x with the value at path replaced by fn(value)."""
    if not path:
        return fn(x)
    head, rest = path[0], path[1:]
    if isinstance(x, dict):
        return {k: (replaced(v, rest, fn) if k == head else v) for k, v in x.items()}
    return [replaced(v, rest, fn) if i == head else v for i, v in enumerate(x)]


def self_test(args) -> int:
    """Mutates the records and checks that compare() reports exactly the mutation; lists the
    stored reals whose tolerance is wider than 1e-8 relative (scale of their quantity). No isac."""
    failures, mutations, blind, n_reals = [], 0, [], 0

    def expect(name, fname, what, exp, got, n_expected):
        nonlocal mutations
        mutations += 1
        found, extra = [], []
        compare(exp, got, (), scales_of(exp), False, found, extra)
        if len(found) != n_expected:
            failures.append(f"{name} {fname}: {what}: {len(found)} mismatch(es) reported, "
                            f"expected {n_expected}: {[show_path(f[0]) for f in found][:3]}")
        return extra

    groups = sorted(Path(args.expected).glob("*.json"))
    if not groups:
        print(f"golden.py: no records in {args.expected}", file=sys.stderr)
        return 2
    for group in groups:
        if group.stem == "refused":
            continue
        for name, entry in read_group(group).items():
            for fname, exp in entry["files"].items():
                scales = scales_of(exp)
                reals = list(real_leaves(exp))
                n_reals += len(reals)
                for path, v in reals:
                    scale = scales.get(pattern_of(path), 0.0)
                    if v != 0.0 and reals_agree(v, v * (1 + 1e-8), scale, False):
                        blind.append(f"{name} {fname}{show_path(path)} = {v!r} (scale of "
                                     f"{fname}{show_path(pattern_of(path))}: {scale:.6g})")
                # A real at the start, the middle and the end: 1e-8 relative must be reported
                # (where the scale allows: the blind list), 1e-10 must not.
                for path, v in ({0: reals[0], 1: reals[len(reals) // 2], 2: reals[-1]}.values()
                                if reals else []):
                    scale = scales.get(pattern_of(path), 0.0)
                    bumped = v * (1 + 1e-8) if v != 0.0 else 1e-8 * max(scale, 1.0)
                    if v == 0.0 or not reals_agree(v, bumped, scale, False):
                        expect(name, fname, f"{show_path(path)} * (1 + 1e-8)", exp,
                               replaced(exp, path, lambda _: bumped), 1)
                    expect(name, fname, f"{show_path(path)} * (1 + 1e-10)", exp,
                           replaced(exp, path, lambda x: x * (1 + 1e-10)), 0)
                for path, v in list(leaves_of_kind(exp, str))[:1]:
                    expect(name, fname, f"{show_path(path)} + 'x'", exp,
                           replaced(exp, path, lambda x: x + "x"), 1)
                for path, v in list(leaves_of_kind(exp, int))[:1]:
                    expect(name, fname, f"{show_path(path)} + 1", exp,
                           replaced(exp, path, lambda x: x + 1), 1)
                for path, v in list(leaves_of_kind(exp, bool))[:1]:
                    expect(name, fname, f"{show_path(path)} negated", exp,
                           replaced(exp, path, lambda x: not x), 1)
                for path, v in [lv for lv in leaves_of_kind(exp, list) if lv[1]][:1]:
                    expect(name, fname, f"{show_path(path)} one shorter", exp,
                           replaced(exp, path, lambda x: x[:-1]), 1)
                if isinstance(exp, dict) and exp:
                    key = next(iter(exp))
                    expect(name, fname, f"/{key} removed", exp,
                           {k: v for k, v in exp.items() if k != key}, 1)
                    extra = expect(name, fname, "a key added", exp, dict(exp, golden_extra=1), 0)
                    if extra != ["/golden_extra"]:
                        failures.append(f"{name} {fname}: an added key listed as {extra}")
    # Non-finite reals: stored tagged, read back as floats, compared by kind.
    for v in (math.inf, -math.inf, math.nan):
        back = json.loads(json.dumps(encode([v])), object_hook=decode_hook)[0]
        if not reals_agree(v, back, 0.0, True):
            failures.append(f"non-finite {v!r} stored and read back as {back!r}")
    for e, g, same in ((math.inf, 1e308, False), (math.nan, 0.0, False), (math.nan, math.nan, True),
                       (0.0, -0.0, True), (1.0, 1.0 + 2e-9, False), (1.0, 1.0 + 5e-10, True)):
        if reals_agree(e, g, 1.0, False) != same:
            failures.append(f"reals_agree({e!r}, {g!r}) is {not same}")
    print(f"self-test: {mutations} mutations of the records, {len(failures)} not reported as "
          f"they should be; {n_reals} stored reals, {len(blind)} of them compared more loosely "
          "than 1e-8 relative (their quantity's typical size is > 1e4 times theirs)"
          + (":" if blind else ""))
    for line in blind[: args.max_report]:
        print(f"  {line}")
    for line in failures[: args.max_report]:
        print(f"FAILED {line}")
    return 1 if failures else 0


# ---- modes ---------------------------------------------------------------------------------------


def stored_entry(r: dict) -> dict:
    return {"exit": r["exit"], "files": r["files"]}


def record(args, cases, refused) -> int:
    results = run_all(args.isac, cases + refused, args.jobs, args.threads_override)
    bad = []
    for c in cases:
        r = results[c["name"]]
        if r["exit"] not in (0, 3) or r["missing"]:
            bad.append(f"{c['name']}: exit {r['exit']}, missing {r['missing']}: "
                       f"{r['stderr_first_line']}")
    for c in refused:
        r = results[c["name"]]
        if r["exit"] in (0, 3):
            bad.append(f"{c['name']}: listed as refused but exit {r['exit']}: move it to [[case]]")
    if bad:
        print("golden.py: not recorded:\n  " + "\n  ".join(bad), file=sys.stderr)
        return 1
    groups: dict[str, dict] = {}
    for c in cases:
        groups.setdefault(group_of(c["name"]), {})[c["name"]] = stored_entry(results[c["name"]])
    groups["refused"] = {c["name"]: {"exit": results[c["name"]]["exit"],
                                     "message": results[c["name"]]["stderr_first_line"]}
                         for c in refused}
    out = Path(args.expected)
    out.mkdir(parents=True, exist_ok=True)
    if not (args.only or args.skip):  # a full record replaces the folder's (a group may be gone)
        for stale in out.glob("*.json"):
            if stale.stem not in groups:
                stale.unlink()
    for g, entries in groups.items():
        path = out / f"{g}.json"
        if args.only or args.skip:  # keep the cases not rerun, in the order of cases.toml
            merged = read_group(path)
            merged.update(entries)
            dropped = [n for n in merged if n not in args.all_names]
            if dropped:
                print(f"dropped the records of cases no longer in {args.cases}: "
                      + ", ".join(dropped))
            entries = {n: merged[n] for n in args.all_names if n in merged}
        write_group(path, entries)
    total = sum(r["seconds"] for r in results.values())
    slowest = sorted(results.items(), key=lambda kv: -kv[1]["seconds"])[:5]
    print(f"recorded {len(cases)} cases and {len(refused)} refusals into {out}/ "
          f"({total:.1f} s of case time)")
    for name, r in slowest:
        print(f"  {r['seconds']:6.2f} s  {name}")
    return 0


def check(args, cases, refused) -> int:
    expected: dict[str, dict] = {}
    for g in sorted({group_of(c["name"]) for c in cases} | {"refused"}):
        expected.update(read_group(Path(args.expected) / f"{g}.json"))
    unrecorded = [c["name"] for c in cases + refused if c["name"] not in expected]
    if unrecorded:
        print("golden.py: cases without a record (run --record): " + ", ".join(unrecorded),
              file=sys.stderr)
        return 1
    results = run_all(args.isac, cases + refused, args.jobs, args.threads_override)
    failed, n_mismatches, extras = [], 0, set()
    for c in cases:
        name, r, e = c["name"], results[c["name"]], expected[c["name"]]
        mismatches, largest = [], None
        if r["exit"] != e["exit"]:
            mismatches.append(f"exit code: expected {e['exit']}, got {r['exit']} "
                              f"({r['stderr_first_line']})")
        for fname, exp in e["files"].items():
            if fname not in r["files"]:
                mismatches.append(f"{fname}: not written")
                continue
            found, extra = [], []
            compare(exp, r["files"][fname], (), scales_of(exp), args.exact, found, extra)
            extras.update(f"{fname}{p}" for p in extra)
            for path, a, b in found:
                mismatches.append(f"{fname}{show_path(path)}: expected {short(a)}, "
                                  f"got {short(b)}{relative(a, b)}")
                d = relative_difference(a, b)
                if d is not None and (largest is None or d > largest[0]):
                    largest = (d, f"{fname}{show_path(path)}")
        if mismatches:
            failed.append(name)
            n_mismatches += len(mismatches)
            worst = (f"; largest relative difference {largest[0]:.3g} at {largest[1]}"
                     if largest else "")
            print(f"MISMATCH {name}: {len(mismatches)} difference(s){worst}")
            for m in mismatches[: args.max_report]:
                print(f"  {name}: {m}")
            if len(mismatches) > args.max_report:
                print(f"  {name}: ... {len(mismatches) - args.max_report} more (--max-report)")
    if extras:
        print(f"note: the output has {len(extras)} field(s) the record lacks (not failed), e.g. "
              + ", ".join(sorted(extras)[:5]))
    # Refused today: reported, never failed (they are expected to change with the switch).
    changed = []
    for c in refused:
        r, e = results[c["name"]], expected[c["name"]]
        if r["exit"] != e["exit"] or r["stderr_first_line"] != e["message"]:
            changed.append(f"{c['name']}: recorded exit {e['exit']} '{e['message']}', now exit "
                           f"{r['exit']} '{r['stderr_first_line']}'")
    print(f"refused today: {len(refused) - len(changed)} of {len(refused)} still refused as "
          "recorded (not asserted)")
    for line in changed:
        print(f"  changed (not failed; move it to [[case]] once it runs): {line}")
    total = sum(r["seconds"] for r in results.values())
    tolerance = "bit for bit" if args.exact else f"tolerance {RTOL:g} relative"
    if failed:
        print(f"golden battery: {len(failed)} of {len(cases)} cases differ ({n_mismatches} "
              f"differences, {tolerance})")
        return 1
    print(f"golden battery: all {len(cases)} cases agree ({tolerance}; {total:.1f} s of case time)")
    return 0


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    mode = p.add_mutually_exclusive_group(required=True)
    mode.add_argument("--record", action="store_true", help="run every case and write the records")
    mode.add_argument("--check", action="store_true",
                      help="run every case and compare with the records")
    mode.add_argument("--self-test", action="store_true",
                      help="mutate the records and check that the comparison reports each mutation "
                           "(no isac needed); list the reals compared more loosely than 1e-8")
    p.add_argument("--isac", help="path of the isac program (--record, --check)")
    p.add_argument("--cases", default=str(HERE / "cases.toml"),
                   help="case file (default: %(default)s)")
    p.add_argument("--expected", default=str(HERE / "expected"),
                   help="record folder (default: %(default)s)")
    p.add_argument("--jobs", type=int, default=2, help="cases run at once (default: %(default)s)")
    p.add_argument("--only", help="run only the cases whose name matches this regular expression")
    p.add_argument("--skip", help="leave out the cases whose name matches this regular expression "
                                  "(tests/CMakeLists.txt: 'nlopt' in a build without NLopt)")
    p.add_argument("--exact", action="store_true", help="check: reals bit for bit (no tolerance)")
    p.add_argument("--threads-override", type=int, metavar="N",
                   help="replace the --threads value of every case that gives one "
                        "(determinism check)")
    p.add_argument("--max-report", type=int, default=20,
                   help="mismatches printed per case (default: %(default)s)")
    args = p.parse_args()
    if args.jobs < 1:
        p.error("--jobs must be >= 1")
    if args.self_test:
        return self_test(args)
    if not args.isac:
        p.error("--record and --check need --isac")
    isac = Path(args.isac)
    if not (isac.is_file() and os.access(isac, os.X_OK)):
        p.error(f"--isac {args.isac}: not an executable file")
    args.isac = str(isac.resolve())
    try:
        cases, refused = load_cases(Path(args.cases))
    except (CaseFileError, tomllib.TOMLDecodeError, OSError) as e:
        print(f"golden.py: {e}", file=sys.stderr)
        return 2
    args.all_names = [c["name"] for c in cases + refused]
    if args.only:
        rx = re.compile(args.only)
        cases = [c for c in cases if rx.search(c["name"])]
        refused = [c for c in refused if rx.search(c["name"])]
    if args.skip:
        rx = re.compile(args.skip)
        cases = [c for c in cases if not rx.search(c["name"])]
        refused = [c for c in refused if not rx.search(c["name"])]
    start = time.monotonic()
    rc = record(args, cases, refused) if args.record else check(args, cases, refused)
    print(f"wall time {time.monotonic() - start:.1f} s with {args.jobs} job(s)")
    return rc


if __name__ == "__main__":
    sys.exit(main())
