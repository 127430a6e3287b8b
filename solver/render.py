"""Drawings of a compiled plan: Graphviz DOT of the DFA and the curriculum DAG side by side, and SVG
through the `dot` program (Graphviz, a Debian package)."""

from __future__ import annotations

import shutil
import subprocess

from agcl_dsl.ltlf.render import guard_text
from solver.plan import Plan


def _q(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def plan_dot(plan: Plan) -> str:
    dfa = plan.dfa
    lines = [
        "digraph plan {",
        '  fontname="Helvetica"; node [fontname="Helvetica"]; edge [fontname="Helvetica"];',
    ]
    lines += [
        "  subgraph cluster_dfa {",
        '    label="DFA of the objective"; rankdir=LR;',
        "    q_start [shape=point];",
    ]
    for s in range(dfa.num_states):
        shape = "doublecircle" if s in dfa.accepting else "circle"
        lines.append(f"    q{s} [shape={shape}, label={_q(str(s))}];")
    lines.append(f"    q_start -> q{dfa.initial};")
    for e in dfa.edges:
        lines.append(f"    q{e.src} -> q{e.dst} [label={_q(guard_text(e.guard))}];")
    lines.append("  }")
    lines += ["  subgraph cluster_curriculum {", f"    label={_q(plan.curriculum.kind + ' curriculum')};"]
    for v in plan.curriculum.vertices:
        values = "\\n".join(f"{k}={x:g}" for k, x in v.initial)
        label = f"{v.id} (node {v.dfa_node})\\n{values}\\nsim_t {v.sim_t:.3f}, sim_g {v.sim_g:.3f}"
        style = ", style=bold" if v.is_target else ""
        lines.append(f'    {_q("v_" + v.id)} [shape=box, label="{label}"{style}];')
    for e in plan.curriculum.edges:
        label = f"J {e.jump:.3f}\\nβ {e.beta:.2f}"
        lines.append(f'    {_q("v_" + e.src)} -> {_q("v_" + e.dst)} [label="{label}"];')
    lines += ["  }", "}"]
    return "\n".join(lines) + "\n"


class RenderError(RuntimeError):
    """Graphviz is missing or failed."""


def plan_svg(plan: Plan) -> str:
    exe = shutil.which("dot")
    if exe is None:
        raise RenderError(
            "SVG output needs Graphviz's `dot` (Debian: apt-get install graphviz); --emit dot works"
        )
    run = subprocess.run([exe, "-Tsvg"], input=plan_dot(plan), capture_output=True, text=True, check=False)
    if run.returncode != 0:
        raise RenderError(f"dot failed: {run.stderr.strip()}")
    return run.stdout
