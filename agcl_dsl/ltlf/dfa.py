"""The DFA data type every later stage consumes (solver, plan.json, runtime product).

Guards are symbolic: a guard is a DNF over the DFA's atoms, a tuple of cubes, each cube a tuple of
(atom, polarity) literals sorted by atom. `()` is false, `((),)` is true. The DFA is complete and
deterministic: for every state, the guards of its outgoing edges are pairwise disjoint and cover every
letter of 2^atoms.
There is at most one edge per (src, dst) pair. States are numbered canonically (0 is the initial state, the
rest in breadth-first order over edges sorted by destination), so one formula always gives one numbered DFA.
A non-empty trace σ1…σn is accepted iff the run from `initial` reading σ1…σn ends in `accepting`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

Literal = tuple[str, bool]
Cube = tuple[Literal, ...]
Guard = tuple[Cube, ...]

TRUE_GUARD: Guard = ((),)
FALSE_GUARD: Guard = ()


def guard_holds(guard: Guard, letter: frozenset[str] | set[str]) -> bool:
    """Whether the letter (the set of atoms true at one instant) satisfies the DNF guard."""
    return any(all((atom in letter) == pol for atom, pol in cube) for cube in guard)


@dataclass(frozen=True, slots=True)
class Edge:
    src: int
    dst: int
    guard: Guard


@dataclass(frozen=True, slots=True)
class DFA:
    atoms: tuple[str, ...]
    num_states: int
    initial: int
    accepting: frozenset[int]
    edges: tuple[Edge, ...]

    def out_edges(self, state: int) -> tuple[Edge, ...]:
        return tuple(e for e in self.edges if e.src == state)

    def step(self, state: int, letter: Iterable[str]) -> int:
        """The successor of `state` on `letter`; atoms outside the DFA's alphabet are ignored."""
        letter = frozenset(letter)
        for e in self.edges:
            if e.src == state and guard_holds(e.guard, letter):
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
