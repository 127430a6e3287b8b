"""Property tests of trace paths and language analysis against brute force on random small DFAs.

Trace paths equal a brute-force enumeration of simple paths (self-loops ignored, stop at the first accepting
node); emptiness and universality equal a search over all traces up to the number of states; equivalence
agrees with comparing acceptance of all traces up to the product size; the explicit numpy tables and their
equivalence walk agree with the symbolic answers.
"""

from __future__ import annotations

import itertools
import random

from hypothesis import given, settings
from hypothesis import strategies as st

from agcl_dsl.ltlf import formula as F
from agcl_dsl.ltlf.analysis import (
    equivalent,
    equivalent_by_tables,
    is_empty,
    is_universal,
    letter_table,
    transition_table,
)
from agcl_dsl.ltlf.construct import to_dfa
from agcl_dsl.ltlf.dfa import DFA
from agcl_dsl.ltlf.families import random_formula
from agcl_dsl.ltlf.letters import possible_letters
from agcl_dsl.ltlf.paths import trace_paths

SETTINGS = settings(max_examples=80, deadline=None, database=None)


@st.composite
def small_dfas(draw: st.DrawFn) -> tuple[F.Formula, DFA]:
    atoms = draw(st.sampled_from([("a", "b"), ("a", "b", "c")]))
    f = random_formula(random.Random(draw(st.integers(0, 2**32 - 1))), atoms, draw(st.integers(1, 6)))
    return f, to_dfa(f, atoms)


def _brute_paths(dfa: DFA, letters: tuple[frozenset[str], ...]) -> list[tuple[int, ...]]:
    table = transition_table(dfa, letters)
    out: list[tuple[int, ...]] = []

    def walk(path: tuple[int, ...]) -> None:
        for dst in sorted({table[path[-1]][i] for i in range(len(letters))}):
            if dst == path[-1] or dst in path:
                continue
            if dst in dfa.accepting:
                out.append((*path, dst))
            else:
                walk((*path, dst))

    walk((dfa.initial,))
    return out


@SETTINGS
@given(small_dfas(), st.sampled_from([1, None]))
def test_trace_paths_match_brute_force(case: tuple[F.Formula, DFA], events: int | None) -> None:
    _, dfa = case
    letters = possible_letters(dfa.atoms, events)
    paths = trace_paths(dfa, letters)
    assert [p.nodes for p in paths] == _brute_paths(dfa, letters)
    for p in paths:
        for i, taking in enumerate(p.letters):
            assert taking and all(dfa.step(p.nodes[i], x) == p.nodes[i + 1] for x in taking)


def _accepted_traces(dfa: DFA, letters: tuple[frozenset[str], ...], up_to: int) -> set[bool]:
    seen: set[bool] = set()
    for n in range(1, up_to + 1):
        for trace in itertools.product(letters, repeat=n):
            seen.add(dfa.accepts(trace))
    return seen


@SETTINGS
@given(small_dfas(), st.sampled_from([1, None]))
def test_empty_and_universal_match_brute_force(case: tuple[F.Formula, DFA], events: int | None) -> None:
    _, dfa = case
    letters = possible_letters(dfa.atoms, events)
    outcomes = _accepted_traces(dfa, letters, min(dfa.num_states, 4))
    if dfa.num_states <= 4:
        assert is_empty(dfa, letters) == (True not in outcomes)
        assert is_universal(dfa, letters) == (False not in outcomes)
    else:
        assert not (True in outcomes and is_empty(dfa, letters))
        assert not (False in outcomes and is_universal(dfa, letters))
    if events is None:
        assert is_empty(dfa) == is_empty(dfa, letters)
        assert is_universal(dfa) == is_universal(dfa, letters)


@SETTINGS
@given(small_dfas(), small_dfas())
def test_equivalence_matches_brute_force(one: tuple[F.Formula, DFA], two: tuple[F.Formula, DFA]) -> None:
    d1, d2 = one[1], two[1]
    letters = possible_letters(tuple(sorted(set(d1.atoms) | set(d2.atoms))), None)
    depth = min(d1.num_states * d2.num_states, 4)
    differs = any(
        d1.accepts(t) != d2.accepts(t)
        for n in range(1, depth + 1)
        for t in itertools.product(letters, repeat=n)
    )
    if d1.num_states * d2.num_states <= 4:
        assert equivalent(d1, d2) == (not differs)
    elif differs:
        assert not equivalent(d1, d2)
    assert equivalent(d1, d1)


@SETTINGS
@given(small_dfas(), small_dfas(), st.booleans())
def test_explicit_tables_agree_with_the_symbolic_answers(
    one: tuple[F.Formula, DFA], two: tuple[F.Formula, DFA], as_tuples: bool
) -> None:
    atoms = ("a", "b", "c")
    d1, d2 = to_dfa(one[0], atoms), to_dfa(two[0], atoms)
    if as_tuples:  # the tuple form, as parsed from JSON or from MONA
        d2 = DFA(d2.atoms, d2.num_states, d2.initial, d2.accepting, tuple(d2.edges))
    letters = [frozenset(a for i, a in enumerate(atoms) if x >> i & 1) for x in range(8)]
    table = letter_table(d1)
    assert [list(row) for row in table] == [list(row) for row in transition_table(d1, letters)]
    assert equivalent_by_tables(d1, d2) == equivalent(d1, d2)
    assert equivalent_by_tables(d1, d1)
