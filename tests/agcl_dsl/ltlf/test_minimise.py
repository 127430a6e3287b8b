"""The class diagram, reduced in node order and level by level: reduced, the same in both ways, and the same
function as the source diagram with every state leaf replaced by its class."""

from __future__ import annotations

import itertools
import random

from hypothesis import given, settings
from hypothesis import strategies as st

from agcl_dsl.ltlf import families
from agcl_dsl.ltlf.minimise import ClassDiagram
from agcl_dsl.ltlf.progression import explore

ATOMS = ("a", "b", "c", "d")


def _never(reached: int) -> None:
    raise AssertionError(reached)


def _evaluate(var: list[int], hi: list[int], lo: list[int], node: int, letter: tuple[int, ...]) -> int:
    while node >= 0:
        node = hi[node] if letter[var[node]] else lo[node]
    return node


@settings(max_examples=150, deadline=None, database=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 9), st.integers(1, 3))
def test_class_diagram_is_reduced_and_equal_to_the_relabelled_source(
    seed: int, size: int, classes: int
) -> None:
    f = families.random_formula(random.Random(seed), ATOMS, size)
    ex = explore(f, ATOMS, 10_000, _never)
    rng = random.Random(seed)
    cls = [rng.randrange(classes) for _ in ex.roots]  # any partition, not only the final one
    cd = ClassDiagram(ex.diagram, ex.state_of_leaf, cls, levelwise=False)
    other = ClassDiagram(ex.diagram, ex.state_of_leaf, cls, levelwise=True)
    triples = list(zip(cd.var, cd.hi, cd.lo, strict=True))
    assert len(set(triples)) == len(triples)
    assert all(h != lo for _, h, lo in triples)
    assert all(cd.var[c] > v for v, h, lo in triples for c in (h, lo) if c >= 0)  # ordered
    d = ex.diagram
    for root in ex.roots:
        for letter in itertools.product((0, 1), repeat=len(ATOMS)):
            leaf = _evaluate(d.var, d.hi, d.lo, root, letter)
            want = -cls[ex.state_of_leaf[leaf]] - 1
            assert _evaluate(cd.var, cd.hi, cd.lo, cd.remap(root), letter) == want
            assert _evaluate(other.var, other.hi, other.lo, other.remap(root), letter) == want
    assert len(other.var) == len(cd.var)  # both reduced: one node per distinct function
