"""Printable forms of a DFA: JSON (the form plan.json embeds), Graphviz dot, and plain text."""

from __future__ import annotations

import json
from typing import Literal

from agcl_dsl.ltlf.dfa import DFA, Guard

Format = Literal["dot", "json", "text"]


def guard_text(guard: Guard) -> str:
    """A readable guard: `tree & !rock | pogo`; `true` and `false` for the constant guards."""
    if not guard:
        return "false"
    return " | ".join(" & ".join(a if p else f"!{a}" for a, p in cube) or "true" for cube in guard)


def dot_quote(text: str) -> str:
    """A Graphviz double-quoted string."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def dot_states(dfa: DFA, prefix: str = "", indent: str = "  ") -> list[str]:
    """The DOT statements of the DFA's states and edges (node ids `prefix + state`, a point for the start);
    shared by `agclc dfa --format dot` and the plan drawing."""
    lines = [f"{indent}{prefix}start [shape=point];"]
    for s in range(dfa.num_states):
        shape = "doublecircle" if s in dfa.accepting else "circle"
        lines.append(f"{indent}{prefix}{s} [shape={shape}, label={dot_quote(str(s))}];")
    lines.append(f"{indent}{prefix}start -> {prefix}{dfa.initial};")
    lines += [
        f"{indent}{prefix}{e.src} -> {prefix}{e.dst} [label={dot_quote(guard_text(e.guard))}];"
        for e in dfa.edges
    ]
    return lines


def _dot(dfa: DFA) -> str:
    head = ["digraph dfa {", "  rankdir=LR;", '  node [shape=circle, fontname="Helvetica"];']
    return "\n".join([*head, *dot_states(dfa), "}"]) + "\n"


def _text(dfa: DFA) -> str:
    lines = [
        f"atoms: {', '.join(dfa.atoms) or '(none)'}",
        f"states: {dfa.num_states}",
        f"initial: {dfa.initial}",
        f"accepting: {', '.join(map(str, sorted(dfa.accepting))) or '(none)'}",
        "edges:",
    ]
    lines.extend(f"  {e.src} -> {e.dst}: {guard_text(e.guard)}" for e in dfa.edges)
    return "\n".join(lines) + "\n"


def render_dfa(dfa: DFA, fmt: Format) -> str:
    if fmt == "json":
        return json.dumps(dfa.to_json(), sort_keys=True, indent=2) + "\n"
    if fmt == "dot":
        return _dot(dfa)
    if fmt == "text":
        return _text(dfa)
    raise ValueError(f"unknown DFA format {fmt!r}: choose dot, json or text")
