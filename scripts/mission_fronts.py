#!/usr/bin/env python3
"""Mission fronts with the horizon (issue 21 items 3 and 4): `isac pareto --scope mission` with
design.horizon = "mission" beside the greedy design (horizon "stage"), per energy and energy
model, each point a Monte Carlo of --runs missions; then, from pareto.csv and pareto_runs.csv:

- the front: the non-dominated points of the rate-floor and crb-cap fronts (their shared ends
  included, once); a traced point that another front point matches or betters on both mean
  rate and mean CRB (and betters on one) is listed as dominated, not as part of the front;
- gaps: neighbours on the front farther apart than twice the spacing of K evenly spaced points,
  2 / (K - 1), in the plane of the knee (pareto.hpp): x = the rate and y = ln CRB, both scaled
  to run from 0 at the sensing end to 1 at the comm end (a flat stretch, much CRB for little
  rate, is a gap only when it is long);
- branches, per point: its runs (seeds) sorted by ln CRB at the true target; a step between
  neighbours wider than ln GAP_FACTOR splits them into a low-CRB and a high-CRB branch, and the
  point says how many runs took which;
- jumps of the weighted designs: per scaling and horizon, neighbouring etas whose mean CRBs
  differ by more than GAP_FACTOR (the hole the greedy front showed: every scaling jumped from
  one branch to the other within one small eta step);
- dominance: a design beats a front point when its 95% intervals of the mean rate and of the
  mean CRB both lie on the better side of the front point's (more rate, less CRB), apart by
  more than REL_TOL = 1e-4 relative (designs of one problem agree to about that).
  Checked for every weighted design of every scaling (both horizons) and every greedy
  constrained design against the horizon front.

    python3 scripts/mission_fronts.py [--runs R] [--method M] [--energies kJ,...]
                                      [--models v3,v2,authors] [--scenario FILE] [--end-slack S]
                                      [--set KEY=VALUE ...]
                                      [--guesses K [--draw guess|target] [--radius M]]
                                      [--examine-gaps] [--check-greedy] [--jobs J]
                                      [--threads T] [--out DIR]
                                      [--isac PATH] [--reuse | --report-only] [--strict]
                                      [--docs]

With --guesses K every pareto call is made K times, from K first guesses of the target drawn
uniformly within --radius m (300) of the scenario's own (the paper's (1200, 700) m by default;
a scenario's first [[target]] guess, its prior moving with it: guess_of), the draws of
design_spread.py (study_tools.guesses), guess i with base seed --seed + 1000 (i + 1);
a point is then the same design rule (the i-th row of pareto.csv: an end, the i-th floor or cap
between the ends, a weighted design) over all K guesses, its runs pooled, and its intervals are
cluster-bootstrap intervals that resample guesses: they cover the design's spread over guesses
(issue 21 item 6) as well as the measurement noise. "Beats" is then paired: the per-draw
differences of a design and a front point (draw i of both) must favour the design on both mean
rate and mean CRB, each with a one-sided sign-flip p below PAIRED_P (paired_test; per pair, not
corrected for the number of pairs: exploratory; its null is a per-draw difference symmetric
about zero), so it means better over the draws, not luckier at one of them; pairs better on both means but not significantly are listed. The pooled files are written to the horizon's folder, each
guess's to its guess<i> sub-folder.

Models: v3 is MODEL.md's P(V) (eq. 29); v2 sets uav.power.parasite_exponent = 2 (design and
charge); authors designs with V^3 and charges with V^2 (uav.energy_charging = v2). Seeds: one
base seed (--seed) for every pareto call, so the points of both horizons and of every model
share the noise of the same point index (`isac pareto` seeds point i with task_seed(seed, i)).
Writes DIR/fronts.md, with --docs also docs/results/mission_fronts.md (with --guesses:
mission_fronts_over_guesses.md, with --draw target: mission_fronts_stated_prior.md, with
--examine-gaps: mission_front_gaps.md; appended to RESULTS.md by scripts/reproduce.py), and exits 0,
or 1 when an isac command failed (an exit code other than 0 or 3) or, with --strict, when a
design beats a front point.
"""
from __future__ import annotations

import argparse
import bisect
import csv
import hashlib
import json
import math
import random
import sys
import time
import tomllib
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

from study_tools import (DEFAULT_GUESS, add_study_options, energies_j, guesses, montecarlo,
                         prior_draws, run_isac, write_atomically, write_docs_results)

GAP_FACTOR = 3.0
TRADE_SPAN = 0.01  # a front with less relative span in rate or in CRB has no gaps (gaps_of)
MODELS = {
    "v3": [],
    "v2": ["uav.power.parasite_exponent=2"],
    "authors": ["uav.energy_charging=v2"],
}
MODEL_LABEL = {"v3": "V^3 (eq. 29)", "v2": "V^2 in design and charge",
               "authors": "V^3 design, V^2 charge (the authors' accounting)"}
HORIZONS = ["mission", "stage"]
ETAS = "0,0.25,0.5,0.75,1"


def num(text: str) -> float:
    return float(text) if text not in ("", None) else math.nan


def read_points(folder: Path) -> list[dict]:
    with open(folder / "pareto.csv") as f:
        rows = list(csv.DictReader(f))
    for i, r in enumerate(rows, start=1):
        r["point"] = i
        for k in ("rate_avg_bps", "crb_m2", "mse_m2", "rate_ci_low_bps", "rate_ci_high_bps",
                  "crb_ci_low_m2", "crb_ci_high_m2", "rate_floor_bps", "crb_cap_m2"):
            r[k] = num(r[k])
        for k in ("runs", "solver_failures", "infeasible_runs", "clipped_runs",
                  "gross_error_runs"):
            r[k] = int(r[k])
        # A point of one run has no interval: its mean stands for both ends.
        for lo, hi, v in (("rate_ci_low_bps", "rate_ci_high_bps", "rate_avg_bps"),
                          ("crb_ci_low_m2", "crb_ci_high_m2", "crb_m2")):
            if math.isnan(r[lo]):
                r[lo] = r[hi] = r[v]
    # The fronts' shared ends (the sensing end, eta 1; the comm end, eta 0) are one Monte Carlo each,
    # listed once per front: kept once, so that nothing below counts them twice.
    ends: set[str] = set()
    distinct = []
    for r in rows:
        if r["kind"] == "front" and r["eta"] in ("0", "1"):
            if r["eta"] in ends:
                continue
            ends.add(r["eta"])
        distinct.append(r)
    return distinct


