"""Guards from class diagrams: the vectorised path enumeration against a recursive walk, path counts, the
DNF order of cube rows against Python's sort of literal tuples."""

from __future__ import annotations

import random

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from agcl_dsl.ltlf import families
from agcl_dsl.ltlf.guards import diagram_paths, dnf_order, path_counts, total_paths
from agcl_dsl.ltlf.minimise import ClassDiagram, minimise
from agcl_dsl.ltlf.progression import explore

SETTINGS = settings(max_examples=150, deadline=None, database=None)
ATOMS = ("a", "b", "c", "d", "e")


def _never(reached: int) -> None:
    raise AssertionError(reached)


def _walk(cd: ClassDiagram, root: int, num_atoms: int) -> list[tuple[int, tuple[int, ...]]]:
    """Reference: (destination class, cube row) of every path, depth first, false branch first."""
    out: list[tuple[int, tuple[int, ...]]] = []
    row = [-1] * num_atoms

    def go(n: int) -> None:
        if n < 0:
            out.append((-n - 1, tuple(row)))
            return
        v = cd.var[n]
        for value, child in ((0, cd.lo[n]), (1, cd.hi[n])):
            row[v] = value
            go(child)
        row[v] = -1

    go(root)
    return out


@SETTINGS
@given(st.integers(0, 2**32 - 1), st.integers(1, 5), st.integers(1, 10))
def test_paths_match_a_recursive_walk(seed: int, n: int, size: int) -> None:
    atoms = ATOMS[:n]
    q = minimise(explore(families.random_formula(random.Random(seed), atoms, size), atoms, 10_000, _never))
    counts = path_counts(q.diagram)
    roots = list(q.roots)
    paths = diagram_paths(q.diagram, roots, n, counts)
    want = [(i, d, row) for i, r in enumerate(roots) for d, row in _walk(q.diagram, r, n)]
    got = list(zip(paths.owner.tolist(), paths.dst.tolist(), map(tuple, paths.cubes.tolist()), strict=True))
    assert got == want
    assert total_paths(counts, roots) == len(want)


def test_paths_of_the_conjunction_family() -> None:
    atoms = tuple(f"p{i}" for i in range(1, 7))
    q = minimise(explore(families.eventualities(6), atoms, 10_000, _never))
    paths = diagram_paths(q.diagram, list(q.roots), 6, path_counts(q.diagram))
    assert len(paths.dst) == 3**6  # from a state with m eventualities left: 2^m cubes
    assert len(set(zip(paths.owner.tolist(), paths.dst.tolist(), strict=True))) == 3**6  # one path per edge


def _literals(row: np.ndarray, atoms: tuple[str, ...]) -> tuple[tuple[str, bool], ...]:
    return tuple(sorted((atoms[v], bool(x)) for v, x in enumerate(row.tolist()) if x >= 0))


@SETTINGS
@given(
    st.permutations(ATOMS), st.integers(1, 5), st.lists(st.lists(st.integers(-1, 1), min_size=5, max_size=5))
)
def test_dnf_order_sorts_as_literal_tuples(names: list[str], n: int, rows: list[list[int]]) -> None:
    atoms = tuple(names[:n])
    cubes = np.unique(np.asarray([r[:n] for r in rows], dtype=np.int8).reshape(-1, n), axis=0)
    cubes = cubes[np.random.default_rng(len(rows)).permutation(len(cubes))]
    got = [_literals(cubes[i], atoms) for i in dnf_order(cubes, atoms)]
    assert got == sorted(_literals(c, atoms) for c in cubes)
