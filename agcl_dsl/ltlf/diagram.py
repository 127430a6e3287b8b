"""A shared, reduced, ordered decision diagram over atoms whose leaves are obligation DNFs.

It represents a state's transition function symbolically: a path fixes some atoms, its leaf is the
successor state (a DNF of obligations for the next instant). Internal node ids are `>= 0`; leaf ids are
negative. Nodes are hash-consed (one id per (variable, high, low)), so equal functions have equal ids and
`and`/`or` are memoised. `node_budget` bounds the number of internal nodes; `on_budget` is called (and
must raise) when it is exceeded.
"""

from __future__ import annotations

from collections.abc import Callable

from agcl_dsl.ltlf.normal import Dnf, dnf_and, dnf_or

LEAF_LEVEL = 1 << 30


class Diagram:
    def __init__(self, node_budget: int, on_budget: Callable[[], None]) -> None:
        self.var: list[int] = []
        self.hi: list[int] = []
        self.lo: list[int] = []
        self._unique: dict[tuple[int, int, int], int] = {}
        self.leaves: list[Dnf] = []
        self._leaf_ids: dict[Dnf, int] = {}
        self._and: dict[tuple[int, int], int] = {}
        self._or: dict[tuple[int, int], int] = {}
        self._budget = node_budget
        self._on_budget = on_budget
        self.false = self.leaf(frozenset())
        self.true = self.leaf(frozenset((frozenset(),)))

    def leaf(self, dnf: Dnf) -> int:
        found = self._leaf_ids.get(dnf)
        if found is None:
            self.leaves.append(dnf)
            found = -len(self.leaves)
            self._leaf_ids[dnf] = found
        return found

    def leaf_dnf(self, node: int) -> Dnf:
        return self.leaves[-node - 1]

    def mk(self, var: int, hi: int, lo: int) -> int:
        if hi == lo:
            return hi
        key = (var, hi, lo)
        found = self._unique.get(key)
        if found is None:
            found = len(self.var)
            if found >= self._budget:
                self._on_budget()
            self.var.append(var)
            self.hi.append(hi)
            self.lo.append(lo)
            self._unique[key] = found
        return found

    def level(self, node: int) -> int:
        return self.var[node] if node >= 0 else LEAF_LEVEL

    def conj(self, a: int, b: int) -> int:
        if a == b or b == self.true:
            return a
        if a == self.true:
            return b
        if a == self.false or b == self.false:
            return self.false
        return self._apply(a, b, self._and, dnf_and, self.conj)

    def disj(self, a: int, b: int) -> int:
        if a == b or b == self.false:
            return a
        if a == self.false:
            return b
        if a == self.true or b == self.true:
            return self.true
        return self._apply(a, b, self._or, dnf_or, self.disj)

    def _apply(self, a: int, b: int, memo: dict, on_leaves: Callable[[Dnf, Dnf], Dnf], rec: Callable) -> int:
        key = (a, b) if a < b else (b, a)
        found = memo.get(key)
        if found is not None:
            return found
        if a < 0 and b < 0:
            out = self.leaf(on_leaves(self.leaves[-a - 1], self.leaves[-b - 1]))
        else:
            var = self.var
            va = var[a] if a >= 0 else LEAF_LEVEL
            vb = var[b] if b >= 0 else LEAF_LEVEL
            if va == vb:
                hi, lo = rec(self.hi[a], self.hi[b]), rec(self.lo[a], self.lo[b])
            elif va < vb:
                hi, lo = rec(self.hi[a], b), rec(self.lo[a], b)
            else:
                hi, lo = rec(a, self.hi[b]), rec(a, self.lo[b])
            out = self.mk(min(va, vb), hi, lo)
        memo[key] = out
        return out

    def evaluate(self, root: int, letter: list[bool]) -> int:
        """The leaf reached from `root` when variable i has value `letter[i]`."""
        n = root
        while n >= 0:
            n = self.hi[n] if letter[self.var[n]] else self.lo[n]
        return n

    def new_leaves_under(self, root: int, seen: set[int]) -> list[int]:
        """The leaves reachable from `root` through nodes outside `seen`, in low-first depth-first order
        (deterministic); every node visited is added to `seen`, so a walk over many roots that share
        `seen` visits each node of the diagram once."""
        out: list[int] = []
        stack = [root]
        hi, lo = self.hi, self.lo
        while stack:
            n = stack.pop()
            if n in seen:
                continue
            seen.add(n)
            if n < 0:
                out.append(n)
            else:
                stack.append(hi[n])
                stack.append(lo[n])
        return out