def read_runs(folder: Path) -> dict[int, list[dict]]:
    out: dict[int, list[dict]] = {}
    with open(folder / "pareto_runs.csv") as f:
        for r in csv.DictReader(f):
            out.setdefault(int(r["point"]), []).append(
                {"crb_m2": float(r["crb_m2"]), "rate_avg_bps": float(r["rate_avg_bps"]),
                 "solve_s": float(r["solve_s"]), "error_sq_m2": float(r["error_sq_m2"]),
                 "infeasible": int(r["infeasible"])})
    return out


# Designs agree to about this relative size when they solve the same problem differently (one
# objective in another scaling: 35 kJ comm-only, 10080219.64 against 10080219.66 bit/s, 2e-9):
# a design beats another only by more than this on both numbers, whatever the intervals: well
# above that agreement and the designs' feasibility tolerance (kFeasibilityTolerance, 1e-6),
# well below the differences the study reports (0.4% and more).
REL_TOL = 1e-4


def beats(a: dict, b: dict) -> bool:
    """a beats b beyond both intervals: more rate and less CRB, the intervals apart by more than
    REL_TOL relative."""
    return (a["rate_ci_low_bps"] > b["rate_ci_high_bps"] * (1 + REL_TOL) and
            a["crb_ci_high_m2"] < b["crb_ci_low_m2"] * (1 - REL_TOL))


# The paired test over draws (--guesses): one-sided sign-flip p-values, exact (all 2^k sign
# patterns, counted by meeting in the middle) up to EXACT_FLIPS draws, else FLIPS random
# patterns (random.Random(1), the identity among them).
PAIRED_P = 0.025
EXACT_FLIPS = 24
FLIPS = 4096
MIN_DRAWS = 6  # 2^6 = 64 patterns: the least p, 1/64, is below PAIRED_P; 5 draws could not


def least_p(k: int) -> float:
    """The least p-value sign_flip_p can return with k draws."""
    return 2.0 ** -k if k <= EXACT_FLIPS else 1.0 / FLIPS


