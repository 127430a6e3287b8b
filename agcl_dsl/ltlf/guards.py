"""Edge guards from a class decision diagram: one simplified DNF guard per destination.

Every path of every state's diagram is enumerated at once with numpy (`diagram_paths`, after `path_counts`
fixes each path's place). The paths of a reduced ordered diagram give disjoint cubes; for a destination
reached by several paths the cubes are expanded (a literal is dropped while the larger cube still leads only
to that destination) and made irredundant (a cube covered by the others is removed), so `tree | rock` is
printed rather than `tree | !tree & rock`. Every step is a fixed-order function of the diagram, so guards
are deterministic. Above `SIMPLIFY_MAX_CUBES` path cubes for one destination (a large propositional part in
the formula) the disjoint path cubes are kept as they are: still exact, not simplified.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from agcl_dsl.ltlf.diagram import levels_deepest_first
from agcl_dsl.ltlf.minimise import ClassDiagram

_Cube = dict[int, bool]

SIMPLIFY_MAX_CUBES = 256


def _covered(cd: ClassDiagram, node: int, cube: _Cube, leaf: int) -> bool:
    """Whether every letter in `cube` leads from `node` to `leaf`."""
    if node < 0:
        return node == leaf
    v = cd.var[node]
    if v in cube:
        return _covered(cd, cd.hi[node] if cube[v] else cd.lo[node], cube, leaf)
    return _covered(cd, cd.hi[node], cube, leaf) and _covered(cd, cd.lo[node], cube, leaf)


def _tautology(cubes: list[_Cube]) -> bool:
    if any(not c for c in cubes):
        return True
    if not cubes:
        return False
    v = min(cubes[0])
    return all(
        _tautology([{k: p for k, p in c.items() if k != v} for c in cubes if c.get(v, value) == value])
        for value in (True, False)
    )


def _simplify(cd: ClassDiagram, root: int, leaf: int, cubes: list[_Cube]) -> list[_Cube]:
    expanded: list[_Cube] = []
    for cube in cubes:
        cube = dict(cube)
        for v in sorted(cube):
            trial = {k: p for k, p in cube.items() if k != v}
            if _covered(cd, root, trial, leaf):
                cube = trial
        expanded.append(cube)
    unique: list[_Cube] = []
    for cube in sorted(expanded, key=lambda c: (len(c), sorted(c.items()))):
        if not any(u.items() <= cube.items() for u in unique):
            unique.append(cube)
    kept = list(unique)
    for cube in sorted(unique, key=lambda c: (-len(c), sorted(c.items()))):
        others = [c for c in kept if c is not cube]
        restricted = [
            {k: p for k, p in o.items() if k not in cube}
            for o in others
            if all(cube.get(k, p) == p for k, p in o.items())
        ]
        if others and _tautology(restricted):
            kept = others
    return kept


@dataclass(frozen=True, slots=True)
class Paths:
    """Every root-to-leaf path of a class diagram from each of several roots, in low-first order per root.

    Path i starts at root `owner[i]`, ends at class `dst[i]`, and fixes atom v to `cubes[i, v]` (1 true,
    0 false, -1 not tested). Paths of one root are contiguous and ordered as a depth-first walk that tries
    false before true, so for each destination the first path reaching it holds its least letter.
    """

    owner: np.ndarray
    dst: np.ndarray
    cubes: np.ndarray


PATH_COUNT_CAP = 1 << 61


def path_counts(cd: ClassDiagram) -> np.ndarray:
    """The number of root-to-leaf paths under each inner node (at most `PATH_COUNT_CAP`), one variable
    level at a time from the deepest (a node's children test later variables)."""
    var = np.asarray(cd.var, dtype=np.int64)
    hi = np.asarray(cd.hi, dtype=np.int64)
    lo = np.asarray(cd.lo, dtype=np.int64)
    counts = np.zeros(len(var) + 1, dtype=np.int64)  # one spare slot: `_under` may index 0 of no nodes
    for at in levels_deepest_first(var):
        # children hold at most the cap, so their sum (at most 2^62) cannot overflow before capping
        counts[at] = np.minimum(_under(counts, lo[at]) + _under(counts, hi[at]), PATH_COUNT_CAP)
    return counts


def total_paths(counts: np.ndarray, roots: list[int]) -> int:
    """The number of paths from all `roots` (Python int: no overflow)."""
    return sum(int(c) for c in _under(counts, np.asarray(roots, dtype=np.int64)))


def _under(counts: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    return np.where(nodes < 0, 1, counts[np.maximum(nodes, 0)])


def diagram_paths(cd: ClassDiagram, roots: list[int], num_atoms: int, counts: np.ndarray) -> Paths:
    """All paths at once (numpy, no per-path Python work). Each path's place in the output is known in
    advance from `counts` (`path_counts`): the paths through a node testing v at place p fill places
    [p, p + |false branch|) with v false, then the true branch's. Those ranges are written as +/- marks
    per atom column and summed once at the end, so only (node, place) pairs travel level by level."""
    var = np.asarray(cd.var, dtype=np.int64)
    hi = np.asarray(cd.hi, dtype=np.int64)
    lo = np.asarray(cd.lo, dtype=np.int64)
    lo_paths = _under(counts, lo)
    node = np.asarray(roots, dtype=np.int64)
    per_root = _under(counts, node)
    place = np.cumsum(per_root) - per_root
    total = int(per_root.sum())
    dst = np.empty(total, dtype=np.int64)
    first, middle, stop = [], [], []  # per round: flat (place, atom) indices where marks change
    while node.size:
        done = node < 0
        dst[np.compress(done, place)] = -np.compress(done, node) - 1
        inner = ~done
        at, place = np.compress(inner, node), np.compress(inner, place)
        v = var[at]
        split = place + lo_paths[at]
        first.append(place * num_atoms + v)
        middle.append(split * num_atoms + v)
        stop.append((place + counts[at]) * num_atoms + v)
        node = np.concatenate((lo[at], hi[at]))
        place = np.concatenate((place, split))
    marks = np.zeros((total + 1) * num_atoms, dtype=np.int8)  # column sums: 0 untested, 1 false, 2 true
    if first:
        # A path tests an atom at most once, so ranges of one atom are disjoint: no two range starts or
        # middles share an index, and only a range's end can fall on the next one's start.
        marks[np.concatenate(first)] = 1
        marks[np.concatenate(middle)] = 1
        marks[np.concatenate(stop)] -= 2
    cubes = np.cumsum(marks.reshape(total + 1, num_atoms)[:total], axis=0, dtype=np.int8) - np.int8(1)
    return Paths(np.repeat(np.arange(len(roots)), per_root), dst, cubes)


def simplified_guard(
    cd: ClassDiagram, root: int, leaf_class: int, cubes: np.ndarray, atoms: tuple[str, ...]
) -> np.ndarray:
    """The guard of the paths `cubes` (all from `root` to `leaf_class`) as simplified cube rows, sorted as
    the DNF's literal tuples sort; more than `SIMPLIFY_MAX_CUBES` path cubes are kept as they are."""
    if len(cubes) <= SIMPLIFY_MAX_CUBES:
        as_maps = [{v: bool(x) for v, x in enumerate(row) if x >= 0} for row in cubes.tolist()]
        simple = _simplify(cd, root, -leaf_class - 1, as_maps)
        cubes = np.full((len(simple), cubes.shape[1]), -1, dtype=np.int8)
        for i, cube in enumerate(simple):
            cubes[i, list(cube)] = list(cube.values())
    return cubes[dnf_order(cubes, atoms)]


def dnf_order(cubes: np.ndarray, atoms: tuple[str, ...]) -> np.ndarray:
    """The permutation sorting cube rows as their literal tuples sort (literals by atom name, `False` before
    `True`, a tuple before its extensions). Per atom in name order the key is 1 / 2 for a false / true
    literal, 3 for an untested atom with a literal after it, 0 once the cube has no more literals."""
    by_name = cubes[:, sorted(range(len(atoms)), key=atoms.__getitem__)].astype(np.int64)
    tested = by_name >= 0
    later = np.cumsum(tested[:, ::-1], axis=1)[:, ::-1] > 0  # some literal at or after this position
    key = np.where(tested, by_name + 1, np.where(later, 3, 0))
    return np.lexsort(key.T[::-1])
