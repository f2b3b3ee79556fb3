"""The command line of scripts/reproduce.py and the order of the jobs: for each figure plan
(plan.py), run (run.py; or submit to Slurm, scripts/reproduce_slurm.py), collect (collect.py),
claims (claims*.py), plot (plot.py); then the report (report.py) and the summary on stdout.
The isac program (its private copy in DIR/bin) reads every scenario value (isac.py)."""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import platform
import shutil
import subprocess
import sys
import time
from pathlib import Path

import reproduce_slurm

from . import claims, claims_energy, claims_paths
from .claims import Verdicts, efficiency_section
from .collect import collect_mission, collect_solve, collect_sweep, write_sweep_csv
from .common import ALL_FIGURES, ORDER, ROOT, SMOKE_RUNS
from .isac import Program
from .plan import Figure, plan_missions, plan_solves, plan_sweeps
from .plot import PLOTS
from .report import report, with_kept_sections
from .run import CommandFailed, LoadSampler, loadavg, run_tasks, save_times, uptime_text

CLAIMS = {4: claims.claims_fig4, 5: claims_energy.claims_fig5, 6: claims_energy.claims_fig6,
          7: claims_paths.claims_fig7, 8: claims_paths.claims_fig8, 9: claims_paths.claims_fig9}

# What run.json keeps of a run (what --report-only and the report job read back).
RUN_KEYS = ("date", "command", "cores", "machine", "load_start", "isac", "git", "total_s",
            "load_end", "uptime_end", "load_during")


def parse_args(description: str):
    """The arguments (args), the sorted figure numbers; exits 2 on bad usage."""
    ap = argparse.ArgumentParser(description=description, allow_abbrev=False,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=None,
                    help="Monte Carlo runs per point (default 100; --smoke: 3)")
    ap.add_argument("--figures", default=",".join(map(str, ALL_FIGURES)),
                    help="comma-separated figure numbers (default 4,5,6,7,8,9)")
    ap.add_argument("--out", default=None,
                    help="output folder (default results/paper; --smoke: results/smoke)")
    ap.add_argument("--smoke", action="store_true",
                    help="reduced run that checks the robust claims; never writes docs/")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2,
                    help="isac processes at a time (default: the number of cores)")
    ap.add_argument("--isac", default=str(ROOT / "build/release/app/isac"), help="the isac program")
    ap.add_argument("--no-docs", action="store_true", help="do not write docs/RESULTS.md")
    ap.add_argument("--verbose", action="store_true", help="print every command's time")
    ap.add_argument("--report-only", action="store_true",
                    help="run nothing: rebuild the CSVs, PNGs and RESULTS.md from the outputs of "
                         "an earlier run in --out (same --runs, --smoke, --figures); its wall "
                         "times come from DIR/run.json")
    ap.add_argument("--slurm", action="store_true",
                    help="submit to Slurm instead of running here: one job array per figure, "
                         "merge and report jobs after it (docs/CLUSTER.md); arguments this "
                         "script does not know are passed to every sbatch, e.g. "
                         "--partition=short --time=02:00:00")
    ap.add_argument("--no-wait", action="store_true",
                    help="--slurm: return once the jobs are submitted (default: wait for the "
                         "report job)")
    ap.add_argument("--sbatch", default="sbatch", help="--slurm: the sbatch program")
    args, extra = ap.parse_known_args()
    if extra and not args.slurm:
        ap.error(f"unrecognized arguments: {' '.join(extra)} (sbatch options need --slurm)")
    args.sbatch_options = extra
    if args.slurm and args.report_only:
        ap.error("--slurm and --report-only exclude each other")
    try:
        wanted = sorted({int(x) for x in args.figures.split(",") if x.strip()})
    except ValueError:
        ap.error(f"--figures = {args.figures!r}: expected numbers like 4,5,6")
    bad = [n for n in wanted if n not in ALL_FIGURES]
    if bad or not wanted:
        ap.error(f"--figures: {bad or 'none'} not among {ALL_FIGURES}")
    if args.runs is None:
        args.runs = SMOKE_RUNS if args.smoke else 100
    if args.runs < 1 or args.jobs < 1:
        ap.error("--runs and --jobs must be positive")
    args.out = Path(args.out or ("results/smoke" if args.smoke else "results/paper"))
    if not args.out.is_absolute():
        args.out = ROOT / args.out
    try:
        args.out_rel = str(args.out.relative_to(ROOT))
    except ValueError:
        args.out_rel = str(args.out)
    return args, wanted


def earlier_run(args, wanted: list[int]):
    """--report-only: the earlier run's run.json (None on error, after saying why)."""
    try:
        earlier = json.loads((args.out / "run.json").read_text())
    except (OSError, ValueError):
        print(f"reproduce: --report-only: no {args.out_rel}/run.json (run first)", file=sys.stderr)
        return None
    if (earlier["runs"], earlier["smoke"], earlier["figures"]) != (args.runs, args.smoke, wanted):
        print(f"reproduce: --report-only: {args.out_rel} holds a run with --runs "
              f"{earlier['runs']}, smoke {earlier['smoke']}, figures {earlier['figures']}",
              file=sys.stderr)
        return None
    return earlier


