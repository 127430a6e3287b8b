"""`agcl bench`: an experiment (examples/experiments/<name>.toml) run as (task, method, seed) jobs, fairly and
resumably, and reported as results.json, table.md, curves.png and survival.png.

experiment.py  the toml file → Experiment
plans.py       one plan per AGCL variant of each task's .agcl file; the job list
pool.py        jobs in this process, a spawn process pool or Ray
runner.py      checks, resume, running the jobs, per-run result.json
survival.py    Kaplan–Meier median and CI, log-rank test, IQM and probability of improvement (bootstrap CIs)
report.py      per-cell statistics and comparisons, table.md, results.json, curves.png, survival.png (pure
               functions of the runs)
display.py     the rich progress display
"""
