"""Pass: propositions as events (E030, E031, E033).

A proposition may not touch a distractor class (distractors are what the agent must learn to ignore);
`name = collect cls;` needs `cls` to have `env` and `inv` parameters; two propositions may not share an event.
"""

from __future__ import annotations

from collections.abc import Iterator

from agcl_dsl import ast
from agcl_dsl.checks.context import Context, all_props, error
from agcl_dsl.diagnostics import Diagnostic

COLLECT_PARAMS = ("env", "inv")


def event_name(prop: ast.PropDecl) -> str:
    return f"collect {prop.cls.text}" if isinstance(prop, ast.CollectProp) else prop.event.value


def check_propositions(ctx: Context) -> Iterator[Diagnostic]:
    events: dict[str, ast.PropDecl] = {}
    for prop in all_props(ctx.doc):
        yield from _distractors(ctx, prop)
        if isinstance(prop, ast.CollectProp):
            yield from _collect(ctx, prop)
        event = event_name(prop)
        first = events.setdefault(event, prop)
        if first is not prop and first.name.text != prop.name.text:
            yield error(
                "E033",
                f"propositions '{first.name.text}' and '{prop.name.text}' share the event \"{event}\"",
                prop,
                "each proposition is its own event; give this one another event name",
            )


def _distractors(ctx: Context, prop: ast.PropDecl) -> Iterator[Diagnostic]:
    if isinstance(prop, ast.CollectProp):
        names = [prop.cls]
    else:
        names = [item.ref.cls for item in prop.requires + prop.effects]
    for name in names:
        c = ctx.classes.get(name.text)
        if c is not None and c.distractor:
            yield error(
                "E030",
                f"proposition '{prop.name.text}' refers to distractor class '{name.text}'",
                name,
                "a distractor must not affect the objective; drop `distractor`, or this reference",
            )


def _collect(ctx: Context, prop: ast.CollectProp) -> Iterator[Diagnostic]:
    c = ctx.classes.get(prop.cls.text)
    if c is None:
        return
    have = {p.name.text for p in c.params}
    lacking = [n for n in COLLECT_PARAMS if n not in have]
    if lacking:
        yield error(
            "E031",
            f"`collect {prop.cls.text}` needs class '{prop.cls.text}' to have parameters env and inv "
            f"(missing: {', '.join(lacking)})",
            prop.cls,
            "declare `env: int in [...]; inv: int in [...];`, or write the event out with requires/effect",
        )
