"""trace_paths: the pogo-stick paths, ordering, letters per edge, first-accepting-node rule, limit."""

from __future__ import annotations

import pytest

from agcl_dsl.ltlf import families
from agcl_dsl.ltlf import formula as F
from agcl_dsl.ltlf.construct import to_dfa
from agcl_dsl.ltlf.letters import possible_letters
from agcl_dsl.ltlf.paths import PathLimitExceeded, trace_paths


def test_pogo_stick_paths_over_single_events() -> None:
    dfa = to_dfa(families.pogo_stick())
    letters = possible_letters(dfa.atoms, 1)
    paths = trace_paths(dfa, letters)
    # orders of collecting {tree, tree, rock} before crafting: t t r, t r t, r t t
    assert len(paths) == 3
    for path in paths:
        assert path.nodes[0] == dfa.initial
        assert path.nodes[-1] in dfa.accepting
        assert len(set(path.nodes)) == len(path.nodes)
        assert len(path.letters) == len(path.nodes) - 1
        assert all(all(len(x) <= 1 for x in taking) for taking in path.letters)
        assert path.letters[-1] == (frozenset({"pogo"}),)
    assert list(paths) == sorted(paths, key=lambda p: p.nodes)
    assert [p.letters[0] for p in paths].count((frozenset({"tree"}),)) == 2


def test_all_letters_give_shortcuts() -> None:
    dfa = to_dfa(F.And(F.Eventually(F.Atom("a")), F.Eventually(F.Atom("b"))))
    paths = trace_paths(dfa, possible_letters(dfa.atoms, None))
    assert sorted(len(p.nodes) for p in paths) == [2, 3, 3]
    single = trace_paths(dfa, possible_letters(dfa.atoms, 1))
    assert [p.nodes for p in single] == [p.nodes for p in paths if len(p.nodes) == 3]
    letters = possible_letters(dfa.atoms, None)
    for p in paths:
        for i, taking in enumerate(p.letters):
            assert taking == tuple(x for x in letters if dfa.step(p.nodes[i], x) == p.nodes[i + 1])


def test_path_ends_at_first_accepting_node() -> None:
    a, b = F.Atom("a"), F.Atom("b")
    # accepting after a, and again (another state) after a then b: no path continues through acceptance
    dfa = to_dfa(F.And(F.Eventually(a), F.Implies(F.Eventually(b), F.Eventually(F.And(b, F.Next(a))))))
    for path in trace_paths(dfa, possible_letters(dfa.atoms, None)):
        assert not set(path.nodes[1:-1]) & dfa.accepting


def test_path_limit() -> None:
    dfa = to_dfa(families.eventualities(5))
    letters = possible_letters(dfa.atoms, 1)
    assert len(trace_paths(dfa, letters)) == 120
    with pytest.raises(PathLimitExceeded, match="more than 100 trace paths"):
        trace_paths(dfa, letters, limit=100)


def test_unsatisfiable_has_no_paths() -> None:
    a = F.Atom("a")
    dfa = to_dfa(F.And(F.Eventually(a), F.Always(F.Not(a))))
    assert trace_paths(dfa, possible_letters(dfa.atoms, None)) == ()
