"""Moore partition refinement over symbolic transitions, and the quotient automaton it defines.

Two states are equivalent iff they agree on acceptance and, for every letter, move to equivalent states.
With transitions as decision diagrams, "for every letter" needs no letters: a state's transition function
under a partition is its diagram with each leaf replaced by its class, re-reduced; hash-consing makes
that a single id, so a state's signature is `(class, remapped root)`. Refinement stops when the number of
classes is stable, or at once when every state is alone in its class.

The initial state is special when nothing re-enters it (`Explored.initial_free`): its acceptance only
concerns the empty trace, which the semantics exclude, so it is left out of the refinement and then
merged with a class that has the same transition function (a non-accepting one first), or kept as a fresh
non-accepting state.
"""

from __future__ import annotations

from dataclasses import dataclass

from agcl_dsl.ltlf.diagram import Diagram
from agcl_dsl.ltlf.progression import Explored


class ClassDiagram:
    """A reduced ordered decision diagram whose leaf `-(c + 1)` is class `c`."""

    def __init__(self, source: Diagram, state_of_leaf: dict[int, int], cls: list[int]) -> None:
        self.var: list[int] = []
        self.hi: list[int] = []
        self.lo: list[int] = []
        self._unique: dict[tuple[int, int, int], int] = {}
        self._memo: dict[int, int] = {}
        self._src = source
        self._state_of_leaf = state_of_leaf
        self._cls = cls

    def remap(self, node: int) -> int:
        found = self._memo.get(node)
        if found is not None:
            return found
        if node < 0:
            out = -self._cls[self._state_of_leaf[node]] - 1
        else:
            src = self._src
            hi = self.remap(src.hi[node])
            lo = self.remap(src.lo[node])
            if hi == lo:
                out = hi
            else:
                key = (src.var[node], hi, lo)
                out = self._unique.get(key, -1)
                if out < 0:
                    out = len(self.var)
                    self.var.append(key[0])
                    self.hi.append(hi)
                    self.lo.append(lo)
                    self._unique[key] = out
        self._memo[node] = out
        return out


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


def minimise(ex: Explored) -> Quotient:
    n = len(ex.roots)
    members = list(range(1, n) if ex.initial_free else range(n))
    cls = [0] * n
    ids, count = _first_seen_ids([ex.accepting[s] for s in members])
    for s, c in zip(members, ids, strict=True):
        cls[s] = c
    while count < len(members):
        cd = ClassDiagram(ex.diagram, ex.state_of_leaf, cls)
        ids, new_count = _first_seen_ids([(cls[s], cd.remap(ex.roots[s])) for s in members])
        for s, c in zip(members, ids, strict=True):
            cls[s] = c
        if new_count == count:
            break
        count = new_count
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
