"""Drawings of a compiled plan: Graphviz DOT of the DFA and the curriculum DAG side by side, and SVG
through the `dot` program (Graphviz, a Debian package). Without it `plan_svg` raises `MissingDependency` (a
user error, exit 2); `dot` failing on our own DOT text is a bug (`RenderError`)."""

from __future__ import annotations

import shutil
import subprocess

from agcl_dsl.clitools import MissingDependency
from agcl_dsl.ltlf.render import dot_quote, dot_states
from agcl_dsl.plan import Plan


def plan_dot(plan: Plan) -> str:
    dfa = plan.dfa
    lines = [
        "digraph plan {",
        '  fontname="Helvetica"; node [fontname="Helvetica"]; edge [fontname="Helvetica"];',
    ]
    lines += [
        "  subgraph cluster_dfa {",
        '    label="DFA of the objective"; rankdir=LR;',
        *dot_states(dfa, prefix="q", indent="    "),
        "  }",
    ]
    lines += [
        "  subgraph cluster_curriculum {",
        f"    label={dot_quote(plan.curriculum.kind + ' curriculum')};",
    ]
    for v in plan.curriculum.vertices:
        values = "\\n".join(f"{k}={x:g}" for k, x in v.initial)
        label = f"{v.id} (node {v.dfa_node})\\n{values}\\nsim_t {v.sim_t:.3f}, sim_g {v.sim_g:.3f}"
        style = ", style=bold" if v.is_target else ""
        lines.append(f'    {dot_quote("v_" + v.id)} [shape=box, label="{label}"{style}];')
    for e in plan.curriculum.edges:
        label = f"J {e.jump:.3f}\\nβ {e.beta:.2f}"
        lines.append(f'    {dot_quote("v_" + e.src)} -> {dot_quote("v_" + e.dst)} [label="{label}"];')
    lines += ["  }", "}"]
    return "\n".join(lines) + "\n"


class RenderError(RuntimeError):
    """Graphviz failed on the DOT text (a bug)."""


GRAPHVIZ_HINT = "install Graphviz (Debian: apt-get install graphviz), or draw `--emit dot` with `dot -Tsvg`"


def graphviz_program() -> str:
    """The path of Graphviz's `dot`; MissingDependency when it is not installed."""
    exe = shutil.which("dot")
    if exe is None:
        raise MissingDependency(
            "SVG output needs Graphviz's `dot` program, which is not installed",
            path="--emit svg",
            hints=(GRAPHVIZ_HINT,),
        )
    return exe


def plan_svg(plan: Plan) -> str:
    exe = graphviz_program()
    run = subprocess.run([exe, "-Tsvg"], input=plan_dot(plan), capture_output=True, text=True, check=False)
    if run.returncode != 0:
        raise RenderError(f"dot failed: {run.stderr.strip()}")
    return run.stdout
