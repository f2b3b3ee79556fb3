"""Paths, the figure lists and the small numeric helpers every job of the reproduction shares."""
from __future__ import annotations

import math
import statistics
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent.parent
EXPERIMENTS = ROOT / "experiments"
ALL_FIGURES = [4, 5, 6, 7, 8, 9]
# Fig. 5 may reuse Fig. 6's sensing-only rows, so 6 runs first when both are asked for.
ORDER = [4, 6, 5, 7, 8, 9]
SMOKE_RUNS = 3


def ratio(a, b) -> float:
    if b == 0 or not math.isfinite(b) or not math.isfinite(a):
        return math.inf if (math.isinf(a) and math.isfinite(b)) else math.nan
    return a / b


def median(xs):
    xs = [x for x in xs if not math.isnan(x)]
    return statistics.median(xs) if xs else math.nan
