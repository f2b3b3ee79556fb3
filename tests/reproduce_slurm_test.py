#!/usr/bin/env python3
"""Dry run of `scripts/reproduce.py --slurm` (no Slurm needed; ctest runs it).

A fake sbatch records its arguments and prints job ids; a fake isac records its argument
vector, except for `isac keys`, which it hands to the real isac (ISAC_BINARY, set by ctest; else
build/release/app/isac): reproduce takes every scenario value from `isac keys --json`. Checks: one job array per figure with as many tasks as the figure has isac commands,
merge jobs afterok on their array naming all n shards, the report job afterok on all of them,
the user's sbatch options passed as arguments (not written into a script), the generated
scripts valid bash, and an output path full of shell syntax reaching isac as one unchanged
argument (nothing in it executed).
"""
import json
import os
import shlex
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
REAL_ISAC = Path(os.environ.get("ISAC_BINARY", ROOT / "build/release/app/isac"))

FAKE_SBATCH = """#!/usr/bin/env python3
import json, os, sys
log = os.environ["FAKE_SBATCH_LOG"]
calls = json.load(open(log)) if os.path.exists(log) else []
calls.append(sys.argv[1:])
json.dump(calls, open(log, "w"))
print(f"{100 + len(calls)};cluster")
"""

FAKE_ISAC = """#!/bin/bash
[ "$*" = "--help" ] && exit 0
if [ "$1" = keys ]; then  # the scenario values: the real isac's
  exec "$REAL_ISAC" "$@"
fi
exec python3 -c '
import json, os, sys
with open(os.environ["FAKE_ISAC_LOG"], "a") as f:
    f.write(json.dumps(sys.argv[1:]) + "\\n")
sys.exit(3)  # solver failures: still a success for the job
' "$@"
"""


