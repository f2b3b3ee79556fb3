"""What the study scripts (mission_fronts.py, headline_horizon.py, design_spread.py) share:
running one isac command with its wall time, and writing a study's section for docs/results/
(appended to docs/RESULTS.md by scripts/reproduce.py) all at once."""
from __future__ import annotations

import json
import math
import random
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable

ROOT = Path(__file__).resolve().parent.parent
ISAC = str(ROOT / "build" / "release" / "app" / "isac")
# The studies whose figures were measured with the paper's greedy Algorithm 1 (the
# moving-target and robust-design studies, design_spread's default --horizon) pass this: the mission horizon has been the
# default since issue 21 item 1, and their docs say "stage horizon".
GREEDY = ["--set", "design.horizon=stage"]


# The default scenario's first guess of the target and its area (m), about which the studies of
# the design's spread over guesses (design_spread.py, mission_fronts.py --guesses) draw theirs.
DEFAULT_GUESS = (1200.0, 700.0)
AREA = (1500.0, 1500.0)


def drawn_in_area(k: int, seed: int,
                  draw: Callable[[random.Random], tuple[float, float]]) -> list[tuple[float, float]]:
    """k positions from draw(random.Random(seed)), a draw outside the area drawn again, each
    rounded to 0.1 m: the same k for every call."""
    rnd = random.Random(seed)
    out = []
    while len(out) < k:
        x, y = draw(rnd)
        if 0 <= x <= AREA[0] and 0 <= y <= AREA[1]:
            out.append((round(x, 1), round(y, 1)))
    return out


def guesses(k: int, radius: float,
            about: tuple[float, float] = DEFAULT_GUESS) -> list[tuple[float, float]]:
    """k guesses drawn uniformly in the disc of `radius` m about `about` (drawn_in_area, seed
    2026)."""
    def draw(rnd: random.Random) -> tuple[float, float]:
        r, a = radius * math.sqrt(rnd.random()), 2 * math.pi * rnd.random()
        return about[0] + r * math.cos(a), about[1] + r * math.sin(a)

    return drawn_in_area(k, 2026, draw)


def prior_draws(k: int, about: tuple[float, float], std: float) -> list[tuple[float, float]]:
    """k positions drawn from the Gaussian of `std` m per axis about `about` (a scenario's
    stated prior; drawn_in_area, seed 2027)."""
    return drawn_in_area(k, 2027, lambda rnd: (rnd.gauss(about[0], std), rnd.gauss(about[1], std)))


def run_isac(cmd: list[str]) -> float:
    """Runs cmd (an argument vector, no shell) and returns its wall time (s). Exit 0 and 3
    (solver failures or missed bounds, which the studies count) pass; any other raises
    RuntimeError with the end of its stderr."""
    t0 = time.monotonic()
    rc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.monotonic() - t0
    print(f"  {wall:7.1f} s  exit {rc.returncode}  {' '.join(cmd[1:])}", file=sys.stderr)
    if rc.returncode not in (0, 3):
        raise RuntimeError(f"exit {rc.returncode}: {' '.join(cmd)}\n{rc.stderr[-2000:]}")
    return wall


def montecarlo(isac: str, folder: Path, args: list[str], threads: int) -> dict:
    """`isac montecarlo --quiet --threads T --out folder` with `args`, and its summary.json. Run
    again unless the folder holds the summary of these same args (folder/study_args.json,
    written after the run; --threads is not part of it, the numbers do not depend on it). The
    stamp knows the arguments, not a scenario file's contents nor the isac binary: after
    changing either, use a fresh folder."""
    stamp, summary = folder / "study_args.json", folder / "summary.json"
    if not (summary.exists() and stamp.exists() and json.loads(stamp.read_text()) == args):
        stamp.unlink(missing_ok=True)  # a run that fails leaves no stamp over another's summary
        run_isac([isac, "montecarlo", "--quiet", "--threads", str(threads), "--out", str(folder),
                  *args])
        write_atomically(stamp, json.dumps(args))
    return json.loads(summary.read_text())


def write_atomically(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(path)


def write_docs_results(name: str, text: str) -> Path:
    """docs/results/<name>, whole or not at all."""
    path = ROOT / "docs" / "results" / name
    write_atomically(path, text)
    return path


def publish(lines: list[str], docs_name: str | None) -> int:
    """Prints a study's section and, when docs_name is given, writes it to docs/results/."""
    text = "\n".join(lines) + "\n"
    print(text)
    if docs_name:
        write_docs_results(docs_name, text)
    return 0


def energies_j(kilojoules: str) -> list[int]:
    """'10,20.5' (kJ, as the studies' --energies take them) -> [10000, 20500] (J)."""
    return [round(float(e) * 1000) for e in kilojoules.split(",")]


def add_study_options(ap, name: str, threads: int = 1, docs: bool = True) -> None:
    """The options every study takes: --threads, --out (results/<name>), --isac and, for a
    study with a docs/results/ section, --docs."""
    ap.add_argument("--threads", type=int, default=threads)
    ap.add_argument("--out", type=Path, default=ROOT / "results" / name)
    ap.add_argument("--isac", default=ISAC)
    if docs:
        ap.add_argument("--docs", action="store_true",
                        help=f"also write docs/results/{name}.md")
