"""Pass: every required section appears exactly once, optional ones at most once (E016, E017)."""

from __future__ import annotations

from collections.abc import Iterator

from agcl_dsl import ast
from agcl_dsl.checks.context import Context, error
from agcl_dsl.diagnostics import Diagnostic

REQUIRED = (ast.Oomdp, ast.Propositions, ast.Objective, ast.Target, ast.Environment)


def check_sections(ctx: Context) -> Iterator[Diagnostic]:
    for kind, name in ast.SECTION_NAMES.items():
        found = ctx.sections(kind)
        for extra in found[1:]:
            yield error(
                "E016",
                f"duplicate '{name}' section",
                extra,
                f"the first '{name}' section is at line {found[0].span.line}; merge the two",
            )
        if not found and kind in REQUIRED:
            yield error(
                "E017",
                f"missing '{name}' section",
                ctx.doc.header,
                f"every task needs one '{name}' section; see docs/language.md",
            )