class ReproduceSlurmDryRun(unittest.TestCase):
    def setUp(self):
        self.assertTrue(REAL_ISAC.exists(), f"{REAL_ISAC} not built (set ISAC_BINARY)")
        self.tmp = Path(tempfile.mkdtemp(prefix="isac-slurm-dry-"))
        self.bin = self.tmp / "bin"
        self.bin.mkdir()
        for name, text in (("sbatch", FAKE_SBATCH), ("isac", FAKE_ISAC)):
            (self.bin / name).write_text(text)
            (self.bin / name).chmod(0o755)
        # An output folder whose name is shell syntax: must reach isac unchanged.
        self.out = self.tmp / "out dir $(touch INJECTED) `touch INJECTED2` 'q' \"d\" %a"
        self.env = dict(os.environ, FAKE_SBATCH_LOG=str(self.tmp / "sbatch.json"),
                        FAKE_ISAC_LOG=str(self.tmp / "isac.log"), REAL_ISAC=str(REAL_ISAC))

    def tearDown(self):
        subprocess.run(["rm", "-rf", str(self.tmp)])

    def reproduce(self, *args):
        cmd = [sys.executable, str(ROOT / "scripts/reproduce.py"), "--smoke", "--figures", "5,7",
               "--isac", str(self.bin / "isac"), "--out", str(self.out), "--slurm",
               "--sbatch", str(self.bin / "sbatch"), *args]
        p = subprocess.run(cmd, cwd=self.tmp, env=self.env, capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        self.assertTrue((self.tmp / "sbatch.json").exists(), p.stdout + p.stderr)
        return json.loads((self.tmp / "sbatch.json").read_text())

    def test_jobs_dependencies_and_quoting(self):
        calls = self.reproduce("--no-wait", "--partition=short; rm -rf /", "--time", "01:00:00")
        scripts = [Path(c[-1]).name for c in calls]
        self.assertEqual(scripts, ["fig5.sbatch", "fig5-merge.sbatch", "fig7.sbatch",
                                   "report.sbatch"])
        ids = {s: str(101 + i) for i, s in enumerate(scripts)}
        for c in calls:  # the user's options, as given, as arguments
            self.assertIn("--partition=short; rm -rf /", c)
            self.assertEqual(c[c.index("--time") + 1], "01:00:00")
            self.assertIn("--parsable", c)
        fig5, merge5, fig7, report = calls
        sdir = self.out / "slurm"
        # Fig. 5 (smoke): 2 sweeps x 2 methods x 3 values, one shard per point: 12 tasks.
        self.assertIn("--array=1-12", fig5)
        self.assertIn(f"--dependency=afterok:{ids['fig5.sbatch']}", merge5)
        self.assertIn("--kill-on-invalid-dep=yes", merge5)
        self.assertTrue(any(a.startswith("--array=1-") for a in fig7))
        self.assertFalse(any(a.startswith("--dependency") for a in fig7))
        self.assertIn("--dependency=afterok:" + ":".join(
            [ids["fig5.sbatch"], ids["fig5-merge.sbatch"], ids["fig7.sbatch"]]), report)
        self.assertNotIn("--wait", report)
        # '%' in the log path is escaped for Slurm's file-name patterns.
        self.assertIn("--output=" + str(sdir / "logs").replace("%", "%%") + "/fig5-%a.log", fig5)
        for s in scripts:
            text = (sdir / s).read_text()
            self.assertNotIn("rm -rf", text)  # sbatch options never reach the scripts
            self.assertEqual(subprocess.run(["bash", "-n", str(sdir / s)]).returncode, 0, s)
        merge_text = (sdir / "fig5-merge.sbatch").read_text()
        self.assertEqual(merge_text.count("\nrun "), 4)  # 2 sweeps x 2 methods
        self.assertIn(shlex.quote(str(self.out / "fig5/raw/sweep-a10-sca/sweep-shard-3-of-3.csv")),
                      merge_text)

        # Array task 2 of Fig. 5 runs its isac command with every argument intact.
        env = dict(self.env, SLURM_ARRAY_TASK_ID="2")
        p = subprocess.run(["bash", str(sdir / "fig5.sbatch")], cwd=self.tmp, env=env,
                           capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)  # exit 3 counts as success
        argv = [json.loads(l) for l in (self.tmp / "isac.log").read_text().splitlines()]
        self.assertEqual(len(argv), 1)
        self.assertEqual(argv[0][0], "sweep")
        self.assertEqual(argv[0][argv[0].index("--shard") + 1], "2/3")
        out = Path(argv[0][argv[0].index("--out") + 1])
        self.assertEqual(out.parent.parent.parent, self.out)
        self.assertFalse((self.tmp / "INJECTED").exists())
        self.assertFalse((self.tmp / "INJECTED2").exists())
        # An array index beyond the tasks fails.
        env["SLURM_ARRAY_TASK_ID"] = "13"
        bad = subprocess.run(["bash", str(sdir / "fig5.sbatch")], cwd=self.tmp, env=env,
                             capture_output=True, text=True)
        self.assertEqual(bad.returncode, 2)
        # The report job runs reproduce.py --report-only on the same settings.
        report_text = (sdir / "report.sbatch").read_text()
        self.assertIn("--report-only", report_text)
        self.assertIn(shlex.quote(str(self.out)), report_text)
        run = json.loads((self.out / "run.json").read_text())
        self.assertEqual((run["runs"], run["smoke"], run["figures"]), (3, True, [5, 7]))

    def test_waits_for_the_report_job_by_default(self):
        calls = self.reproduce()
        self.assertIn("--wait", calls[-1])
        self.assertTrue(all("--wait" not in c for c in calls[:-1]))

    def test_sbatch_options_need_slurm(self):
        p = subprocess.run([sys.executable, str(ROOT / "scripts/reproduce.py"), "--partition=x"],
                           capture_output=True, text=True)
        self.assertEqual(p.returncode, 2)
        self.assertIn("need --slurm", p.stderr)


if __name__ == "__main__":
    unittest.main()
