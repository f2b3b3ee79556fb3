#!/usr/bin/env python3
"""scripts/repro/isac.py against the real isac (ctest reproduce_isac_values; ISAC_BINARY, else
build/release/app/isac): the scenario values reproduce passes and compares are isac's reading
(the same scenario from "10" and "10.0", a bad key refused with isac's message), and the
expansion of a sweep's values that reproduce plans with is the one `isac sweep` writes into its
sweep.csv.
"""
import csv
import math
import os
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
REAL_ISAC = Path(os.environ.get("ISAC_BINARY", ROOT / "build/release/app/isac"))
sys.path.insert(0, str(ROOT / "scripts"))

from repro.isac import (Program, ScenarioRefused, json_number, number, sweep_values,  # noqa: E402
                        toml_literal, values_argument)


class IsacValues(unittest.TestCase):
    def setUp(self):
        self.assertTrue(REAL_ISAC.exists(), f"{REAL_ISAC} not built (set ISAC_BINARY)")
        self.isac = Program(REAL_ISAC)

    def test_the_scenario_is_isacs_reading(self):
        a = self.isac.scenario({"channel.a": toml_literal(10),
                                "design.scaling": toml_literal("reference")})
        b = self.isac.scenario({"channel.a": toml_literal(10.0), "design.scaling": "reference"})
        self.assertEqual(a, b)  # 10 and 10.0, quoted or not: one scenario
        self.assertEqual(a.text("channel.a"), "10")
        self.assertEqual(a.text("design.scaling"), '"reference"')
        self.assertEqual(a.value("design.scaling"), "reference")
        self.assertEqual(a.text("uav.base"), "[100, 100]")
        # Keys not assigned have isac's defaults: reproduce knows none itself.
        self.assertEqual(a.value("uav.energy_j"), 35000.0)
        self.assertEqual(a.value("design.eta"), 0.8)
        self.assertNotEqual(a, self.isac.scenario({"channel.a": "50"}))
        point = self.isac.scenario({"uav.base": toml_literal([50, 60.5])})
        self.assertEqual(point.text("uav.base"), "[50, 60.5]")

    def test_bad_keys_and_values_are_refused_with_isacs_message(self):
        with self.assertRaises(ScenarioRefused) as e:
            self.isac.scenario({"energy_j": "1"})
        self.assertIn("did you mean 'uav.energy_j'", str(e.exception))
        with self.assertRaises(ScenarioRefused) as e:
            self.isac.scenario({"design.eta": toml_literal(1.5)})
        self.assertIn("design.eta", str(e.exception))
        with self.assertRaises(ScenarioRefused):
            self.isac.scenario({"uav.energy_j": toml_literal("much")})

    def test_sweep_values_are_the_values_isac_sweep_writes(self):
        cases = [("design.eta", "0:1:0.1"), ("design.eta", "0,0.25,0.5,1"),
                 ("design.eta", "0.05:0.95:0.15"), ("design.eta", [0, 0.25, 1]),
                 ("uav.energy_j", "10000:40000:5000"), ("uav.energy_j", "1e4:1.2e4:666.6")]
        with tempfile.TemporaryDirectory() as tmp:
            for i, (key, spec) in enumerate(cases):
                with self.subTest(spec=spec):
                    out = Path(tmp) / str(i)
                    subprocess.run([str(REAL_ISAC), "sweep", "--key", key,
                                    "--values", values_argument(spec), "--approaches",
                                    "straight", "--runs", "1", "--threads", "1", "--quiet",
                                    "--set", "uav.energy_j=6000", "--out", str(out)],
                                   check=True, stdout=subprocess.DEVNULL)
                    with open(out / "sweep.csv") as f:
                        written = [r["value"] for r in csv.DictReader(f)]
                    self.assertEqual(sweep_values(spec), written)

    def test_numbers_as_isac_writes_them(self):
        self.assertEqual(number("1.5e-07"), 1.5e-07)
        self.assertEqual(number("inf"), math.inf)
        self.assertEqual(number("-inf"), -math.inf)
        self.assertTrue(math.isnan(number("nan")))
        self.assertEqual(json_number(None), math.inf)
        self.assertEqual(json_number(3), 3.0)


if __name__ == "__main__":
    unittest.main()
