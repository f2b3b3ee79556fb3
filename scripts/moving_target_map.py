#!/usr/bin/env python3
"""Maps of a moving target's mission (issue 22 item 5): scenarios/moving-target.toml with the target
at --speed m/s (direction (3, -2)), one mission each for the tracked design (velocity estimated from
the weak prior, posterior-CRB designs) and for the design that ignores the motion (tracked and
designed as a still target), side by side: the UAV's path and hovering points, the true track from
mission time 0 to the end, the tracker's final track over the same times, the estimate each stage
was designed at (the track's position mid-stage), and the first guess.

    python3 scripts/moving_target_map.py [--speed 5] [--seed 1] [--isac PATH] [--out DIR]
                                         [--png docs/figures/moving_target_map.png]

Runs `isac mission` (an argument vector, no shell) and gnuplot (its script on stdin); writes the
PNG atomically. Exit 0, or 1 when isac or gnuplot failed.
"""
from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
from pathlib import Path

from study_tools import GREEDY, ISAC, ROOT, run_isac

SCENARIO = ROOT / "scenarios" / "moving-target.toml"
DIRECTION = (3.0 / math.hypot(3.0, 2.0), -2.0 / math.hypot(3.0, 2.0))
VARIANTS = {
    "tracked (velocity estimated, posterior-CRB design)": [],
    "ignoring the motion (designed and tracked as still)": [
        "target[0].prior_velocity_std_mps=0", "target[0].guess_velocity_mps=[0, 0]",
        "target[0].prior_position_std_m=0"],
}


def end_time(r: dict) -> float:
    """waypoint_time_s of the last waypoint: N Tf + floor((N - 1) / mu) Th (fleet.hpp)."""
    uav = r["scenario"]["uav"]
    n = len(r["waypoints"])
    return n * uav["flight_s"] + ((n - 1) // uav["mu"]) * uav["hover_s"] if n else 0.0


def track(p0, v, t_end, steps=50):
    return [(p0[0] + v[0] * t_end * i / steps, p0[1] + v[1] * t_end * i / steps)
            for i in range(steps + 1)]


def block(points) -> str:
    return "\n".join(f"{x:.3f} {y:.3f}" for x, y in points) + "\ne\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--speed", type=float, default=5.0)  # m/s
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--isac", default=ISAC)
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "moving_target_map")
    ap.add_argument("--png", type=Path, default=ROOT / "docs" / "figures" / "moving_target_map.png")
    a = ap.parse_args()
    v = (a.speed * DIRECTION[0] + 0.0, a.speed * DIRECTION[1] + 0.0)
    panels = []
    try:
        for i, (title, keys) in enumerate(VARIANTS.items()):
            d = a.out / f"variant{i}"
            cmd = [a.isac, "mission", "--quiet", "--scenario", str(SCENARIO), "--seed", str(a.seed),
                   "--set", f"target[0].velocity_mps=[{v[0]:.6g}, {v[1]:.6g}]", *GREEDY,
                   "--out", str(d)]
            for k in keys:
                cmd += ["--set", k]
            run_isac(cmd)
            panels.append((title, json.loads((d / "result.json").read_text())))
    except RuntimeError as e:
        print(e, file=sys.stderr)
        return 1
    lx, ly = panels[0][1]["scenario"]["area"]["lx_m"], panels[0][1]["scenario"]["area"]["ly_m"]
    tmp = a.png.with_name(a.png.name + ".tmp")
    script = [f"set terminal pngcairo size 1400,700 noenhanced", f"set output '{tmp}'",
              "set multiplot layout 1,2", f"set xrange [0:{lx}]", f"set yrange [0:{ly}]",
              "set size ratio -1", "set key bottom left font ',9'", "set xlabel 'x, m'",
              "set ylabel 'y, m'"]
    data = []
    for title, r in panels:
        t = r["targets"][0]
        t_end = end_time(r)
        v_hat = t["estimated_velocity_mps"]
        p0_hat = (t["estimate"][0] - v_hat[0] * t_end, t["estimate"][1] - v_hat[1] * t_end)
        hovers = [r["waypoints"][k - 1] for k in r["hover_indices"]]
        stages = [s["target_estimate_after"] for s in r["stages"]]
        err = t["estimate_error_m"]
        script.append(f'set title "{title}\\nerror at the end {err:.3g} m, CRB {t["crb_m2"]:.3g} m^2"')
        script.append("plot '-' w l lc rgb '#888888' t 'UAV path', "
                      "'-' w p pt 7 ps 1.2 lc rgb '#1f77b4' t 'hovering points', "
                      "'-' w l lw 2 lc rgb '#2ca02c' t 'true track', "
                      "'-' w lp lw 2 dt 2 pt 6 pi 50 ps 1.5 lc rgb '#d62728' t 'final estimated track (o: at 0 and the end)', "
                      "'-' w p pt 2 ps 1.5 lc rgb '#d62728' t 'design estimates (per stage)', "
                      "'-' w p pt 5 ps 1.5 lc rgb '#000000' t 'first guess'")
        data.append(block([tuple(p) for p in [r["scenario"]["uav"]["base"]] + r["waypoints"]])
                    + block([tuple(p) for p in hovers])
                    + block(track(t["position_at_time_0"], t["velocity_mps"], t_end))
                    + block(track(p0_hat, v_hat, t_end))
                    + block([tuple(p) for p in stages])
                    + block([tuple(t["guess"])]))
    text = ""
    for i, line in enumerate(script):
        text += line + "\n"
        if line.startswith("plot"):
            text += data.pop(0)
    text += "unset multiplot\nset output\n"
    a.png.parent.mkdir(parents=True, exist_ok=True)
    rc = subprocess.run(["gnuplot"], input=text, text=True, capture_output=True)
    if rc.returncode != 0 or not tmp.exists():
        print(f"gnuplot failed: {rc.stderr[-2000:]}", file=sys.stderr)
        tmp.unlink(missing_ok=True)
        return 1
    tmp.replace(a.png)
    print(f"wrote {a.png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
