"""The reproduction of the paper's evaluation (scripts/reproduce.py), one module per job:

    plan.py         experiments/figN.toml -> the isac commands of a figure (run.Task each)
    run.py          running them here, at most --jobs at a time; their times; the load
    collect.py      their outputs (sweep.csv, result.json) -> the figure's rows and CSVs
    claims.py       the thresholds T, the verdicts, Fig. 4 and the MSE/CRB summary;
    claims_energy.py  Figs. 5 and 6;  claims_paths.py  Figs. 7, 8 and 9
    plot.py         the PNGs (gnuplot)
    report.py       RESULTS.md (and docs/RESULTS.md)
    main.py         the command line and the order of the jobs
    isac.py         the isac program as the one reader and writer of values: every scenario
                    value through `isac keys --json`, isac's number formats read back
    common.py, tables.py   paths and numeric helpers; Markdown numbers and tables

scripts/reproduce_slurm.py submits the planned commands to Slurm instead of run.py.
"""
