"""Markdown text of the report: numbers, tables, and the tables of sweep and mission rows."""
from __future__ import annotations

import math

from .isac import number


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


def md_table(header: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for r in rows:
        lines.append("| " + " | ".join(fmt(c) for c in r) + " |")
    return "\n".join(lines)


def with_ci(value, row: dict, name: str, scale=1.0) -> str:
    """'value [lo, hi]' with the row's 95% interval of `name` (plain value without one)."""
    lo, hi = row.get(name + "_ci_lo", math.nan), row.get(name + "_ci_hi", math.nan)
    text = fmt(value / scale if math.isfinite(value) else value)
    if isinstance(lo, float) and math.isfinite(lo) and math.isfinite(hi):
        text += f" [{fmt(lo / scale, 3)}, {fmt(hi / scale, 3)}]"
    return text


def failures_text(row: dict) -> str:
    """'failures / infeasible (successful)' of a sweep row."""
    ok = row.get("successful_runs", -1)
    return (f"{row['solver_failures']} / {row.get('infeasible_runs', 0)}"
            + (f" ({ok} ok)" if ok is not None and ok >= 0 else ""))


def sweep_table(rows: list[dict], key_title: str, scale=1.0) -> str:
    return md_table([key_title, "series", "scaling", "approach", "method", "runs",
                     "MSE (m^2) [95% CI]", "CRB (m^2) [95% CI]", "MSE/CRB [95% CI]",
                     "rate (Mbit/s) [95% CI]", "hover pts", "waypoints", "energy (kJ)",
                     "solve s/run", "failures / infeasible (ok)"],
                    [[fmt(float(r["value"]) * scale), r["label"], r["variant"], r["approach"],
                      r["method"], r["runs"], with_ci(r["mse_m2"], r, "mse_m2"),
                      with_ci(r["crb_m2_mean"], r, "crb_m2_mean"),
                      with_ci(r["mse_over_crb"], r, "mse_over_crb"),
                      with_ci(r["rate_avg_bps_mean"], r, "rate_avg_bps_mean", 1e6),
                      r["hover_points_mean"], r["waypoints_mean"],
                      r["energy_j_mean"] / 1e3, r["solve_s_mean"], failures_text(r)]
                     for r in rows])


def mission_table(rows: list[dict], key_title: str, scale=1.0) -> str:
    return md_table([key_title, "scaling", "method", "waypoints", "hover pts", "CRB (m^2)",
                     "error (m)", "rate (Mbit/s)", "energy (kJ)", "path (m)",
                     "mean dist. user (m)", "mean hover dist. target (m)",
                     "hover angle spread (deg)", "failure"],
                    [[fmt(number(r["value"]) * scale), r["variant"], r["method"], r["waypoints"],
                      r["hover_points"], r["crb_m2"], r["estimate_error_m"],
                      r["rate_avg_bps"] / 1e6, r["energy_j"] / 1e3, r["path_length_m"],
                      r["mean_dist_user_m"], r["mean_hover_dist_target_m"],
                      r["hover_angle_spread_deg"], r["solver_failure"]] for r in rows])