def sign_flip_p(d: list[float]) -> float:
    """The one-sided p-value of mean(d) > 0 against the null that each per-draw difference is
    symmetric about 0 (as likely d_i as -d_i; not merely of mean 0: a skewed difference of mean
    0 can look significant): the share of sign patterns, the observed one included, whose sum is
    at least the observed sum (ties count, within 1e-12 of sum |d_i|)."""
    k = len(d)
    observed = sum(d)
    floor = observed - 1e-12 * sum(abs(v) for v in d)
    if k <= EXACT_FLIPS:
        # Every pattern is a sum of one signed half-sum of each half: count the pairs whose
        # total reaches `floor` by sorting one side and bisecting with the other.
        def half_sums(part: list[float]) -> list[float]:
            sums = [0.0]
            for v in part:
                sums = [t + v for t in sums] + [t - v for t in sums]
            return sums

        left, right = half_sums(d[:k // 2]), sorted(half_sums(d[k // 2:]))
        reach = sum(len(right) - bisect.bisect_left(right, floor - t) for t in left)
        return reach / (len(left) * len(right))
    rnd = random.Random(1)
    patterns = [0] + [rnd.getrandbits(k) for _ in range(FLIPS - 1)]
    reach = sum(sum(-v if bits >> i & 1 else v for i, v in enumerate(d)) >= floor
                for bits in patterns)
    return reach / len(patterns)


def paired_test(challenger: list[dict],
                point: list[dict]) -> tuple[float, float, float, float] | None:
    """With --guesses: the challenger's rows and the front point's, one per draw (draw i of
    both). The sign-flip p-values (sign_flip_p) of more rate and of less CRB, then the mean
    per-draw differences themselves relative to the point's means; None when a run has no CRB
    to judge. Paired: the draw (its guess or target, and the branch it selects) is shared, so
    what separates the two is what the test sees. The differences are absolute (bit/s, m^2),
    as the front's means are: draws on a high-CRB branch weigh more in the CRB's."""
    k = len(point)
    rate = [c["rate_avg_bps"] - f["rate_avg_bps"] for c, f in zip(challenger, point)]
    crb = [f["crb_m2"] - c["crb_m2"] for c, f in zip(challenger, point)]
    if not all(math.isfinite(v) for v in rate + crb):
        return None
    return (sign_flip_p(rate), sign_flip_p(crb),
            sum(rate) / k / (sum(f["rate_avg_bps"] for f in point) / k),
            sum(crb) / k / (sum(f["crb_m2"] for f in point) / k))


def dominated_by_mean(a: dict, b: dict) -> bool:
    """b is at least as good as a on both means and better on one."""
    return (b["rate_avg_bps"] >= a["rate_avg_bps"] and b["crb_m2"] <= a["crb_m2"] and
            (b["rate_avg_bps"] > a["rate_avg_bps"] or b["crb_m2"] < a["crb_m2"]))


def front_of(points: list[dict]) -> tuple[list[dict], list[dict]]:
    """The traced front points (kind front; the shared ends once), split into the
    non-dominated ones in increasing rate and the dominated ones."""
    traced = [p for p in points if p["kind"] == "front"]  # read_points keeps each end once
    front = [p for p in traced if not any(dominated_by_mean(p, q) for q in traced if q is not p)]
    dominated = [p for p in traced if p not in front]
    return sorted(front, key=lambda p: p["rate_avg_bps"]), dominated


def label(p: dict) -> str:
    if p["kind"] != "front":
        return f"{p['kind'].split(':')[1]} eta {p['eta']}"
    # The ends: the weighted designs at eta 1 and 0 (isac pareto's default) or, with
    # --end-slack S > 0, their lexicographic completions.
    if p["eta"] == "1":
        return "sensing end"
    if p["eta"] == "0":
        return "comm end"
    if p["bound"] == "rate-floor":
        return f"floor {p['rate_floor_bps'] / 1e6:.3f} Mbit/s"
    return f"cap {p['crb_cap_m2']:.3g} m^2"


def judged(rs: list[dict]) -> list[dict]:
    """The runs whose CRB has a logarithm (finite and > 0), in increasing CRB."""
    return sorted((r for r in rs if 0 < r["crb_m2"] < math.inf), key=lambda r: r["crb_m2"])


def point_split(rs: list[dict]) -> tuple[int, int] | None:
    """(runs on the low-CRB branch, runs judged) when the point's runs split (a step in ln CRB
    wider than ln GAP_FACTOR), else None."""
    logs = [math.log(r["crb_m2"]) for r in judged(rs)]
    if len(logs) < 2:
        return None
    step, at = max((logs[i + 1] - logs[i], i) for i in range(len(logs) - 1))
    return (at + 1, len(logs)) if step > math.log(GAP_FACTOR) else None


def split_text(rs: list[dict]) -> str:
    sp = point_split(rs)
    return "-" if sp is None else f"{sp[0]} / {sp[1] - sp[0]}"


def branch_detail(rs: list[dict]) -> str:
    """The two branches of a split point: runs, mean CRB and rate, missed bounds of each."""
    sp = point_split(rs)
    if sp is None:
        return f"its runs agree ({sum(r['infeasible'] for r in rs)} of {len(rs)} missed the bound)"
    ordered = judged(rs)  # the runs point_split counted, in its order
    parts = []
    for name, group in (("low", ordered[:sp[0]]), ("high", ordered[sp[0]:])):
        n = len(group)
        parts.append(f"{name}-CRB branch {n} run{'s' if n > 1 else ''} at "
                     f"{sum(r['crb_m2'] for r in group) / n:.4g} m^2, "
                     f"{sum(r['rate_avg_bps'] for r in group) / n / 1e6:.4g} Mbit/s "
                     f"({sum(r['infeasible'] for r in group)} missed the bound)")
    return "; ".join(parts)


def jumps(points: list[dict]) -> list[str]:
    """Neighbouring etas of one scaling whose mean CRBs differ by more than GAP_FACTOR."""
    out = []
    for scaling in sorted({p["kind"] for p in points if p["kind"] != "front"}):
        series = sorted((p for p in points if p["kind"] == scaling), key=lambda p: float(p["eta"]))
        for a, b in zip(series, series[1:]):
            if not (0 < min(a["crb_m2"], b["crb_m2"]) and max(a["crb_m2"], b["crb_m2"]) < math.inf):
                continue
            r = max(a["crb_m2"], b["crb_m2"]) / min(a["crb_m2"], b["crb_m2"])
            if r > GAP_FACTOR:
                out.append(f"{scaling.split(':')[1]} eta {a['eta']} -> {b['eta']}: x{r:.3g}")
    return out


def fmt_ci(v: float, lo: float, hi: float, scale: float = 1.0, digits: int = 4) -> str:
    if lo == hi:
        return f"{v * scale:.{digits}g}"
    return f"{v * scale:.{digits}g} [{lo * scale:.{digits}g}, {hi * scale:.{digits}g}]"


def pool(d: Path, folders: list[Path], resamples: int = 2000) -> None:
    """d/pareto.csv and d/pareto_runs.csv: each row of the guesses' pareto.csv (the same design
    rule in every guess) over all their runs: means over the pooled runs, 95% percentile
    intervals of a cluster bootstrap that resamples guesses (random.Random(1), `resamples`
    draws), counts summed, a floor's or cap's value the guesses' mean (for its label)."""
    tables, runs = [], []
    for f in folders:
        if not (f / "pareto.csv").exists():  # exit 3 also stands for an error inside a run
            raise RuntimeError(f"{f}: no pareto.csv: its isac pareto call ended without results "
                               f"(exit 3; rerun it alone to see its error)")
        with open(f / "pareto.csv") as fh:
            tables.append(list(csv.DictReader(fh)))
        with open(f / "pareto_runs.csv") as fh:
            runs.append(list(csv.DictReader(fh)))
    n_rows = len(tables[0])
    if any(len(t) != n_rows or [r["kind"] for r in t] != [r["kind"] for r in tables[0]]
           for t in tables):
        raise RuntimeError(f"{d}: the guesses' pareto.csv do not list the same points")
    rnd = random.Random(1)
    pooled_rows, pooled_runs = [], []
    for i in range(n_rows):
        point = str(i + 1)
        per_guess = [[r for r in rs if r["point"] == point] for rs in runs]
        for f, t, rs in zip(folders, tables, per_guess):
            if len(rs) != int(t[i]["runs"]) or not rs:
                raise RuntimeError(f"{f}: point {point} lists {len(rs)} runs in pareto_runs.csv "
                                   f"and {t[i]['runs']} in pareto.csv")
        everything = [r for rs in per_guess for r in rs]
        row = dict(tables[0][i])

        def mean_of(key: str, clusters: list[list[dict]]) -> float:
            vals = [float(r[key]) for rs in clusters for r in rs]
            return sum(vals) / len(vals) if vals else math.nan

        for key, lo, hi in (("rate_avg_bps", "rate_ci_low_bps", "rate_ci_high_bps"),
                            ("crb_m2", "crb_ci_low_m2", "crb_ci_high_m2")):
            boot = sorted(mean_of(key, [per_guess[rnd.randrange(len(per_guess))]
                                        for _ in per_guess]) for _ in range(resamples))
            row[key] = repr(mean_of(key, per_guess))
            row[lo] = repr(boot[int(0.025 * (resamples - 1))])
            row[hi] = repr(boot[int(0.975 * (resamples - 1))])
        row["crb_true_m2"] = row["crb_m2"]
        row["mse_m2"] = repr(mean_of("error_sq_m2", per_guess))
        row["mse_ci_low_m2"] = row["mse_ci_high_m2"] = ""
        row["runs"] = str(len(everything))
        for key in ("solver_failures", "infeasible_runs", "clipped_runs", "gross_error_runs"):
            row[key] = str(sum(int(t[i][key]) for t in tables))
        for key in ("rate_floor_bps", "crb_cap_m2"):
            vals = [float(t[i][key]) for t in tables if t[i][key] != ""]
            row[key] = repr(sum(vals) / len(vals)) if vals else ""
        row["energy_j"] = repr(mean_of("energy_j", per_guess))
        row["success"] = str(int(all(t[i]["success"] == "1" for t in tables)))
        row["infeasible"] = str(int(any(t[i]["infeasible"] == "1" for t in tables)))
        row["knee"] = "0"  # the knee is of one guess's front; a pooled front has none marked
        pooled_rows.append(row)
        pooled_runs += everything
    d.mkdir(parents=True, exist_ok=True)
    for name, rows in (("pareto.csv", pooled_rows), ("pareto_runs.csv", pooled_runs)):
        tmp = d / (name + ".tmp")
        with open(tmp, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)
        tmp.replace(d / name)


def set_value(a, key: str):
    """The value the study's --set gives `key` (the last one wins), parsed as TOML, or None."""
    value = None
    for k in a.set:
        name, _, text = k.partition("=")
        if name.strip() == key:
            value = tomllib.loads(f"v = {text}")["v"]
    return value


def scenario_table(a) -> dict:
    """The --scenario file's TOML ({} for the embedded default scenario)."""
    return tomllib.loads(Path(a.scenario).read_text()) if a.scenario else {}


def guess_of(a) -> tuple[str, tuple[float, float]]:
    """The scenario's first guess of the target, as (the key that sets it, its value in m), a
    --set of that key included: its first [[target]]'s guess when it lists targets (a prior is
    stated about it, and moves with it), else scene.target_guess (the embedded default's when
    the file leaves it out)."""
    table = scenario_table(a)
    if table.get("target"):
        key, value = "target[0].guess", table["target"][0]["guess"]
    else:
        key, value = "scene.target_guess", table.get("scene", {}).get("target_guess", DEFAULT_GUESS)
    given = set_value(a, key)
    return key, tuple(given if given is not None else value)


def draws_of(a) -> tuple[str, list[tuple[float, float]]]:
    """With --guesses K: the key each pareto call sets and its K values. --draw guess: first
    guesses uniformly within --radius of the scenario's (the target stays where it is). --draw
    target: true targets from the scenario's stated prior about its guess (the guess stays),
    truncated to the area (a draw outside is drawn again): then an expectation over the draws
    is, up to that truncation, the one the robust design (design.robust) is made for, and
    "better in expectation" cannot come from where the one true target lies relative to the
    guess."""
    key, about = guess_of(a)
    if a.draw == "guess":
        return key, guesses(a.guesses, a.radius, about)
    std = scenario_table(a).get("target", [{}])[0].get("prior_position_std_m", 0.0)
    given = set_value(a, "target[0].prior_position_std_m")
    std = given if given is not None else std
    if not std > 0:
        sys.exit(f"--draw target: the scenario ({a.scenario or 'the embedded default'}) states no "
                 "prior; it needs a [[target]] with prior_position_std_m > 0 (e.g. "
                 "scenarios/uncertain-guess.toml)")
    return "target[0].position", prior_draws(a.guesses, about, std)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=4)
    ap.add_argument("--method", default="direct")
    ap.add_argument("--energies", default="10,20,30,35")
    ap.add_argument("--models", default="v3")
    ap.add_argument("--points", type=int, default=9)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--end-slack", type=float, help="isac pareto --end-slack (default: isac's, "
                    "0, the weighted ends at eta 1 and 0; S > 0: the lexicographic ends)")
    ap.add_argument("--guesses", type=int, default=0,
                    help="pool every point over this many first guesses about the paper's "
                    "(0: the scenario's own guess alone)")
    ap.add_argument("--jobs", type=int, default=1,
                    help="pareto calls run side by side (each with --threads workers)")
    ap.add_argument("--draw", choices=["guess", "target"], default="guess",
                    help="--guesses: what is drawn, the first guess (within --radius) or the true "
                    "target (from the scenario's stated prior)")
    ap.add_argument("--radius", type=float, default=300.0,
                    help="--guesses: the disc about the paper's guess they are drawn in, m")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a scenario key for every isac call (isac keys), before the study's own "
                    "(energy, horizon, model); repeatable")
    ap.add_argument("--scenario", help="a scenario file for every pareto call (default: the "
                    "embedded default scenario)")
    add_study_options(ap, "mission_fronts")
    ap.add_argument("--reuse", action="store_true", help="keep folders that have pareto.csv")
    ap.add_argument("--report-only", action="store_true",
                    help="run nothing: report the folders there are (the others are skipped)")
    ap.add_argument("--strict", action="store_true", help="exit 1 when a dominance is found")
    ap.add_argument("--check-greedy", action="store_true",
                    help="check the greedy front (horizon stage) instead, against every design "
                    "of the horizon: the check's power (it should fail)")
    ap.add_argument("--examine-gaps", action="store_true",
                    help="design each gap's middle floor from every start family alone "
                    "(one Monte Carlo of --runs each) and say where each lands")
    a = ap.parse_args()
    if a.jobs < 1:
        sys.exit(f"--jobs: {a.jobs} is not a count >= 1")
    if a.guesses > 0 and a.examine_gaps:
        sys.exit("--examine-gaps: at one guess (not with --guesses)")
    if a.guesses < 0 or 0 < a.guesses < MIN_DRAWS:
        sys.exit(f"--guesses {a.guesses}: 0 (the scenario's own guess) or at least {MIN_DRAWS} "
                 f"(the paired test's least p with k draws is 2^-k; it must be below {PAIRED_P})")
    if not a.radius > 0:
        sys.exit(f"--radius {a.radius}: a distance > 0 (m)")
    if a.guesses == 0 and (a.draw != "guess" or a.radius != ap.get_default("radius")):
        sys.exit("--draw and --radius: with --guesses K only")
    if a.draw == "target" and a.radius != ap.get_default("radius"):
        sys.exit("--radius: the first guesses' disc (--draw guess), not with --draw target")
    if a.check_greedy and (a.docs or a.examine_gaps):
        sys.exit("--check-greedy: a check of the check (its report is not the fronts'); not with "
                 "--docs or --examine-gaps")
    # --docs with --draw target writes the fronts under a stated prior (its scenario file and
    # keys are part of what it reports: its "Generated by" line names them); otherwise the
    # default scenario's.
    stated_prior_docs = a.docs and a.draw == "target"
    if a.set and a.docs and not stated_prior_docs:
        sys.exit("--docs writes the default scenario's fronts; not with --set (but with --draw "
                 "target: the fronts under a stated prior)")
    if a.scenario and a.docs and not stated_prior_docs:
        sys.exit("--docs writes the default scenario's fronts (docs/results/mission_fronts.md); "
                 "not with --scenario (but with --draw target: the fronts under a stated prior)")
    if a.out == ap.get_default("out"):
        # Another scenario's fronts, or pooled ones, must not mix with the default scenario's
        # one-guess folders under --reuse or --report-only.
        a.out = a.out.with_name(
            "mission_fronts" + (f"-{Path(a.scenario).stem}" if a.scenario else "")
            + ("" if a.guesses == 0 else f"-guesses{a.guesses}" if a.draw == "guess"
               else f"-targets{a.guesses}")
            + (f"-radius{a.radius:g}" if a.radius != ap.get_default("radius") else "")
            + (f"-set{hashlib.sha1(' '.join(a.set).encode()).hexdigest()[:8]}" if a.set else ""))
    out = Path(a.out)
    energies = energies_j(a.energies)
    models = a.models.split(",")
    for m in models:
        if m not in MODELS:
            sys.exit(f"--models: '{m}' is not one of {', '.join(MODELS)}")
    draw_key, draws = draws_of(a) if a.guesses > 0 else ("", [])
    t_start = time.monotonic()
    commands: list[list[str]] = []  # every pareto call, run --jobs at a time
    pools: list[tuple[Path, list[Path]]] = []  # with --guesses: (the pooled folder, its guesses')
    for model in models:
        for energy in energies:
            for horizon in HORIZONS:
                d = out / model / f"{energy}J" / horizon
                if a.report_only or (a.reuse and (d / "pareto_runs.csv").exists()):
                    continue
                keys = [*a.set, f"uav.energy_j={energy}", f"design.horizon={horizon}",
                        *MODELS[model]]
                calls = [(d, a.seed, [])] if a.guesses == 0 else [
                    (d / f"guess{i}", a.seed + 1000 * (i + 1), [f"{draw_key}=[{x}, {y}]"])
                    for i, (x, y) in enumerate(draws)]
                for folder, seed, guess_keys in calls:
                    cmd = [a.isac, "pareto", "--scope", "mission", "--method", a.method,
                           "--points", str(a.points), "--etas", ETAS, "--runs", str(a.runs),
                           "--seed", str(seed), "--threads", str(a.threads), "--out", str(folder)]
                    if a.scenario:
                        cmd += ["--scenario", a.scenario]
                    if a.end_slack is not None:
                        cmd += ["--end-slack", str(a.end_slack)]
                    for k in keys + guess_keys:
                        cmd += ["--set", k]
                    commands.append(cmd)
                if a.guesses > 0:
                    pools.append((d, [folder for folder, _, _ in calls]))
    # --jobs runs whole pareto calls side by side (each its own folder and seed: the results do
    # not depend on it), each with --threads workers that its points' runs share.
    try:
        with ThreadPoolExecutor(max_workers=a.jobs) as ex:
            futures = [ex.submit(run_isac, cmd) for cmd in commands]
            for done in as_completed(futures):
                if done.exception() is not None:  # the first failure ends the study
                    ex.shutdown(wait=True, cancel_futures=True)
                    raise done.exception()
        for d, folders in pools:
            pool(d, folders)
    except RuntimeError as err:
        print(f"mission_fronts: {err}", file=sys.stderr)
        return 1
    md = report(out, models, energies, a)
    out.mkdir(parents=True, exist_ok=True)  # --report-only on folders not run yet
    # The check of the check beside the fronts' report, not over it (its ctest reads the
    # folders of another's).
    write_atomically(out / ("fronts-check-greedy.md" if a.check_greedy else "fronts.md"), md)
    if a.docs:  # appended to RESULTS.md by scripts/reproduce.py
        if a.draw == "target":  # true targets drawn from the scenario's stated prior
            name = "mission_fronts_stated_prior.md"
            title = (f"## Mission fronts under a stated prior, over {a.guesses} true targets "
                     f"drawn from it (issue 21 item 3)")
        elif a.guesses > 0:  # beside the one-guess fronts, not over them
            name = "mission_fronts_over_guesses.md"
            title = (f"## Mission fronts over {a.guesses} first guesses (issue 21 items 3 and 6)")
        elif a.examine_gaps:
            name = "mission_front_gaps.md"
            title = "## The mission fronts' gaps examined (issue 21 item 3)"
        else:
            name = "mission_fronts.md"
            title = ("## Mission fronts with the horizon, under three energy models (issue 21 "
                     "items 3 and 4)")
        write_docs_results(name, title + "\n\n" + md.replace("## Summary", "### Summary") + "\n")
    print(md)
    print(f"wall time {time.monotonic() - t_start:.0f} s; tables in {out}",
          file=sys.stderr)
    return 1 if a.strict and "**beat**" in md else 0


