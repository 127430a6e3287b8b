"""Model pass: the objective's language must leave something to learn (E050–E052).

The objective is compiled to its minimal DFA (bounded by the default state limit) and checked over the letters
the environment can produce (with at most one event per step: ∅ and singletons). An objective that accepts no
trace (E050) or every trace (E051) has no curriculum to find; one that exceeds the state limit, or whose
guards exceed the cube budget that goes with it, is reported (E052) instead of hanging.
"""

from __future__ import annotations

from collections.abc import Iterator

from agcl_dsl.diagnostics import Diagnostic
from agcl_dsl.ltlf.analysis import is_empty, is_universal
from agcl_dsl.ltlf.construct import DEFAULT_STATE_LIMIT, StateLimitExceeded, to_dfa
from agcl_dsl.ltlf.letters import possible_letters
from agcl_dsl.model import Model


def check_objective_language(model: Model) -> Iterator[Diagnostic]:
    span = model.span("objective.formula")
    atoms = tuple(p.name for p in model.propositions)
    try:
        dfa = to_dfa(model.objective, atoms, DEFAULT_STATE_LIMIT)
    except StateLimitExceeded as e:
        yield Diagnostic(
            "E052",
            "error",
            (
                f"the objective's automaton exceeds {e.limit} states"
                if e.cubes is None
                else f"the objective's automaton needs {e.cubes:,} guard cubes, over the budget for"
                f" {e.limit} states"
            ),
            span,
            ("simplify the objective, or compile it with `agclc dfa FILE --state-limit N`",),
        )
        return
    letters = possible_letters(atoms, model.environment.events_per_step)
    per_step = model.environment.events_per_step
    where = "" if per_step is None else f" when at most {per_step} event happens per step"
    if is_empty(dfa):
        yield Diagnostic(
            "E050",
            "error",
            "no trace satisfies the objective: it is unsatisfiable",
            span,
            ("look for a requirement and its negation, e.g. `F p & G !p`",),
        )
    elif is_empty(dfa, letters):
        yield Diagnostic(
            "E050",
            "error",
            f"no trace satisfies the objective{where}",
            span,
            (
                "it needs several propositions in the same step; set `events_per_step = any;` in the"
                " environment block if the environment can report more than one event per step",
            ),
        )
    elif is_universal(dfa, letters):
        yield Diagnostic(
            "E051",
            "error",
            f"every trace satisfies the objective{where}: there is nothing to learn",
            span,
            ("an objective that always holds has no curriculum; check for a missing negation or a `true`",),
        )
