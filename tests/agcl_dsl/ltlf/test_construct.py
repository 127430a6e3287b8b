"""to_dfa: known minimal sizes, complete guards, acceptance on sample traces, limits, alphabet checks."""

from __future__ import annotations

import itertools
import time

import pytest

from agcl_dsl.ltlf import families
from agcl_dsl.ltlf import formula as F
from agcl_dsl.ltlf.construct import DEFAULT_STATE_LIMIT, StateLimitExceeded, to_dfa
from agcl_dsl.ltlf.dfa import DFA, guard_holds
from agcl_dsl.ltlf.letters import possible_letters
from agcl_dsl.ltlf.semantics import holds

a, b, tree, rock = F.Atom("a"), F.Atom("b"), F.Atom("tree"), F.Atom("rock")


def assert_complete_deterministic(dfa: DFA) -> None:
    for state in range(dfa.num_states):
        for letter in possible_letters(dfa.atoms, None):
            taking = [e for e in dfa.out_edges(state) if guard_holds(e.guard, letter)]
            assert len(taking) == 1, (state, sorted(letter), taking)
    pairs = [(e.src, e.dst) for e in dfa.edges]
    assert len(pairs) == len(set(pairs))


@pytest.mark.parametrize(
    ("formula", "states"),
    [
        (F.And(F.Eventually(tree), F.Eventually(rock)), 4),
        (families.pogo_stick(), 8),
        (families.eventualities(4), 16),
        (families.eventualities(6), 64),
        (families.sequence(6), 7),
        (families.nested_until(8), 10),
        (families.response(3), 9),
        (F.Always(a), 2),
        (F.Eventually(a), 2),
        (F.Const(True), 1),
        (F.Const(False), 1),
        (F.Last(), 3),
    ],
)
def test_minimal_sizes(formula: F.Formula, states: int) -> None:
    dfa = to_dfa(formula)
    assert dfa.num_states == states
    assert_complete_deterministic(dfa)


def test_pogo_stick_acceptance_and_speed() -> None:
    f = families.pogo_stick()
    start = time.perf_counter()
    dfa = to_dfa(f)
    assert time.perf_counter() - start < 0.5
    t, r, p, none = frozenset({"tree"}), frozenset({"rock"}), frozenset({"pogo"}), frozenset()
    assert dfa.accepts([t, none, r, t, p])
    assert not dfa.accepts([t, r, p])
    assert not dfa.accepts([t, t, r, frozenset({"pogo", "tree"})])
    for trace in itertools.product([none, t, r, p], repeat=4):
        assert dfa.accepts(trace) == holds(f, trace)


def test_edges_sorted_and_initial_zero() -> None:
    dfa = to_dfa(families.pogo_stick())
    assert dfa.initial == 0
    keys = [(e.src, e.dst) for e in dfa.edges]
    assert keys == sorted(keys)


def test_guards_are_simplified() -> None:
    dfa = to_dfa(F.Eventually(F.Or(a, b)))
    guards = {(e.src, e.dst): e.guard for e in dfa.edges}
    assert guards[(0, 1)] == ((("a", True),), (("b", True),))
    assert guards[(0, 0)] == ((("a", False), ("b", False)),)


def test_extra_atoms_in_alphabet() -> None:
    dfa = to_dfa(F.Eventually(a), atoms=("a", "z"))
    assert dfa.atoms == ("a", "z")
    assert dfa.num_states == 2
    assert dfa.accepts([{"z"}, {"a", "z"}])
    assert not dfa.accepts([{"z"}])


def test_formula_atoms_must_be_in_alphabet() -> None:
    with pytest.raises(ValueError, match="outside the alphabet"):
        to_dfa(F.And(a, b), atoms=("a",))


def test_state_limit_stops_blow_up_quickly() -> None:
    start = time.perf_counter()
    with pytest.raises(StateLimitExceeded) as info:
        to_dfa(families.eventualities(14), state_limit=500)
    assert time.perf_counter() - start < 5
    assert info.value.limit == 500
    assert info.value.reached > 500
    assert "500" in str(info.value) and "state-limit" in str(info.value)
    assert DEFAULT_STATE_LIMIT == 10_000


def test_same_formula_same_numbered_dfa() -> None:
    assert to_dfa(families.pogo_stick()) == to_dfa(families.pogo_stick())


def test_diagram_budget_stops_a_propositional_blow_up() -> None:
    # (x0 & y0) | … with the atoms ordered x…, y…: the decision diagram has 2^n nodes for only 2 states
    parts = [F.And(F.Atom(f"x{i:02}"), F.Atom(f"y{i:02}")) for i in range(17)]
    objective = F.Eventually(_disjunction(parts))
    with pytest.raises(StateLimitExceeded, match="outgrew the budget for 10 states") as info:
        to_dfa(objective, state_limit=10)
    assert info.value.reached <= 10


def test_large_guards_stay_exact() -> None:
    parts = [F.And(F.Atom(f"x{i}"), F.Atom(f"y{i}")) for i in range(5)]
    dfa = to_dfa(F.Eventually(_disjunction(parts)))
    assert dfa.num_states == 2
    assert_complete_deterministic(dfa)
    assert dfa.accepts([frozenset(), frozenset({"x3", "y3"})])
    assert not dfa.accepts([frozenset({"x1", "y2"})])


def _disjunction(parts: list[F.Formula]) -> F.Formula:
    out = parts[0]
    for p in parts[1:]:
        out = F.Or(out, p)
    return out


def _parity(n: int) -> F.Formula:
    out: F.Formula = F.Atom("a00")
    for i in range(1, n):
        out = F.Iff(out, F.Atom(f"a{i:02}"))
    return out


def test_nested_iff_converts_in_linear_time() -> None:
    # each `<->` reads both operands twice; without per-object memoisation 14 levels took seconds
    start = time.perf_counter()
    dfa = to_dfa(F.Eventually(_parity(14)))
    assert time.perf_counter() - start < 2.0
    assert dfa.num_states == 2
    every = frozenset(f"a{i:02}" for i in range(14))
    assert dfa.accepts([every]) and not dfa.accepts([every - {"a05"}])  # true iff an even number is false


def test_guard_cube_budget_stops_an_exponential_guard() -> None:
    # F(parity of 40 atoms): 2 states, but the initial state's two guards need 2^39 cubes each
    start = time.perf_counter()
    with pytest.raises(StateLimitExceeded, match="guards need 1,099,511,627,777 cubes") as info:
        to_dfa(F.Eventually(_parity(40)))
    assert time.perf_counter() - start < 2.0
    assert info.value.cubes == 2**40 + 1 and info.value.reached == 2
    assert len(to_dfa(F.Eventually(_parity(12)), state_limit=10).edges) == 3
