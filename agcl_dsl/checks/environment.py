"""Pass: the environment id is one the runtime knows (W002; a warning, the runtime may register more)."""

from __future__ import annotations

from collections.abc import Iterator

from agcl_dsl import ast
from agcl_dsl.checks.context import Context, did_you_mean, warning
from agcl_dsl.diagnostics import Diagnostic
from agcl_dsl.environments import KNOWN_ENVIRONMENTS


def check_environment(ctx: Context) -> Iterator[Diagnostic]:
    for env in ctx.sections(ast.Environment):
        if env.id.value not in KNOWN_ENVIRONMENTS:
            yield warning(
                "W002",
                f'unknown environment "{env.id.value}"',
                env.id,
                *did_you_mean(env.id.value, KNOWN_ENVIRONMENTS),
                f"known environments: {', '.join(KNOWN_ENVIRONMENTS)}",
            )