def private_isac(args) -> Path | None:
    """Copies the isac program into DIR/bin (a rebuild of the tree during a long run must not
    swap the program; --report-only uses the copy there) and sets args.isac to the copy.
    Returns the program it copied, or None (after saying why) when it is missing or does not
    run."""
    isac_src = Path(args.isac).resolve()
    if not isac_src.exists():
        print(f"reproduce: {isac_src} not found; build it first (scripts/reproduce.sh does)",
              file=sys.stderr)
        return None
    args.out.mkdir(parents=True, exist_ok=True)
    args.isac = args.out / "bin" / "isac"
    args.isac.parent.mkdir(exist_ok=True)
    if not args.report_only:
        shutil.copy2(isac_src, args.isac)
    if subprocess.run([str(args.isac), "--help"], capture_output=True).returncode != 0:
        print(f"reproduce: {isac_src} does not run (is a build writing it?)", file=sys.stderr)
        return None
    return isac_src


def run_info(isac_src: Path) -> dict:
    """What the report says about the run: date, command, machine, program, git."""
    isac_built = _dt.datetime.fromtimestamp(isac_src.stat().st_mtime).strftime("%Y-%m-%d %H:%M")
    info = {"date": _dt.datetime.now().strftime("%Y-%m-%d %H:%M"),
            "command": "python3 scripts/reproduce.py " + " ".join(sys.argv[1:]),
            "cores": os.cpu_count(), "machine": platform.processor() or platform.machine(),
            "load_start": loadavg(),
            "isac": f"{os.path.relpath(isac_src, ROOT)}, built {isac_built}",
            "tables": {}}
    try:
        info["git"] = subprocess.run(["git", "describe", "--always", "--dirty"], cwd=ROOT,
                                     capture_output=True, text=True).stdout.strip() or "unknown"
    except OSError:
        info["git"] = "unknown"
    return info


def do_figure(fig: Figure, done: dict, args, earlier, info: dict, V: Verdicts):
    """Plans one figure; unless --slurm, runs (or, --report-only, takes from the earlier run),
    collects, judges and plots it. Returns (tasks, merges) for the Slurm submission."""
    n = fig.number
    t0 = time.monotonic()
    merges = plan_sweeps(fig, done)
    missions = plan_missions(fig)
    solves = plan_solves(fig)
    if args.slurm:  # planned here, run by the cluster (reproduce_slurm.submit)
        return fig.tasks, merges
    if earlier:
        seconds = {lab: sec for lab, sec, rc in earlier["figs"][str(n)]["tasks"]}
        for t in fig.tasks:
            t.seconds, t.rc = seconds.get(t.label, 0.0), 0
    else:
        print(f"Fig. {n}: {len(fig.tasks)} isac commands ...", flush=True)
        run_tasks(fig.tasks, args.jobs, args.verbose)
    for entry, method, out, n_points in merges:
        collect_sweep(fig, entry, method, out, n_points)
    for entry, method, value, out in missions:
        collect_mission(fig, entry, method, value, out)
    for entry, method, out in solves:
        collect_solve(fig, entry, method, out)
    if not earlier:
        save_times(fig.tasks, args.runs)
    write_sweep_csv(fig)
    info["tables"][n] = CLAIMS[n](fig, V)
    PLOTS[n](fig)
    fig.seconds = earlier["figs"][str(n)]["seconds"] if earlier else time.monotonic() - t0
    print(f"Fig. {n}: {fig.seconds:.1f} s wall ({sum(t.seconds for t in fig.tasks):.1f} s "
          f"of commands), {fig.failures} solver failures", flush=True)
    return fig.tasks, merges


def figs_record(figs: dict, measured: bool) -> dict:
    return {str(n): {"seconds": f.seconds if measured else 0.0,
                     "tasks": [[t.label, t.seconds, t.rc] if measured else [t.label, 0.0, 0]
                               for t in f.tasks]}
            for n, f in figs.items()}


def submit_slurm(planned, figs: dict, args, wanted: list[int], info: dict) -> int:
    # What --report-only (the report job) expects of a run; times are not measured there.
    keep = ("date", "command", "cores", "machine", "load_start", "isac", "git")
    run = {k: info[k] for k in keep}
    run.update({"total_s": 0.0, "load_end": "(Slurm)", "uptime_end": "(Slurm)",
                "load_during": "(Slurm: not measured)", "runs": args.runs,
                "smoke": args.smoke, "figures": wanted, "scheduler": "slurm",
                "figs": figs_record(figs, measured=False)})
    (args.out / "run.json").write_text(json.dumps(run, indent=1) + "\n")
    try:
        return reproduce_slurm.submit(planned, args, wanted, ROOT)
    except reproduce_slurm.SubmitFailed as e:
        print(f"reproduce: {e}", file=sys.stderr)
        return 1


