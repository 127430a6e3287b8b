"""The DFA type: the columnar `EdgeTable` reads, compares and hashes like the tuple of its `Edge`s."""

from __future__ import annotations

import operator
import pickle

import numpy as np
import pytest

from agcl_dsl.ltlf import families
from agcl_dsl.ltlf.construct import to_dfa
from agcl_dsl.ltlf.dfa import DFA, Edge, EdgeTable


def _table() -> EdgeTable:
    # atoms in non-alphabetical order: literals come out sorted by name
    atoms = ("b", "a")
    cubes = np.array([[1, -1], [0, 1], [-1, -1], [0, 0]], dtype=np.int8)
    return EdgeTable(atoms, np.array([0, 0, 1]), np.array([1, 0, 1]), np.array([0, 1, 2, 4]), cubes)


EXPECTED = (
    Edge(0, 1, ((("b", True),),)),
    Edge(0, 0, ((("a", True), ("b", False)),)),
    Edge(1, 1, ((), (("a", False), ("b", False)))),
)


def test_reads_like_the_tuple_of_edges() -> None:
    table = _table()
    assert len(table) == 3
    assert table[1] == EXPECTED[1] and table[-1] == EXPECTED[2]
    assert table[0:2] == EXPECTED[0:2]
    assert tuple(table) == EXPECTED
    assert table == EXPECTED and operator.eq(EXPECTED, table)  # reflected: the tuple on the left
    assert hash(table) == hash(EXPECTED)
    with pytest.raises(IndexError):
        table[3]
    with pytest.raises(ValueError, match="read-only"):
        table.cubes[0, 0] = 0


def test_dfa_with_a_table_equals_the_dfa_with_tuples() -> None:
    dfa = to_dfa(families.pogo_stick())
    assert isinstance(dfa.edges, EdgeTable)
    plain = DFA(dfa.atoms, dfa.num_states, dfa.initial, dfa.accepting, tuple(dfa.edges))
    assert dfa == plain and hash(dfa) == hash(plain)
    assert DFA.from_json(dfa.to_json()) == dfa
    assert pickle.loads(pickle.dumps(dfa)) == dfa  # as sent to worker processes
    assert dfa != DFA(dfa.atoms, dfa.num_states, dfa.initial, dfa.accepting, tuple(dfa.edges)[1:])


def test_single_edges_read_without_building_all() -> None:
    dfa = to_dfa(families.eventualities(8))
    edges = dfa.edges
    assert isinstance(edges, EdgeTable)
    first, last = edges[0], edges[len(edges) - 1]
    assert not edges._made  # read one by one, nothing materialised yet
    assert (first, last) == (tuple(edges)[0], tuple(edges)[-1])
    assert len(edges) == 3**8


def test_out_edges_and_step_agree_with_the_tuple_form() -> None:
    dfa = to_dfa(families.eventualities(5))
    plain = DFA(
        dfa.atoms, dfa.num_states, dfa.initial, dfa.accepting, tuple(to_dfa(families.eventualities(5)).edges)
    )
    for s in range(dfa.num_states):
        assert dfa.out_edges(s) == plain.out_edges(s) and len(dfa.out_edges(s)) >= 1
    word = [frozenset({"p2"}), frozenset(), frozenset({"p1", "p5"}), frozenset({"p3", "p4"})]
    assert dfa.run(word) == plain.run(word) and dfa.accepts(word)
    assert not dfa.accepts(word[:3])
