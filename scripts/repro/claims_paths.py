"""The claims of Figs. 7 (trade-off paths against E_tot), 8 (the trade-off against eta, and its
paths) and 9 (multi-stage against one-stage)."""
from __future__ import annotations

import math

from .claims import T, Verdicts, arrow, falls, rises, share_falling, steps, verdict_of
from .collect import (MISSION_COLUMNS, fig9_pairs, mission_rows, sweep_series, variants,
                      write_csv, write_paths_csv)
from .common import ratio
from .isac import number
from .plan import Figure, variant_of
from .tables import fmt, mission_table, sweep_table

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
    rows = sorted(fig.missions, key=lambda r: (r["variant"], r["method"], number(r["value"])))
    write_csv(fig.dir / "fig7.csv", MISSION_COLUMNS, rows)
    write_paths_csv(fig, fig.dir / "fig7_paths.csv")
    return "One mission per energy and method (seed 1).\n\n" + mission_table(rows, "E_tot (kJ)",
                                                                            1e-3)


def gross_note(rows: list[dict]) -> str:
    """The runs with a gross error (isac: squared error > 25 x the run's CRB, a mirror image),
    counted apart per eta with the MSE of the other runs; '' when there is none."""
    odd = [f"eta = {r['value']}: {r['gross_error_runs']} of {r['runs']} (MSE {fmt(r['mse_m2'])} "
           f"with, {fmt(r['mse_m2_without_gross'])} m^2 without)"
           for r in rows if r.get("gross_error_runs", -1) > 0]
    return f" [gross errors, counted apart: {'; '.join(odd)}]" if odd else ""


def claims_fig8(fig: Figure, V: Verdicts) -> str:
    # Verdicts by the mean CRB (issue 21 item 6): the design's own figure, which one run cannot
    # move; the MSE is beside it, with the gross-error runs counted apart (one mirror-image run
    # at 10 kJ made the MSE's "sharp change" alone).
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
                lc = [math.log10(r["crb_m2_mean"]) if r["crb_m2_mean"] > 0 else math.nan
                      for r in rows]
                lm = [math.log10(r["mse_m2"]) if r["mse_m2"] > 0 else math.nan for r in rows]
                rate = [r["rate_avg_bps_mean"] for r in rows]
                lab = f"{entry.get('label')} {method}"
                if eta[0] == 0 and eta[1] == 0.25 and not all(map(math.isfinite, lc)):
                    meas_sharp.append(f"{lab}: a CRB that is 0 or not finite, not judged")
                elif eta[0] == 0 and eta[1] == 0.25:
                    first = abs(lc[1] - lc[0])
                    later = max(abs(d) for d in steps(lc[1:])) if len(lc) > 2 else 0.0
                    sharp.append(first > 0 and first >= factor * later)
                    first_m = abs(lm[1] - lm[0])
                    later_m = max(abs(d) for d in steps(lm[1:])) if len(lm) > 2 else 0.0
                    drop1 = 1 - rate[1] / rate[0]
                    later_r = max(abs(d) for d in steps(rate[1:])) / rate[0] if len(rate) > 2 else 0
                    meas_sharp.append(
                        f"{lab}: CRB {fmt(rows[0]['crb_m2_mean'])} -> "
                        f"{fmt(rows[1]['crb_m2_mean'])} m^2 from eta 0 to 0.25, |dlog10 CRB| "
                        f"{first:.2f} against at most {later:.2f} per later step; beside it "
                        f"|dlog10 MSE| {first_m:.2f} against at most {later_m:.2f}; rate change "
                        f"{-100 * drop1:+.2g}% from 0 to 0.25, at most {100 * later_r:.2g}% per "
                        "later step" + gross_note(rows))
                tradeoff_ok.append(rate[0] > rate[-1] and
                                   rows[0]["crb_m2_mean"] > rows[-1]["crb_m2_mean"])
                spread[lab] = (max(rate) - min(rate)) / max(rate)
                meas_tr.append(f"{lab}: rate {fmt(rate[0] / 1e6)} -> {fmt(rate[-1] / 1e6)} Mbit/s, "
                               f"CRB {fmt(rows[0]['crb_m2_mean'])} -> "
                               f"{fmt(rows[-1]['crb_m2_mean'])} m^2 (MSE {fmt(rows[0]['mse_m2'])} "
                               f"-> {fmt(rows[-1]['mse_m2'])} m^2; eta 0 -> 1)"
                               + gross_note(rows))
        if tradeoff_ok:
            small, large = entries[0], entries[-1]
            small_more = all(spread.get(f"{small.get('label')} {m}", 0) >=
                             spread.get(f"{large.get('label')} {m}", 0) for m in ("sca", "direct"))
            V.claim(8, "a trade-off between rate and estimation error, mostly at small E_tot",
                    "; ".join(meas_tr) + "; relative rate spread over eta: " +
                    ", ".join(f"{k} {100 * v:.2g}%" for k, v in spread.items()),
                    "confirmed" if all(tradeoff_ok) and small_more else "partly confirmed"
                    if any(tradeoff_ok) else "not confirmed",
                    "by the mean CRB: rate and CRB both lower at eta = 1 than at eta = 0 in every "
                    f"series (partly: in some), and the rate spread at {small.get('label')} >= "
                    f"at {large.get('label')}; the MSE beside it, gross errors counted apart",
                    var)
        if sharp:
            V.claim(8, "sharp change from eta = 0 to 0.25, smooth from 0.25 to 1",
                    "; ".join(meas_sharp), verdict_of(sum(sharp), len(sharp)),
                    f"by the mean CRB, per series: the |log10 CRB| step 0 -> 0.25 >= {factor:g} x "
                    f"the largest later step: {sum(sharp)}/{len(sharp)} series; the MSE beside "
                    "it, gross errors counted apart", var)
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
    mrows = sorted(fig.missions, key=lambda r: (r["variant"], r["method"], number(r["value"])))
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


