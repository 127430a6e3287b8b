"""The DFA data type every later stage consumes (solver, plan.json, runtime product).

Guards are symbolic: a guard is a DNF over the DFA's atoms, a tuple of cubes, each cube a tuple of
(atom, polarity) literals sorted by atom. `()` is false, `((),)` is true. The DFA is complete and
deterministic: for every state, the guards of its outgoing edges are pairwise disjoint and cover every
letter of 2^atoms.
There is at most one edge per (src, dst) pair. States are numbered canonically (0 is the initial state, the
rest in breadth-first order over edges sorted by destination), so one formula always gives one numbered DFA.
A non-empty trace σ1…σn is accepted iff the run from `initial` reading σ1…σn ends in `accepting`.

`DFA.edges` is given as any sequence of `Edge`s and kept as an `EdgeTable`, which stores the edges as numpy
columns (a DFA of 2^12 states has 3^12 edges). The compiler's tables create an `Edge` object only when one is
read; a table made from given edges reads them back as given. A table compares and hashes like the tuple of
its edges.
"""

from __future__ import annotations

import gc
from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Annotated, Any, overload

import numpy as np

from agcl_dsl.typedjson import Range

Literal = tuple[str, bool]
Cube = tuple[Literal, ...]
Guard = tuple[Cube, ...]
State = Annotated[int, Range(minimum=0)]  # a state number (its JSON form's bound, see agcl_dsl.typedjson)

TRUE_GUARD: Guard = ((),)
FALSE_GUARD: Guard = ()


@contextmanager
def paused_cycle_collection() -> Iterator[None]:
    """Pause Python's cyclic garbage collector while large acyclic tables and edge lists are built.

    Building hundreds of thousands of small tuples would make the collector rescan them repeatedly for
    cycles that cannot exist (memory is still freed by reference counting).
    """
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def guard_holds(guard: Guard, letter: frozenset[str] | set[str]) -> bool:
    """Whether the letter (the set of atoms true at one instant) satisfies the DNF guard."""
    return any(all((atom in letter) == pol for atom, pol in cube) for cube in guard)


@dataclass(frozen=True, slots=True)
class Edge:
    src: State
    dst: State
    guard: Guard


@dataclass(frozen=True, eq=False)
class EdgeTable(Sequence[Edge]):
    """Edges as columns: edge i goes `src[i] -> dst[i]`; its guard's cubes are rows
    `cube_start[i]:cube_start[i + 1]` of `cubes`, where `cubes[c, v]` is 1 (atoms[v]), 0 (!atoms[v]) or
    -1 (atoms[v] absent). Literals come out sorted by atom name, cubes in stored order."""

    atoms: tuple[str, ...]
    src: np.ndarray
    dst: np.ndarray
    cube_start: np.ndarray
    cubes: np.ndarray
    _made: list[tuple[Edge, ...]] = field(default_factory=list, repr=False)

    def __post_init__(self) -> None:
        for column in (self.src, self.dst, self.cube_start, self.cubes):
            column.flags.writeable = False  # frozen like the rest of the DFA

    def __len__(self) -> int:
        return len(self.src)

    @classmethod
    def from_edges(cls, atoms: tuple[str, ...], edges: Iterable[Edge]) -> EdgeTable:
        """The table of `edges`, which it then reads back exactly as given."""
        edges = tuple(edges)
        column = {a: v for v, a in enumerate(atoms)}
        rows: list[list[int]] = []
        for e in edges:
            for cube in e.guard:
                row = [-1] * len(atoms)
                for atom, positive in cube:
                    if atom not in column:
                        raise ValueError(
                            f"the guard of edge {e.src} -> {e.dst} uses {atom!r}, not one of {atoms}"
                        )
                    row[column[atom]] = int(positive)
                rows.append(row)
        table = cls(
            atoms,
            np.asarray([e.src for e in edges], dtype=np.int32),
            np.asarray([e.dst for e in edges], dtype=np.int32),
            np.cumsum([0, *(len(e.guard) for e in edges)]),
            np.asarray(rows, dtype=np.int8).reshape(len(rows), len(atoms)),
        )
        table._made.append(edges)
        return table

    def _guard_cubes(self, rows: list[list[int]]) -> list[Cube]:
        """Cube rows as literal tuples, literals sorted by atom name."""
        atoms = self.atoms
        by_name = sorted(range(len(atoms)), key=atoms.__getitem__)
        literals = [((atoms[v], False), (atoms[v], True)) for v in range(len(atoms))]
        return [tuple(literals[v][r[v]] for v in by_name if r[v] >= 0) for r in rows]

    def _edge(self, i: int) -> Edge:
        guard = self._guard_cubes(self.cubes[self.cube_start[i] : self.cube_start[i + 1]].tolist())
        return Edge(int(self.src[i]), int(self.dst[i]), tuple(guard))

    def materialised(self) -> tuple[Edge, ...]:
        """All edges as `Edge` objects (made once, then kept)."""
        if not self._made:
            with paused_cycle_collection():
                cubes, bounds = self._guard_cubes(self.cubes.tolist()), self.cube_start.tolist()
                self._made.append(
                    tuple(
                        Edge(s, d, tuple(cubes[bounds[i] : bounds[i + 1]]))
                        for i, (s, d) in enumerate(zip(self.src.tolist(), self.dst.tolist(), strict=True))
                    )
                )
        return self._made[0]

    @overload
    def __getitem__(self, i: int) -> Edge: ...
    @overload
    def __getitem__(self, i: slice) -> tuple[Edge, ...]: ...
    def __getitem__(self, i: int | slice) -> Edge | tuple[Edge, ...]:
        if isinstance(i, slice) or self._made:
            return self.materialised()[i]
        if not -len(self) <= i < len(self):
            raise IndexError(i)
        return self._edge(i % len(self))

    def __iter__(self) -> Iterator[Edge]:
        return iter(self.materialised())

    def leaving(self, state: int) -> tuple[Edge, ...]:
        """The edges from `state` (found with numpy; only those are built)."""
        return tuple(self[int(i)] for i in np.flatnonzero(self.src == state))

    def __eq__(self, other: object) -> bool:
        if isinstance(other, EdgeTable | tuple):
            return self.materialised() == tuple(other)
        return NotImplemented

    def __hash__(self) -> int:
        return hash(self.materialised())


