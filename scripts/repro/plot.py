"""Plotting: the PNG of each figure, drawn by gnuplot from the collected rows (a .gp script
and .dat files beside it in DIR/figN/; a missing or failing gnuplot is a note, not an error)."""
from __future__ import annotations

import math
import shutil
import subprocess
import sys
from pathlib import Path

from .collect import fig9_pairs, paths_of, sweep_series, tradeoff_entries
from .isac import json_number
from .plan import Figure, variant_of

APPROACH_COLOR = {"tradeoff": "#0060c0", "comm-only": "#d02020", "sensing-only": "#108010",
                  "straight": "#000000", "one-stage": "#b000b0"}
METHOD_COLOR = {"sca": "#0060c0", "direct": "#e07000"}
PALETTE = ["#0060c0", "#d02020", "#108010", "#e07000", "#8000a0", "#606060"]


def gp_num(x) -> str:
    """A number for a gnuplot data file (NaN for what cannot be drawn)."""
    x = float(x)
    return "NaN" if not math.isfinite(x) else repr(x)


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
        rows = [[i, json_number(c), json_number(r) / 1e6, json_number(o)] for i, (c, r, o) in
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

