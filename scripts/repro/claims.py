"""The claims of the paper against the measurements: the thresholds of the verdicts (T), the
verdicts and robust checks of every figure (Verdicts), the trend tests they use, the claims of
Fig. 4 (convergence) and the MSE/CRB summary over every sweep. Figs. 5 and 6 (against E_tot):
claims_energy.py; Figs. 7, 8 and 9 (paths, eta, stages): claims_paths.py. Each claims_figN
returns the figure's tables (Markdown) and writes the figure's CSVs that only it knows."""
from __future__ import annotations

import math

from .collect import write_csv
from .isac import json_number
from .common import median
from .plan import Figure, variant_of
from .tables import fmt, md_table

# ---- thresholds of the verdicts (RESULTS.md prints them) -------------------------------------
T = {
    # "about an order of magnitude": the median ratio comm-only / trade-off MSE in this band
    "order_low": 3.0, "order_high": 30.0,
    # "more than two orders of magnitude": straight / trade-off MSE ratio at least this
    "two_orders": 100.0,
    # the paper's "slight" loss in rate: the trade-off loses at most this fraction of
    # comm-only's rate at every energy (issue 21 item 6)
    "small_rate_loss": 0.05,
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
            hist = {"objective": [json_number(x) for x in st["objective_history"]],
                    "design CRB": [json_number(x) for x in st["crb_history_m2"]],
                    "rate": [json_number(x) for x in st["rate_history_bps"]]}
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
                                 "objective": json_number(o), "crb_design_m2": json_number(c), "rate_bps": json_number(r),
                                 "kind": "history" if method == "sca" else
                                 ("start" if i == 0 else "final"),
                                 "crb_true_m2": json_number(res["metrics"]["crb_m2"]),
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
            js = json_number(s_res["stages"][0]["objective_history"][-1])
            jd = json_number(d_res["stages"][0]["objective_history"][-1])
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
                 "the mirror image dominates the mean. isac counts such runs apart (gross errors: "
                 "squared error > 25 x the run's CRB) and gives the MSE of the others:\n\n"
                 + md_table(
                     ["fig.", "sweep", "scaling", "key", "value", "approach", "method", "runs",
                      "MSE (m^2)", "CRB (m^2)", "MSE/CRB", "gross-error runs",
                      "MSE without them (m^2)"],
                     [[r["figure"], r["sweep"], r["variant"], r["key"], r["value"], r["approach"],
                       r["method"], r["runs"], r["mse_m2"], r["crb_m2_mean"], r["mse_over_crb"],
                       r.get("gross_error_runs", -1), r.get("mse_m2_without_gross", math.nan)]
                      for r in outliers]))
    return text


