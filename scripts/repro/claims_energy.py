"""The claims of Figs. 5 (sensing-only against E_tot and a) and 6 (the trade-off against the
benchmarks, against E_tot)."""
from __future__ import annotations

import math

from .claims import (CHECK_MIN_ENERGY, T, Verdicts, arrow, falls, rises, share_falling,
                     trend_falls, verdict_of)
from .collect import by_value, sweep_series, tradeoff_entries
from .common import median, ratio
from .plan import Figure, variant_of
from .tables import fmt, sweep_table



def mse_apart(r: dict) -> float:
    """A point's MSE without its gross-error runs (isac's mse_m2_without_gross), or over all
    runs when the sweep.csv predates the column or every run was one."""
    v = r.get("mse_m2_without_gross", math.nan)
    return v if math.isfinite(v) else r["mse_m2"]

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
            # The MSE ratios with the gross-error runs (mirror images) counted apart (issue 21
            # item 6): one such run in 100 moves a point's MSE by 10^3-10^5; the ratios over
            # all runs are given beside.
            rc = [ratio(mse_apart(co[v]), mse_apart(tr[v])) for v in vals if v in co]
            rc_all = [ratio(co[v]["mse_m2"], tr[v]["mse_m2"]) for v in vals if v in co]
            rcc = [ratio(co[v]["crb_m2_mean"], tr[v]["crb_m2_mean"]) for v in vals if v in co]
            rs = [ratio(mse_apart(straight[v]), mse_apart(tr[v])) for v in vals if v in straight]
            def gross(other: dict) -> int:
                return sum(max(0, r.get("gross_error_runs", 0)) for r in
                           [tr[v] for v in vals] + [other[v] for v in vals if v in other])

            lo = [1 - tr[v]["rate_avg_bps_mean"] / co[v]["rate_avg_bps_mean"]
                  for v in vals if v in co]
            r_comm += rc
            r_str += rs
            losses += lo
            def note(other: dict) -> str:
                g = gross(other)
                return f"; {g} gross-error runs counted apart" if g else ""

            if rc:
                meas_comm.append(f"{method}: median x{median(rc):.3g} ({min(rc):.3g}..{max(rc):.3g});"
                                 f" over all runs median x{median(rc_all):.3g}; CRB ratio median "
                                 f"x{median(rcc):.3g}{note(co)}")
            if rs:
                meas_str.append(f"{method}: median x{median(rs):.3g} ({min(rs):.3g}..{max(rs):.3g})"
                                f"{note(straight)}")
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
                    "MSE(comm-only)/MSE(trade-off), gross errors apart: " + "; ".join(meas_comm),
                    "confirmed" if T["order_low"] <= m <= T["order_high"] and min(r_comm) > 1
                    else "partly confirmed" if m > 1.5 else "not confirmed",
                    f"by the MSE without gross errors: confirmed: median ratio in "
                    f"[{T['order_low']:g}, {T['order_high']:g}] and every ratio > 1; partly: "
                    "median > 1.5 but outside the band", var)
        if r_str:
            V.claim(6, "trade-off's estimation error more than two orders of magnitude below "
                    "straight", "MSE(straight)/MSE(trade-off), gross errors apart: " +
                    "; ".join(meas_str),
                    "confirmed" if min(r_str) >= T["two_orders"] else "partly confirmed"
                    if median(r_str) >= T["two_orders"] or min(r_str) > 10 else "not confirmed",
                    f"by the MSE without gross errors: confirmed: every ratio >= "
                    f"{T['two_orders']:g}; partly: the median is, or every ratio > 10", var)
        if losses:
            # The paper says "slight": judged at <= 5% (issue 21 item 6), the largest loss, not
            # the median, so that a series with losses of 18-29% is not "slight".
            slight = 100 * T["small_rate_loss"]
            V.claim(6, "the trade-off costs a slight loss in rate against comm-only",
                    "rate loss 1 - R(trade-off)/R(comm-only): " + "; ".join(meas_loss),
                    "confirmed" if min(losses) >= -1e-4 and max(losses) <= T["small_rate_loss"]
                    and median(losses) > 0 else "partly confirmed"
                    if 0 < median(losses) <= T["small_rate_loss"] else "not confirmed",
                    f"confirmed: loss >= 0 at every energy and at most {slight:g}% (slight), "
                    f"median > 0; partly: median in (0, {slight:g}%]", var)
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


