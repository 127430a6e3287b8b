"""`agcl bench`: an experiment (examples/experiments/<name>.toml) run as (task, method, seed) jobs, fairly and
resumably (in the worker pool, `runtime.pool`), and reported as results.json, table.md, curves.png and
survival.png.

Not to be confused with the repository's top-level bench/: those are side-by-side benchmark scripts of the
implementation itself (speed, compile times, ceilings; `make bench`, docs/BENCHMARKS.md); this package is the
`agcl bench` command, which compares learning methods on an experiment. It sits in agcl/, above the solver and
the runtime, because it drives both: it compiles each task's plans through the solver's API and trains them
through the runtime.

command.py     the subcommand's arguments and handler (added to `agcl` by agcl.cli)
experiment.py  the toml file → Experiment
plans.py       one plan per AGCL variant of each task's .agcl file (the solver's API); the job list
runner.py      checks, resume, running the jobs, per-run result.json
survival.py    Kaplan–Meier median and CI, log-rank test, IQM and probability of improvement (bootstrap CIs)
report.py      per-cell statistics and comparisons, table.md, results.json, curves.png, survival.png (pure
               functions of the runs)
display.py     the rich progress display
"""