@dataclass(frozen=True, slots=True)
class DFA:
    atoms: tuple[str, ...]
    num_states: Annotated[int, Range(1, 1_000_000)]
    initial: State
    accepting: frozenset[State]
    edges: Sequence[Edge]  # given as any sequence of `Edge`s, kept as an `EdgeTable`

    def __post_init__(self) -> None:
        if not isinstance(self.edges, EdgeTable):
            object.__setattr__(self, "edges", EdgeTable.from_edges(self.atoms, self.edges))

    def out_edges(self, state: int) -> tuple[Edge, ...]:
        return self.edges.leaving(state)  # type: ignore[attr-defined]

    def step(self, state: int, letter: Iterable[str]) -> int:
        """The successor of `state` on `letter`; atoms outside the DFA's alphabet are ignored."""
        letter = frozenset(letter)
        for e in self.out_edges(state):
            if guard_holds(e.guard, letter):
                return e.dst
        raise ValueError(f"DFA is incomplete: no edge from state {state} on {sorted(letter)}")

    def run(self, trace: Iterable[Iterable[str]]) -> int:
        state = self.initial
        for letter in trace:
            state = self.step(state, letter)
        return state

    def accepts(self, trace: Iterable[Iterable[str]]) -> bool:
        """Acceptance of a non-empty trace."""
        trace = list(trace)
        if not trace:
            raise ValueError("LTLf semantics here are over non-empty traces")
        return self.run(trace) in self.accepting

    def to_json(self) -> dict[str, Any]:
        return {
            "atoms": list(self.atoms),
            "num_states": self.num_states,
            "initial": self.initial,
            "accepting": sorted(self.accepting),
            "edges": [
                {"src": e.src, "dst": e.dst, "guard": [[[a, p] for a, p in cube] for cube in e.guard]}
                for e in self.edges
            ],
        }

    @staticmethod
    def from_json(data: Mapping[str, Any]) -> DFA:
        return DFA(
            atoms=tuple(data["atoms"]),
            num_states=int(data["num_states"]),
            initial=int(data["initial"]),
            accepting=frozenset(int(s) for s in data["accepting"]),
            edges=tuple(
                Edge(
                    int(e["src"]),
                    int(e["dst"]),
                    tuple(tuple((str(a), bool(p)) for a, p in cube) for cube in e["guard"]),
                )
                for e in data["edges"]
            ),
        )