def write_reports(figs: dict, V: Verdicts, args, wanted: list[int], info: dict) -> None:
    """RESULTS.md and the PNGs in the output folder; docs/ only for a full (non-smoke) run."""
    (args.out / "RESULTS.md").write_text(report(figs, V, args, info, ""))
    for n in figs:  # the PNGs next to the report
        src = args.out / f"fig{n}" / f"fig{n}.png"
        if src.exists():
            shutil.copy(src, args.out / f"fig{n}.png")
    if not args.smoke and not args.no_docs and wanted != ALL_FIGURES:
        print("reproduce: docs/ not updated (only a full run of every figure writes it)")
    elif not args.smoke and not args.no_docs:
        figdir = ROOT / "docs" / "figures"
        figdir.mkdir(parents=True, exist_ok=True)
        for n in figs:
            src = args.out / f"fig{n}" / f"fig{n}.png"
            if src.exists():
                shutil.copy(src, figdir / f"fig{n}.png")
        docs_results = ROOT / "docs" / "RESULTS.md"
        docs_results.write_text(with_kept_sections(report(figs, V, args, info, "figures/"),
                                                   docs_results))
        print("reproduce: wrote docs/RESULTS.md and docs/figures/")


def print_summary(figs: dict, V: Verdicts, args, info: dict) -> int:
    print("\nClaims:")
    for c in V.claims:
        print(f"  Fig. {c['figure']}: {c['claim']}: {c['verdict'].upper()}")
    bad = [c for c in V.checks if not c["ok"]]
    print(f"\nRobust checks: {len(V.checks) - len(bad)}/{len(V.checks)} pass")
    for c in bad:
        print(f"  FAIL Fig. {c['figure']}: {c['check']}: {c['detail']}")
    print(f"\nWall time: {info['total_s']:.1f} s total; " + ", ".join(
        f"Fig. {n} {f.seconds:.1f} s" for n, f in sorted(figs.items())))
    print(f"Report: {args.out_rel}/RESULTS.md; load {info['load_start']} -> {info['load_end']}")
    if args.smoke and bad:
        print("reproduce: smoke checks failed", file=sys.stderr)
        return 1
    return 0


def main(description: str = __doc__) -> int:
    args, wanted = parse_args(description)
    earlier = None
    if args.report_only:
        earlier = earlier_run(args, wanted)
        if earlier is None:
            return 2
        args.isac = str(args.out / "bin" / "isac")
    isac_src = private_isac(args)
    if isac_src is None:
        return 2
    args.program = Program(args.isac)  # every scenario value: isac's (isac.py)
    info = run_info(isac_src)
    print(f"reproduce: figures {wanted}, {args.runs} runs, out {args.out_rel}"
          f"{' (smoke)' if args.smoke else ''}; load {info['load_start']}", flush=True)
    t_all = time.monotonic()
    sampler = LoadSampler()
    if not earlier:
        sampler.start()
    figs: dict[int, Figure] = {}
    planned = []
    V = Verdicts()
    try:
        for n in [x for x in ORDER if x in wanted]:
            fig = Figure(n, args)
            fig.dir.mkdir(parents=True, exist_ok=True)
            tasks, merges = do_figure(fig, figs, args, earlier, info, V)
            planned.append((n, tasks, merges))
            figs[n] = fig
    except CommandFailed as e:
        print(f"reproduce: {e}", file=sys.stderr)
        return 1
    except subprocess.CalledProcessError as e:
        print(f"reproduce: {' '.join(e.cmd)} exited with {e.returncode}", file=sys.stderr)
        return 1
    if args.slurm:
        sampler.stop.set()
        return submit_slurm(planned, figs, args, wanted, info)
    info["total_s"] = time.monotonic() - t_all
    sampler.stop.set()
    info["load_during"] = sampler.summary()
    info["load_end"] = loadavg()
    info["uptime_end"] = uptime_text()
    if earlier:
        info.update({k: earlier[k] for k in RUN_KEYS})
        info["scheduler"] = earlier.get("scheduler", "local")
        info["regenerated"] = _dt.datetime.now().strftime("%Y-%m-%d %H:%M")
    else:
        run = {k: info[k] for k in RUN_KEYS}
        run.update({"runs": args.runs, "smoke": args.smoke, "figures": wanted,
                    "figs": figs_record(figs, measured=True)})
        (args.out / "run.json").write_text(json.dumps(run, indent=1) + "\n")
    info["efficiency"] = efficiency_section(figs, V)
    write_reports(figs, V, args, wanted, info)
    return print_summary(figs, V, args, info)
