"""LTLf → minimal, complete DFA over symbolic guards, with canonical state numbering.

Pipeline: formula progression over obligation-DNF states with transitions in a shared decision diagram
(`progression`), Moore minimisation over those symbolic transitions (`minimise`), guard extraction and
simplification (`guards`), then canonical renumbering: 0 is the initial state, the others in
breadth-first order, where each state's successors are taken in the order of the first letter reaching
them (letters compared as bit vectors over `atoms`, false before true). The numbering thus depends only
on the language and `atoms`.

The empty trace is outside the semantics: a DFA's initial state is accepting only when it is equivalent,
on non-empty traces, to an accepting state it was merged with (docs/dfa.md).
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager
from operator import itemgetter
from typing import NoReturn

from agcl_dsl.ltlf.dfa import DFA, Edge
from agcl_dsl.ltlf.formula import Formula
from agcl_dsl.ltlf.formula import atoms as formula_atoms
from agcl_dsl.ltlf.guards import edge_guards
from agcl_dsl.ltlf.minimise import Quotient, minimise
from agcl_dsl.ltlf.progression import explore

DEFAULT_STATE_LIMIT = 10_000


class StateLimitExceeded(Exception):
    """The construction needed more states than allowed (counted before minimisation).

    `reached` is the number of states found when it stopped; it is at most `limit` when the decision diagram
    behind the states outgrew its budget (200 nodes per allowed state) first.
    """

    def __init__(self, limit: int, reached: int) -> None:
        self.limit = limit
        self.reached = reached
        where = (
            f"stopped at {reached}"
            if reached > limit
            else f"its transition diagram outgrew the budget for {limit} states after {reached}"
        )
        super().__init__(
            f"the LTLf objective needs more than {limit} automaton states to compile ({where}); "
            f"simplify the objective or raise the limit (state_limit=..., or `--state-limit N`)"
        )


def _alphabet(formula: Formula, atoms: tuple[str, ...] | None) -> tuple[str, ...]:
    used = formula_atoms(formula)
    if atoms is None:
        return tuple(sorted(used))
    if len(set(atoms)) != len(atoms):
        raise ValueError(f"duplicate atoms in the alphabet: {list(atoms)}")
    missing = sorted(used - set(atoms))
    if missing:
        raise ValueError(f"the formula uses atoms outside the alphabet: {missing}")
    return tuple(atoms)


def _numbered(q: Quotient, atoms: tuple[str, ...]) -> DFA:
    guards = {}
    number = {q.initial: 0}
    order = [q.initial]
    i = 0
    while i < len(order):
        c = order[i]
        guards[c] = edge_guards(q.diagram, q.roots[c], atoms)
        for dst, _ in guards[c]:
            if dst not in number:
                number[dst] = len(order)
                order.append(dst)
        i += 1
    edges: list[Edge] = []
    for c in order:
        src = number[c]
        pairs = [(number[dst], g) for dst, g in guards[c]]
        pairs.sort(key=itemgetter(0))
        edges.extend([Edge(src, d, g) for d, g in pairs])
    return DFA(
        atoms=atoms,
        num_states=len(order),
        initial=0,
        accepting=frozenset(number[c] for c in order if q.accepting[c]),
        edges=tuple(edges),
    )


def to_dfa(
    formula: Formula, atoms: tuple[str, ...] | None = None, state_limit: int = DEFAULT_STATE_LIMIT
) -> DFA:
    """The minimal complete DFA of `formula` over 2^atoms (default atoms: the formula's, sorted)."""
    alphabet = _alphabet(formula, atoms)

    def stop(reached: int) -> NoReturn:
        raise StateLimitExceeded(state_limit, reached)

    with _without_cycle_collection():
        return _numbered(minimise(explore(formula, alphabet, state_limit, stop)), alphabet)


@contextmanager
def _without_cycle_collection() -> Iterator[None]:
    """Pause Python's cyclic garbage collector while the (acyclic) tables and edge lists are built.

    The construction allocates hundreds of thousands of small tuples on large DFAs; the collector would
    rescan them repeatedly for cycles that cannot exist (memory is still freed by reference counting).
    """
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()
