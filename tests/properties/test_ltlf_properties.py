"""Property tests of the LTLf compiler on random formulas over 2–4 atoms and random traces up to length 8.

Acceptance agrees with the direct semantics; minimisation keeps the language (against the unminimised
progression automaton); the DFA is minimal (a brute-force partition refinement over explicit letters finds no
two equivalent states); guards are complete and deterministic; output is canonical (same formula, or the
same formula with commuted operands, gives the same numbered DFA).
"""

from __future__ import annotations

import dataclasses
import itertools
import random

from hypothesis import given, settings
from hypothesis import strategies as st

from agcl_dsl.ltlf import formula as F
from agcl_dsl.ltlf.analysis import equivalent
from agcl_dsl.ltlf.construct import to_dfa
from agcl_dsl.ltlf.dfa import DFA, guard_holds
from agcl_dsl.ltlf.families import random_formula
from agcl_dsl.ltlf.letters import possible_letters
from agcl_dsl.ltlf.progression import explore
from agcl_dsl.ltlf.semantics import holds

ATOM_SETS = [("a", "b"), ("a", "b", "c"), ("a", "b", "c", "d")]
SETTINGS = settings(max_examples=200, deadline=None, database=None)


@st.composite
def formulas(draw: st.DrawFn) -> tuple[F.Formula, tuple[str, ...]]:
    atoms = draw(st.sampled_from(ATOM_SETS))
    seed = draw(st.integers(0, 2**32 - 1))
    size = draw(st.integers(1, 9))
    return random_formula(random.Random(seed), atoms, size), atoms


def traces(atoms: tuple[str, ...]) -> st.SearchStrategy[list[frozenset[str]]]:
    letter = st.frozensets(st.sampled_from(atoms))
    return st.lists(letter, min_size=1, max_size=8)


@SETTINGS
@given(formulas(), st.data())
def test_acceptance_matches_semantics(case: tuple[F.Formula, tuple[str, ...]], data: st.DataObject) -> None:
    f, atoms = case
    dfa = to_dfa(f, atoms)
    for _ in range(20):
        trace = data.draw(traces(atoms))
        assert dfa.accepts(trace) == holds(f, trace), (f, trace)


def _run_unminimised(f: F.Formula, atoms: tuple[str, ...], trace: list[frozenset[str]]) -> bool:
    def stop(reached: int) -> None:
        raise AssertionError(reached)

    ex = explore(f, atoms, 10_000, stop)
    state = 0
    for letter in trace:
        leaf = ex.diagram.evaluate(ex.roots[state], [a in letter for a in atoms])
        state = ex.state_of_leaf[leaf]
    return ex.accepting[state]


@SETTINGS
@given(formulas())
def test_minimisation_keeps_language(case: tuple[F.Formula, tuple[str, ...]]) -> None:
    f, atoms = case
    dfa = to_dfa(f, atoms)
    letters = possible_letters(atoms[:3], None)
    for n in range(1, 4):
        for trace in itertools.product(letters, repeat=n):
            assert dfa.accepts(trace) == _run_unminimised(f, atoms, list(trace)), (f, trace)


def _brute_force_classes(dfa: DFA, letters: tuple[frozenset[str], ...]) -> list[int]:
    """Naive Moore refinement over explicit letters; the class of each state."""
    table = [[dfa.step(s, x) for x in letters] for s in range(dfa.num_states)]
    cls = [int(s in dfa.accepting) for s in range(dfa.num_states)]
    while True:
        sigs = [(cls[s], tuple(cls[d] for d in table[s])) for s in range(dfa.num_states)]
        ids: dict = {}
        new = [ids.setdefault(sig, len(ids)) for sig in sigs]
        if len(ids) == len(set(cls)):
            return new
        cls = new


@SETTINGS
@given(formulas())
def test_dfa_is_minimal_complete_and_reachable(case: tuple[F.Formula, tuple[str, ...]]) -> None:
    f, atoms = case
    dfa = to_dfa(f, atoms)
    letters = possible_letters(atoms, None)
    for s in range(dfa.num_states):
        for x in letters:
            assert sum(guard_holds(e.guard, x) for e in dfa.out_edges(s)) == 1
    reached = {dfa.initial}
    frontier = [dfa.initial]
    while frontier:
        for e in dfa.out_edges(frontier.pop()):
            if e.dst not in reached:
                reached.add(e.dst)
                frontier.append(e.dst)
    assert reached == set(range(dfa.num_states))
    cls = _brute_force_classes(dfa, letters)
    entered = {e.dst for e in dfa.edges}
    others = [s for s in range(dfa.num_states) if s in entered]
    assert len({cls[s] for s in others}) == len(others)
    if dfa.initial not in entered:
        # the initial state's own acceptance concerns only the empty trace: it must still differ from every
        # other state on some non-empty trace, i.e. in the class of some successor
        init_moves = tuple(cls[dfa.step(dfa.initial, x)] for x in letters)
        assert all(tuple(cls[dfa.step(s, x)] for x in letters) != init_moves for s in others)


def _commuted(f: F.Formula) -> F.Formula:
    """The same formula with the operands of every `and`/`or`/`iff` swapped."""
    match f:
        case F.And(left, right) | F.Or(left, right) | F.Iff(left, right):
            return type(f)(_commuted(right), _commuted(left))
    fields = {field.name: getattr(f, field.name) for field in dataclasses.fields(f)}
    return type(f)(**{k: _commuted(v) if isinstance(v, F.Formula) else v for k, v in fields.items()})


@SETTINGS
@given(formulas())
def test_canonical_numbering(case: tuple[F.Formula, tuple[str, ...]]) -> None:
    f, atoms = case
    dfa = to_dfa(f, atoms)
    assert to_dfa(f, atoms) == dfa
    assert to_dfa(_commuted(f), atoms) == dfa


@SETTINGS
@given(formulas(), st.booleans())
def test_numbering_is_breadth_first_by_least_letter(
    case: tuple[F.Formula, tuple[str, ...]], flip: bool
) -> None:
    """The documented canonical numbering, recomputed by brute force over explicit letters: breadth first
    from 0, each state's successors in the order of the least letter reaching them (letters as bit vectors
    over the atoms, the first atom most significant, false before true); edges sorted by (src, dst)."""
    f, atoms = case
    atoms = tuple(reversed(atoms)) if flip else atoms
    dfa = to_dfa(f, atoms)
    letters = [
        frozenset(a for i, a in enumerate(atoms) if bits >> (len(atoms) - 1 - i) & 1)
        for bits in range(2 ** len(atoms))
    ]
    order = [dfa.initial]
    for s in order:
        for x in letters:
            nxt = dfa.step(s, x)
            if nxt not in order:
                order.append(nxt)
    assert order == list(range(dfa.num_states))
    pairs = [(e.src, e.dst) for e in dfa.edges]
    assert pairs == sorted(set(pairs))


@SETTINGS
@given(formulas())
def test_alphabet_order_and_unused_atoms(case: tuple[F.Formula, tuple[str, ...]]) -> None:
    f, atoms = case
    wider = (*reversed(atoms), "z")
    dfa = to_dfa(f, wider)
    assert dfa.atoms == wider
    assert equivalent(dfa, to_dfa(f, atoms))
    assert dfa.num_states == to_dfa(f, atoms).num_states
    for e in dfa.edges:
        assert all(list(cube) == sorted(cube) and "z" not in dict(cube) for cube in e.guard)
