"""`agcl`: the command that trains DQN agents through compiled plans, assembled from its subcommands.

    agcl run plan.json --out DIR ...          the runtime's (`runtime.cli`)
    agcl render plan.json --run DIR ...       the runtime's (`runtime.cli`)
    agcl bench EXPERIMENT ...                 compile and run an experiment's methods (`agcl.bench.command`)

Each subcommand's parser carries its handler (`run`) and how to continue after Ctrl-C (`how_to_continue`);
the exit codes and their mapping are `agcl_dsl.clitools`'s, shared with `agclc`.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from agcl.bench.command import add_command as add_bench
from agcl_dsl.clitools import add_common_arguments, run_command
from runtime.cli import add_commands as add_runtime_commands


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="agcl", description="Train DQN agents through a compiled AGCL plan."
    )
    add_common_arguments(parser)
    sub = parser.add_subparsers(dest="command", required=True)
    add_runtime_commands(sub)
    add_bench(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    return run_command("agcl", _parser(), argv, interrupted=_how_to_continue)


def _how_to_continue(args: argparse.Namespace) -> str:
    """The Ctrl-C hint of the subcommand that ran (none for one that keeps nothing to continue)."""
    hint = getattr(args, "how_to_continue", None)
    return hint(args) if hint is not None else ""


if __name__ == "__main__":
    sys.exit(main())
