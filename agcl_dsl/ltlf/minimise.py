"""Moore partition refinement over symbolic transitions, and the quotient automaton it defines.

Two states are equivalent iff they agree on acceptance and, for every letter, move to equivalent states.
With transitions as decision diagrams, "for every letter" needs no letters: a state's transition function
under a partition is its diagram with each leaf replaced by its class, re-reduced; hash-consing makes
that a single id, so a state's signature is `(class, remapped root)`. Refinement stops when the number of
classes is stable, or at once when every state is alone in its class. When the explicit table (states ×
letters over the atoms the diagrams test) is small (few atoms, few cells), the same rounds run vectorised
on it with numpy instead.

The initial state is special when nothing re-enters it (`Explored.initial_free`): its acceptance only
concerns the empty trace, which the semantics exclude, so it is left out of the refinement and then
merged with a class that has the same transition function (a non-accepting one first), or kept as a fresh
non-accepting state.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from agcl_dsl.ltlf.diagram import Diagram, levels_deepest_first
from agcl_dsl.ltlf.progression import Explored

EXPLICIT_CELLS = 1 << 21
EXPLICIT_LETTERS = 64


LEVELWISE_NODES = 4096  # from this many source nodes on, re-reduce level by level with numpy


class ClassDiagram:
    """A reduced ordered decision diagram whose leaf `-(c + 1)` is class `c`: the source diagram with every
    state leaf replaced by its class, re-reduced, for all source nodes at once: a node whose two branches
    now agree becomes that branch, and nodes with equal (variable, branches) become one. `remap(node)` is
    then a lookup. Leaves that are no state's (intermediate results of the construction) get codes of their
    own below the classes'. Small diagrams are reduced in node order (children have smaller ids than their
    parents); from `LEVELWISE_NODES` nodes on, one variable level at a time from the deepest, with numpy."""

    def __init__(
        self, source: Diagram, state_of_leaf: dict[int, int], cls: list[int], levelwise: bool | None = None
    ) -> None:
        below = -(max(cls, default=0) + 2)
        leaf_code = [below - i for i in range(len(source.leaves))]  # no class's
        for leaf, state in state_of_leaf.items():
            leaf_code[-leaf - 1] = -cls[state] - 1
        if levelwise is None:
            levelwise = len(source.var) >= LEVELWISE_NODES
        reduce = _reduce_levelwise if levelwise else _reduce_in_order
        self._image, self.var, self.hi, self.lo = reduce(source, leaf_code)
        self._leaf_code = leaf_code

    def remap(self, node: int) -> int:
        """The id, in this diagram, of source node `node` (a state leaf gives its class's leaf)."""
        return int(self._image[node]) if node >= 0 else self._leaf_code[-node - 1]


Reduced = tuple[list[int], list[int], list[int], list[int]]  # image of each source node; var, hi, lo


def _reduce_in_order(source: Diagram, leaf_code: list[int]) -> Reduced:
    image: list[int] = []
    var: list[int] = []
    hi: list[int] = []
    lo: list[int] = []
    unique: dict[tuple[int, int, int], int] = {}
    for v, h, lw in zip(source.var, source.hi, source.lo, strict=True):
        h = image[h] if h >= 0 else leaf_code[-h - 1]
        lw = image[lw] if lw >= 0 else leaf_code[-lw - 1]
        if h == lw:
            image.append(h)
            continue
        found = unique.setdefault((v, h, lw), len(var))
        if found == len(var):
            var.append(v)
            hi.append(h)
            lo.append(lw)
        image.append(found)
    return image, var, hi, lo


def _reduce_levelwise(source: Diagram, leaf_code: list[int]) -> Reduced:
    num_leaves = len(leaf_code)
    src_var = np.asarray(source.var, dtype=np.int64)
    src_hi = np.asarray(source.hi, dtype=np.int64) + num_leaves
    src_lo = np.asarray(source.lo, dtype=np.int64) + num_leaves
    # image of every node and leaf x at index x + num_leaves (leaf -1 just below node 0)
    table = np.concatenate(
        (np.asarray(leaf_code[::-1], dtype=np.int64), np.zeros(len(src_var), dtype=np.int64))
    )
    var: list[np.ndarray] = []
    hi: list[np.ndarray] = []
    lo: list[np.ndarray] = []
    made = 0
    span = len(src_var) + 2 * num_leaves + 2  # every id and code lies in (-span, span)
    for at in levels_deepest_first(src_var):
        h, lw = table[src_hi[at]], table[src_lo[at]]
        same = h == lw
        table[at[same] + num_leaves] = h[same]
        keep = ~same
        fresh, inverse = np.unique((h[keep] + span) * (2 * span) + (lw[keep] + span), return_inverse=True)
        table[at[keep] + num_leaves] = made + inverse
        var.append(np.full(len(fresh), src_var[at[0]], dtype=np.int64))
        hi.append(fresh // (2 * span) - span)
        lo.append(fresh % (2 * span) - span)
        made += len(fresh)
    listed = [np.concatenate(part).tolist() if part else [] for part in (var, hi, lo)]
    return table[num_leaves:].tolist(), listed[0], listed[1], listed[2]


@dataclass(frozen=True, slots=True)
class Quotient:
    """The minimal automaton: classes `0..n-1`, each with its transition root in `diagram`."""

    diagram: ClassDiagram
    roots: tuple[int, ...]
    accepting: tuple[bool, ...]
    initial: int


def _first_seen_ids(values: list) -> tuple[list[int], int]:
    ids: dict = {}
    return [ids.setdefault(v, len(ids)) for v in values], len(ids)


def _explicit_table(ex: Explored) -> np.ndarray | None:
    """`table[s, letter]` over the letters of the atoms the diagrams test, if that table is small enough."""
    d = ex.diagram
    used = sorted({d.var[i] for i in range(len(d.var))})
    n, width = len(ex.roots), 1 << len(used)
    if width > EXPLICIT_LETTERS or n * width > EXPLICIT_CELLS:
        return None
    column = np.zeros(max(used, default=0) + 1, dtype=np.int64)
    column[used] = np.arange(len(used))
    bits = (np.arange(width)[:, None] >> np.arange(len(used))[None, :]) & 1
    var = np.asarray(d.var + [0], dtype=np.int64)
    hi = np.asarray(d.hi + [0], dtype=np.int64)
    lo = np.asarray(d.lo + [0], dtype=np.int64)
    node = np.repeat(np.asarray(ex.roots, dtype=np.int64), width)
    letter = np.tile(np.arange(width), n)
    inner = np.flatnonzero(node >= 0)
    while inner.size:
        at = node[inner]
        bit = bits[letter[inner], column[var[at]]]
        node[inner] = np.where(bit == 1, hi[at], lo[at])
        inner = inner[node[inner] >= 0]
    state = np.full(len(d.leaves), -1, dtype=np.int64)
    for leaf, s in ex.state_of_leaf.items():
        state[-leaf - 1] = s
    return state[-node - 1].reshape(n, width)


def _refine_explicit(table: np.ndarray, members: list[int], cls: list[int], count: int) -> list[int]:
    """Moore rounds on an explicit table, vectorised: signature = (class, classes of the successors)."""
    rows = np.asarray(members, dtype=np.int64)
    current = np.asarray(cls, dtype=np.int64)
    targets = table[rows]
    while count < len(members):
        # fold the signature column by column, renumbering after each, so keys stay below n * classes
        key = current[rows]
        for column in range(targets.shape[1]):
            _, key = np.unique(key * count + current[targets[:, column]], return_inverse=True)
        current[rows] = key
        new_count = int(key.max()) + 1
        if new_count == count:
            break
        count = new_count
    return [int(c) for c in current]


def _refine_symbolic(ex: Explored, members: list[int], cls: list[int], count: int) -> list[int]:
    """Moore rounds on the diagrams: signature = (class, diagram with leaves replaced by classes)."""
    while count < len(members):
        cd = ClassDiagram(ex.diagram, ex.state_of_leaf, cls)
        ids, new_count = _first_seen_ids([(cls[s], cd.remap(ex.roots[s])) for s in members])
        for s, c in zip(members, ids, strict=True):
            cls[s] = c
        if new_count == count:
            break
        count = new_count
    return cls


def minimise(ex: Explored) -> Quotient:
    """The quotient of the explored automaton by language equivalence on non-empty traces."""
    n = len(ex.roots)
    members = list(range(1, n) if ex.initial_free else range(n))
    cls = [0] * n
    ids, count = _first_seen_ids([ex.accepting[s] for s in members])
    for s, c in zip(members, ids, strict=True):
        cls[s] = c
    table = _explicit_table(ex) if count < len(members) else None
    if table is not None:
        cls = _refine_explicit(table, members, cls, count)
    else:
        cls = _refine_symbolic(ex, members, cls, count)
    count = len({cls[s] for s in members})
    rep: dict[int, int] = {}
    for s in members:
        rep.setdefault(cls[s], s)
    final = ClassDiagram(ex.diagram, ex.state_of_leaf, cls)
    roots = [final.remap(ex.roots[rep[c]]) for c in range(count)]
    accepting = [ex.accepting[rep[c]] for c in range(count)]
    initial = cls[0]
    if ex.initial_free:
        init_root = final.remap(ex.roots[0])
        same = [c for c in range(count) if roots[c] == init_root]
        same.sort(key=lambda c: accepting[c])
        if same:
            initial = same[0]
        else:
            initial = count
            roots.append(init_root)
            accepting.append(False)
    return Quotient(final, tuple(roots), tuple(accepting), initial)
