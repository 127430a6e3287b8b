"""agcl.cli: the `agcl` command assembled from the runtime's `run` and `render` and `agcl bench`, each
with its handler and its Ctrl-C hint."""

from __future__ import annotations

from pathlib import Path

from agcl.cli import _how_to_continue, _parser


def test_the_command_has_the_runtime_s_subcommands_and_bench():
    parser = _parser()
    run = parser.parse_args(["run", "plan.json", "--out", "out"])
    render = parser.parse_args(["render", "plan.json", "--run", "out"])
    bench = parser.parse_args(["bench", "gridworld"])
    assert run.run.__module__ == render.run.__module__ == "runtime.cli"
    assert bench.run.__module__ == "agcl.bench.command"
    assert _how_to_continue(run) == f"continue with `agcl run plan.json --resume {Path('out')}`"
    assert _how_to_continue(bench) == "rerun the same command to continue (finished runs are kept)"
    assert _how_to_continue(render) == ""  # nothing to continue
