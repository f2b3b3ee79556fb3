"""The isac program as the one reader and writer of scenario values and results.

Scenario values. Every value that reproduce passes to isac, compares or needs goes through
`isac keys --json --set key=value ...` (docs/CLI.md "isac keys"): isac reads the assignments
with its own TOML parser and the rules of its one key table (problems/scenario/scenario_io.cpp), refuses
an unknown key or a bad value with its own message (here at planning, before any command runs),
and returns every key's value in the resulting scenario, as TOML text (what --set takes) and as
JSON. So reproduce
  - writes the value of every --set, --eta and --n argument in isac's text (Scenario.text), never
    in a formatting of its own;
  - compares configurations (may Fig. 5 reuse Fig. 6's rows?) on the scenarios isac read,
    every key included, not on the text of the overrides;
  - reads a command's energy and eta (its cost estimate) from that scenario (Scenario.value), so
    it knows no key default.
What is left to Python: one TOML literal per value of experiments/figN.toml as tomllib read it
(toml_literal: an int, float, string or list, written as TOML writes it; isac parses it), and the
expansion of a sweep's `first:last:step` into its values (sweep_values, the rule of docs/CLI.md),
which isac exposes nowhere. `isac sweep` gets the spec as written and expands it itself; collect
checks that its sweep.csv lists the planned values.

Results. isac writes CSV numbers as fmt/printf does, a non-finite one as inf, -inf or nan, all of
which Python's float() reads (number); its JSON writes null for a non-finite number (an infinite
CRB: json_number reads it as inf).
"""
from __future__ import annotations

import json
import math
import subprocess
from pathlib import Path

from .common import ROOT
from .run import CommandFailed


class ScenarioRefused(CommandFailed):
    """isac refused a figure's scenario (an unknown key, a bad value): its message."""


def toml_literal(v) -> str:
    """A value of experiments/figN.toml (as tomllib read it) as a TOML literal, for isac to
    parse: a bool, int or float as TOML writes it, a string quoted (JSON's escapes are TOML's),
    a list as an array."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_literal(x) for x in v) + "]"
    raise ValueError(f"cannot pass {v!r} as a scenario value")


def sweep_values(spec) -> list[str]:
    """The values of a sweep (a TOML list, `a,b,c` or `first:last:step`) as TOML texts, by the
    rule of `isac sweep --values` (docs/CLI.md): the items of a list as written; a range first +
    i step up to last inclusive, with 12 significant digits."""
    if isinstance(spec, list):
        return [toml_literal(v) for v in spec]
    text = str(spec)
    if text.count(":") == 2:
        first, last, step = (float(p) for p in text.split(":"))
        count = math.floor((last - first) / step + 1e-9) + 1
        return [f"{first + i * step:.12g}" for i in range(count)]
    return [p for p in text.split(",") if p]


def values_argument(spec) -> str:
    """`isac sweep --values` for a sweep's spec: the text as written (isac expands a range
    itself), a list as its items."""
    return ",".join(sweep_values(spec)) if isinstance(spec, list) else str(spec)


def number(text: str) -> float:
    """A number isac wrote (a CSV cell, a value's TOML text): inf, -inf and nan included."""
    return float(text)


def json_number(v) -> float:
    """A number of isac's JSON: null is a non-finite one, here an infinite CRB."""
    return math.inf if v is None else float(v)


class Scenario:
    """A scenario as isac read it: every key in use, with its TOML text and JSON value."""

    def __init__(self, values: dict):
        self._values = values

    def text(self, key: str) -> str:
        return self._values[key]["text"]

    def value(self, key: str):
        return self._values[key]["value"]

    def __eq__(self, other) -> bool:
        return isinstance(other, Scenario) and self._values == other._values


class Program:
    """The isac program of a run (its private copy in DIR/bin)."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self._scenarios: dict[tuple, Scenario] = {}

    def scenario(self, assignments: dict[str, str]) -> Scenario:
        """The default scenario with `key=TOML text` assignments applied in order, as isac reads
        and checks it (cached)."""
        key = tuple(assignments.items())
        if key not in self._scenarios:
            cmd = [str(self.path), "keys", "--json"]
            for k, v in assignments.items():
                cmd += ["--set", f"{k}={v}"]
            p = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
            if p.returncode != 0:
                old = " (an isac older than `isac keys --json`: rebuild it)" if (
                    "not expected" in p.stderr and "--json" in p.stderr) else ""
                raise ScenarioRefused(f"{' '.join(cmd)} exited with {p.returncode}: "
                                      f"{p.stderr.strip()}{old}")
            self._scenarios[key] = Scenario(json.loads(p.stdout)["values"])
        return self._scenarios[key]