START_FAMILIES = ["straight", "user", "estimate", "loop"]


def examine_gap(a, base: Path, model: str, energy: int, lo_p: dict, hi_p: dict,
                front: list[dict]) -> str:
    """Why a gap is there, measured: the gap's middle designed with both bounds (the rate floor
    at the middle of its ends' rates, the CRB cap at the geometric middle of their CRBs) from
    each start family alone (design.starts; the horizon; one Monte Carlo of --runs with one seed
    for all, so they share the noise), and where each lands: in the gap (a design the tracer's
    start missed), or dominated by the front (at or beyond the high end's CRB, or below another
    point). Runs the missions unless --report-only (then reads what is there)."""
    mid_rate = (lo_p["rate_avg_bps"] + hi_p["rate_avg_bps"]) / 2
    mid_crb = math.sqrt(lo_p["crb_m2"] * hi_p["crb_m2"])
    seed = a.seed + 500
    parts, verdicts = [], []
    for bound, keys, text in (
            ("floor", ["design.objective=rate-floor", f"design.rate_floor_bps={mid_rate:.0f}"],
             f"floor {mid_rate / 1e6:.4g} Mbit/s"),
            ("cap", ["design.objective=crb-cap", f"design.crb_cap_m2={mid_crb:.6g}"],
             f"cap {mid_crb:.4g} m^2")):
        found, landed = [], []
        for start in START_FAMILIES:
            folder = base / "gaps" / f"{bound}{mid_rate:.0f}" / start
            summary = folder / "summary.json"
            if not a.report_only:
                args = ["--runs", str(a.runs), "--method", a.method, "--seed", str(seed),
                        "--approach", "tradeoff"]
                if a.scenario:
                    args += ["--scenario", a.scenario]
                for k in [*a.set, f"uav.energy_j={energy}", "design.horizon=mission",
                          *MODELS[model], *keys, f"design.starts={start}"]:
                    args += ["--set", k]
                montecarlo(a.isac, folder, args, a.threads)
            if not summary.exists():
                continue
            s = json.loads(summary.read_text())
            point = {"rate_avg_bps": s["rate_avg_bps_mean"], "crb_m2": s["crb_m2_mean"]}
            if s["infeasible_runs"] == s["runs"]:
                where = "misses its bound in every run"
            elif any(dominated_by_mean(point, f) for f in front):
                where = ("dominated, at or beyond the high end's CRB"
                         if point["crb_m2"] >= hi_p["crb_m2"] else "dominated by a front point")
            else:
                where = "**in the gap**, beside the front"
                landed.append(start)
            found.append(f"{start} {point['crb_m2']:.4g} m^2 at "
                         f"{point['rate_avg_bps'] / 1e6:.4g} Mbit/s ({s['infeasible_runs']} of "
                         f"{s['runs']} infeasible, {where})")
        if found:
            parts.append(f"the {text}: " + "; ".join(found))
            if len(landed) == len(found):
                verdicts.append(f"the {text} fills it from every start: the gap is unsampled, "
                                "not empty (the tracer's bounds did not fall there)")
            elif landed:
                verdicts.append(f"the {text} has two local optima: from {', '.join(landed)} it "
                                "lands in the gap, from the other starts not")
            else:
                verdicts.append(f"the {text} lands outside it from every start")
    if not parts:
        return "  Examined: not run (--report-only, nothing there)."
    verdict = "; ".join(verdicts)
    if all("outside" in v for v in verdicts):
        verdict += " (no design these bounds and starts reach fills the gap: it is the front's own)"
    return (f"  Examined, the gap's middle from every start family alone ({a.runs} run(s), seed "
            f"{seed}): " + "; ".join(parts) + f". So {verdict}.")


