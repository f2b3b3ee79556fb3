"""Running the planned isac commands here (not on Slurm): at most --jobs at a time, the
costliest first; the seconds each took (kept in results/ to order the next run); the machine's
load while they ran."""
from __future__ import annotations

import json
import os
import statistics
import subprocess
import threading
import time

from .common import ROOT


class CommandFailed(RuntimeError):
    pass


class Task:
    def __init__(self, label, cmd, log, cost=1.0, key=None, per_run=True):
        self.label, self.cmd, self.log, self.cost = label, cmd, log, cost
        self.key = key or label      # identifies the command across runs (for TIMES_FILE)
        self.per_run = per_run       # its time scales with --runs
        self.rc = None
        self.seconds = 0.0


def run_tasks(tasks: list[Task], jobs: int, verbose: bool) -> None:
    """Runs the tasks, at most `jobs` at a time, the costliest first. Exit codes 0 and 3 are
    success (3: solver failures, counted from the outputs); anything else raises."""
    pending = sorted(tasks, key=lambda t: -t.cost)
    running: list[tuple[Task, subprocess.Popen, float, object]] = []
    failed = []
    while pending or running:
        while pending and len(running) < jobs and not failed:
            t = pending.pop(0)
            t.log.parent.mkdir(parents=True, exist_ok=True)
            fh = open(t.log, "w")
            fh.write("$ " + " ".join(t.cmd) + "\n")
            fh.flush()
            p = subprocess.Popen(t.cmd, stdout=fh, stderr=subprocess.STDOUT, cwd=ROOT)
            running.append((t, p, time.monotonic(), fh))
        if not running:
            break
        time.sleep(0.05)
        still = []
        for t, p, t0, fh in running:
            rc = p.poll()
            if rc is None:
                still.append((t, p, t0, fh))
                continue
            fh.close()
            t.rc, t.seconds = rc, time.monotonic() - t0
            if verbose:
                note = " (solver failures)" if rc == 3 else ""
                print(f"    {t.label}: {t.seconds:.1f} s{note}", flush=True)
            if rc not in (0, 3):
                failed.append(t)
        running = still
    if failed:
        t = failed[0]
        tail = "".join(open(t.log).readlines()[-15:])
        raise CommandFailed(f"{t.label} exited with {t.rc}; log {t.log}:\n{tail}")


# ---- the seconds of every command, to start the long ones first next time --------------------

TIMES_FILE = ROOT / "results" / ".reproduce-task-times.json"


def load_times() -> dict:
    try:
        return json.loads(TIMES_FILE.read_text())
    except (OSError, ValueError):
        return {}


def save_times(tasks: list[Task], runs: int) -> None:
    """Seconds per Monte Carlo run of every command, to start the long ones first next time."""
    times = load_times()
    for t in tasks:
        if t.rc in (0, 3):
            times[t.key] = t.seconds / (runs if t.per_run else 1)
    try:
        TIMES_FILE.parent.mkdir(parents=True, exist_ok=True)
        TIMES_FILE.write_text(json.dumps(times, indent=0, sort_keys=True))
    except OSError:
        pass


# ---- the machine's load ------------------------------------------------------------------------

def loadavg() -> str:
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "unknown"


class LoadSampler(threading.Thread):
    """The 1-minute load average every 15 s while the run lasts."""

    def __init__(self):
        super().__init__(daemon=True)
        self.samples: list[float] = []
        self.stop = threading.Event()

    def run(self):
        while True:
            try:
                self.samples.append(os.getloadavg()[0])
            except OSError:
                return
            if self.stop.wait(15):
                return

    def summary(self) -> str:
        if not self.samples:
            return "unknown"
        return (f"mean {statistics.mean(self.samples):.2f}, max {max(self.samples):.2f} over "
                f"{len(self.samples)} samples")


def uptime_text() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return "uptime unavailable; load " + loadavg()
