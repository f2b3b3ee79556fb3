#!/usr/bin/env python3
"""Checks of the paired test of scripts/mission_fronts.py (no isac; about a second): the
sign-flip p-value against brute force over every sign pattern, its least values, its ties, the
signs of paired_test (more rate and less CRB favour the challenger), and the false-flag rate
of the one-sided test at PAIRED_P under a symmetric null. Exits 1 with the failed check named."""
from __future__ import annotations

import random
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))
import mission_fronts as mf  # noqa: E402

failures: list[str] = []


def check(ok: bool, what: str) -> None:
    if not ok:
        failures.append(what)


def brute(d: list[float]) -> float:
    floor = sum(d) - 1e-12 * sum(abs(v) for v in d)
    k = len(d)
    return sum(sum(-v if b >> i & 1 else v for i, v in enumerate(d)) >= floor
               for b in range(1 << k)) / (1 << k)


rnd = random.Random(3)
for k in (6, 7, 8, 11, 14):
    for _ in range(5):
        d = [rnd.gauss(0.4, 1.0) for _ in range(k)]
        check(abs(mf.sign_flip_p(d) - brute(d)) < 1e-15, f"sign_flip_p = brute force at k = {k}")
check(mf.sign_flip_p([1.0] * 8) == 2.0 ** -8, "all positive, k = 8: p = 2^-8")
check(mf.sign_flip_p([1.0] * 16) == 2.0 ** -16, "all positive, k = 16: p = 2^-16 (exact)")
check(mf.least_p(16) == 2.0 ** -16 and mf.least_p(30) == 1.0 / mf.FLIPS, "least_p")
check(mf.sign_flip_p([0.0] * 8) == 1.0, "all ties: p = 1")
check(mf.sign_flip_p([1e-13] * 8) == 2.0 ** -8, "a tiny scale is no tie")
check(mf.sign_flip_p([-1.0] * 8) == 1.0, "all negative: p = 1")


def row(rate: float, crb: float) -> dict:
    return {"rate_avg_bps": rate, "crb_m2": crb}


point = [row(6.0e6, 0.010 + 0.001 * i) for i in range(8)]
better = [row(6.1e6 + 1e3 * i, 0.009 + 0.001 * i) for i in range(8)]
t = mf.paired_test(better, point)
check(t is not None and t[0] == 2.0 ** -8 and t[1] == 2.0 ** -8, "a better design: least p")
check(t is not None and t[2] > 0 and t[3] > 0, "a better design: positive mean differences")
t = mf.paired_test(point, better)
check(t is not None and t[0] == 1.0 and t[1] == 1.0 and t[2] < 0 and t[3] < 0,
      "a worse design: p = 1, negative mean differences")
check(mf.paired_test([row(6e6, float("inf"))] + better[1:], point) is None,
      "a run without a CRB is not judged")

# The one-sided level under a symmetric null, k = 8: exactly 6 of 256 patterns reach p < 0.025
# (p in {1, ..., 6} / 256), so about 2.3% of draws flag; a 4000-draw estimate within 1.2-3.5%.
flags = sum(mf.sign_flip_p([rnd.gauss(0.0, 1.0) for _ in range(8)]) < mf.PAIRED_P
            for _ in range(4000))
check(0.012 < flags / 4000 < 0.035, f"false flags under the null: {flags / 4000:.4f}")

if failures:
    print("paired test checks FAILED:\n  " + "\n  ".join(failures))
    sys.exit(1)
print("paired test checks: all passed")