def report(out: Path, models: list[str], energies: list[int], a) -> str:
    scenario = (f" --scenario {a.scenario}" if a.scenario else "") + "".join(
        f" --set {k}" for k in a.set)
    slack = "" if a.end_slack is None else f" --end-slack {a.end_slack:g}"
    pooled = ("" if a.guesses == 0 else f" --guesses {a.guesses} --radius {a.radius:g}"
              if a.draw == "guess" else f" --guesses {a.guesses} --draw target")
    options = "".join(
        text for on, text in ((a.points != 9, f" --points {a.points}"),
                              (a.seed != 1, f" --seed {a.seed}"),
                              (a.examine_gaps, " --examine-gaps"),
                              (a.check_greedy, " --check-greedy"), (a.docs, " --docs")) if on)
    gx, gy = guess_of(a)[1]
    drawn = (f"{a.guesses} first guesses drawn uniformly within {a.radius:g} m of the "
             f"scenario's ({gx:g}, {gy:g}) m (the target where it is)" if a.draw == "guess" else
             f"{a.guesses} true targets drawn from the scenario's stated prior about its guess "
             f"({gx:g}, {gy:g}) m (study_tools.prior_draws)")
    brackets = ("Brackets: 95% percentile bootstrap intervals over the point's runs (the "
                "measurement noise of this scenario, conditional on it; they say nothing of the "
                "spread over guesses)." if a.guesses == 0 else
                f"Each point pools its runs over {drawn}, each draw its own seed; a floor or cap "
                "is the i-th between that draw's ends, labelled with the draws' mean value. "
                "Brackets: 95% intervals of a cluster bootstrap that resamples the draws: they "
                "cover the design's spread over them and the measurement noise. A design "
                "beats a front point when the per-draw differences (draw i of both) favour it "
                f"on both means, each with a one-sided sign-flip p < {PAIRED_P} (paired_test).")
    lines = [f"Generated by `python3 scripts/mission_fronts.py --runs {a.runs} --method {a.method} "
             f"--energies {a.energies} --models {a.models}{scenario}{slack}{pooled}{options}`; "
             f"{a.points} points per front, "
             f"weighted etas {ETAS} in every scaling; base seed {a.seed}. {brackets} CRB at the "
             "true target, m^2; rates Mbit/s; time: design seconds per mission (the design cache "
             "serves repeated stages).", ""]
    summary = ["| model | E_tot (kJ) | horizon front: points (of traced) | sensing end: CRB, rate "
               "| comm end: CRB, rate | gaps | points whose runs "
               "split | weighted jumps, horizon / greedy | greedy front: points, gaps | designs "
               "that beat a front point | design s per mission, horizon / greedy |",
               "|---|---|---|---|---|---|---|---|---|---|---|"]
    skipped: list[str] = []
    for model in models:
        for energy in energies:
            base = out / model / f"{energy}J"
            folders = [base / h for h in HORIZONS] + [
                base / h / f"guess{i}" for h in HORIZONS for i in range(a.guesses)]
            if not all((f / "pareto_runs.csv").exists() for f in folders):
                skipped.append(f"{model} at {energy / 1000:g} kJ")  # --report-only: not run
                continue
            pts = {h: read_points(base / h) for h in HORIZONS}
            if a.guesses > 0 and any(p["runs"] != a.guesses * a.runs for h in HORIZONS
                                     for p in pts[h]):
                sys.exit(f"{base}: the pooled points are not of {a.guesses} draws x {a.runs} "
                         "run(s) (another --guesses or --runs made them)")
            runs = {h: read_runs(base / h) for h in HORIZONS}
            # --check-greedy swaps the roles: the same check on the greedy front, every design
            # of the horizon its challenger (it shows the check can fail: that front is inside).
            checked, other = ("stage", "mission") if a.check_greedy else ("mission", "stage")
            front, dominated = front_of(pts[checked])
            g_front, _ = front_of(pts[other])

            def gaps_of(f: list[dict]) -> list[tuple[dict, dict]]:
                if len(f) < 3:  # two points: no trade-off to have a gap in
                    return []
                dx = f[-1]["rate_avg_bps"] - f[0]["rate_avg_bps"]
                dy = math.log(f[-1]["crb_m2"] / f[0]["crb_m2"])
                # A front that spans less than TRADE_SPAN in rate or in CRB trades nothing to
                # have a gap in (V^3 at 10 kJ: 0.003% in rate and 0.4% in CRB, whose
                # normalised plane would call noise a gap).
                if dx <= TRADE_SPAN * f[-1]["rate_avg_bps"] or dy <= math.log1p(TRADE_SPAN):
                    return []

                def xy(p: dict) -> tuple[float, float]:
                    return ((p["rate_avg_bps"] - f[0]["rate_avg_bps"]) / dx,
                            math.log(p["crb_m2"] / f[0]["crb_m2"]) / dy)

                return [(f[i], f[i + 1]) for i in range(len(f) - 1)
                        if math.dist(xy(f[i]), xy(f[i + 1])) > 2 / (a.points - 1)]

            gaps = gaps_of(front)
            challengers = [(h, p) for h in HORIZONS for p in pts[h] if p["kind"] != "front"]
            challengers += [(other, p) for p in pts[other] if p["kind"] == "front"]
            unjudged = 0
            if a.guesses > 0:  # paired over the draws: draw i of the challenger and the point
                per_guess = {h: [{p["point"]: p for p in read_points(base / h / f"guess{i}")}
                                 for i in range(a.guesses)] for h in HORIZONS}
                tests = {(id(p), id(f)): paired_test(
                    [g[p["point"]] for g in per_guess[h]],
                    [g[f["point"]] for g in per_guess[checked]])
                    for h, p in challengers for f in front}
                unjudged = sum(t is None for t in tests.values())

                def better(h: str, p: dict, f: dict) -> bool:  # on both paired means
                    t = tests[(id(p), id(f))]
                    return t is not None and min(t[2:]) > REL_TOL

                wins = [(h, p, f) for h, p in challengers for f in front
                        if better(h, p, f) and max(tests[(id(p), id(f))][:2]) < PAIRED_P]
                # Better on both paired means but not significantly: what the draws leave
                # undecided (the check's power), said beside the beats.
                by_means = [(h, p, f) for h, p in challengers for f in front
                            if better(h, p, f) and (h, p, f) not in wins]
            else:
                wins = [(h, p, f) for h, p in challengers for f in front if beats(p, f)]
                by_means = []
            split = [p for p in pts[checked] if point_split(runs[checked].get(p["point"], []))]

            def per_mission(h: str) -> float:
                kept = [rs for point, rs in runs[h].items()
                        if any(p["point"] == point for p in pts[h])]
                n = sum(len(rs) for rs in kept)
                return sum(r["solve_s"] for rs in kept for r in rs) / max(1, n)

            s, c = front[0], front[-1]
            summary.append(
                f"| {model} | {energy / 1000:g} | {len(front)} (of "
                f"{len(front) + len(dominated)}) | {s['crb_m2']:.4g}, "
                f"{s['rate_avg_bps'] / 1e6:.4g} | {c['crb_m2']:.4g}, "
                f"{c['rate_avg_bps'] / 1e6:.4g} | {len(gaps)} | {len(split)} of "
                f"{len(pts[checked])} | {len(jumps(pts[checked]))} / "
                f"{len(jumps(pts[other]))} | {len(g_front)}, {len(gaps_of(g_front))} | "
                f"{len(wins)} | {per_mission('mission'):.2f} / {per_mission('stage'):.2f} |")
            lines += [f"#### {MODEL_LABEL[model]}, E_tot = {energy / 1000:g} kJ", ""]
            lines += ["| front point | rate (Mbit/s) | CRB (m^2) | MSE (m^2) | runs split low / "
                      "high branch | infeasible / clipped / gross-error runs |",
                      "|---|---|---|---|---|---|"]
            for p in front:
                lines.append(
                    f"| {label(p)} | "
                    f"{fmt_ci(p['rate_avg_bps'], p['rate_ci_low_bps'], p['rate_ci_high_bps'], 1e-6)}"
                    f" | {fmt_ci(p['crb_m2'], p['crb_ci_low_m2'], p['crb_ci_high_m2'])} | "
                    f"{p['mse_m2']:.4g} | {split_text(runs[checked].get(p['point'], []))} | "
                    f"{p['infeasible_runs']} / {p['clipped_runs']} / {p['gross_error_runs']} |")
            lines.append("")
            if dominated:
                lines += ["Traced but dominated (another front point has at least its rate and "
                          "at most its CRB): " + "; ".join(
                              f"{label(p)} ({p['rate_avg_bps'] / 1e6:.4g} Mbit/s, "
                              f"{p['crb_m2']:.4g} m^2)" for p in dominated) + ".", ""]
            lines += ["Greedy front (horizon stage), non-dominated points, CRB m^2 at Mbit/s: "
                      + ", ".join(f"{p['crb_m2']:.4g} at {p['rate_avg_bps'] / 1e6:.4g}"
                                  for p in g_front) + ".", ""]
            for lo_p, hi_p in gaps:
                lines.append(f"Gap: from {label(lo_p)} ({lo_p['crb_m2']:.4g} m^2 at "
                             f"{lo_p['rate_avg_bps'] / 1e6:.4g} Mbit/s) to {label(hi_p)} "
                             f"({hi_p['crb_m2']:.4g} m^2 at {hi_p['rate_avg_bps'] / 1e6:.4g} "
                             f"Mbit/s): x{hi_p['crb_m2'] / lo_p['crb_m2']:.3g} in CRB for "
                             f"{(hi_p['rate_avg_bps'] - lo_p['rate_avg_bps']) / 1e6:.3g} Mbit/s."
                             + "".join(
                                 f" Between them, {label(p)} was traced and is dominated: "
                                 f"{branch_detail(runs[checked].get(p['point'], []))}."
                                 for p in dominated
                                 if lo_p["rate_avg_bps"] < p["rate_avg_bps"] < hi_p["rate_avg_bps"])
                             + f" Runs that missed their bound at the ends: "
                             f"{lo_p['infeasible_runs']} and {hi_p['infeasible_runs']}.")
                if a.examine_gaps:
                    lines.append(examine_gap(a, base, model, energy, lo_p, hi_p, front))
            for p in split:
                lines.append(f"Runs split: {label(p)} (horizon): "
                             f"{branch_detail(runs[checked][p['point']])}.")
            for h in HORIZONS:
                j = jumps(pts[h])
                if j:
                    lines.append(f"Weighted jumps, horizon {h}: {'; '.join(j)}.")
            lines.append("")
            how = (f"over the draws (paired: both per-draw mean differences favour it, each "
                   f"with a one-sided sign-flip p < {PAIRED_P})" if a.guesses > 0
                   else "beyond both intervals")

            def paired_text(p: dict, f: dict) -> str:
                p_rate, p_crb, d_rate, d_crb = tests[(id(p), id(f))]
                return (f" by {d_rate:.2%} in rate and {d_crb:.2%} in CRB (paired means; p = "
                        f"{p_rate:.3g} and {p_crb:.3g})")

            if wins:
                lines.append(f"Designs that **beat** a front point {how}:")
                lines += [f"- horizon {h}, {label(p)} ({p['rate_avg_bps'] / 1e6:.4g} Mbit/s, "
                          f"{p['crb_m2']:.4g} m^2) beats {label(f)} "
                          f"({f['rate_avg_bps'] / 1e6:.4g} Mbit/s, {f['crb_m2']:.4g} m^2)"
                          + ("" if a.guesses == 0 else paired_text(p, f))
                          for h, p, f in wins]
            else:
                lines.append(f"No weighted design (either horizon, every scaling) and no greedy "
                             f"constrained design beats a front point {how} "
                             f"({len(challengers)} designs checked).")
            if a.guesses > 0:
                judged_pairs = len(tests) - unjudged
                holm = (f" (with {a.guesses} draws the least p is {least_p(a.guesses):.3g}, so a "
                        f"Holm correction over {judged_pairs} pairs could reach none)"
                        if least_p(a.guesses) >= PAIRED_P / max(1, judged_pairs) else "")
                lines += ["", f"The p-values are per pair, not corrected for the {judged_pairs} "
                          f"pairs judged: the beats are exploratory{holm}. The null of each "
                          "test is a per-draw difference symmetric about zero."
                          + (f" {unjudged} pairs were not judged (a run without a CRB)."
                             if unjudged else "")]
            if by_means:
                lines.append("")
                lines.append(f"Better on both by the paired means but not significantly "
                             f"({len(by_means)} pairs; undecided at {a.guesses} draws): " + "; ".join(
                                 f"horizon {h}, {label(p)} than {label(f)}{paired_text(p, f)}"
                                 for h, p, f in by_means) + ".")
            lines.append("")
    if skipped:
        summary += ["", f"Not run (asked for, no results in {out.name}/): {', '.join(skipped)}."]
    swapped = (["**--check-greedy**: below, \"horizon front\" is the greedy front (horizon "
                "stage) and \"greedy front\" the horizon's; every design of both horizons is "
                "checked against the greedy front.", ""] if a.check_greedy else [])
    return "\n".join([*swapped, "## Summary", "", *summary, "", *lines])


if __name__ == "__main__":
    sys.exit(main())
