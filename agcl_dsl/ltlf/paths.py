"""Trace paths: the acyclic routes from the initial DFA state to acceptance, the input of the curriculum
search.

A path starts at the initial node, follows edges usable by at least one possible letter (self-loops are
ignored: staying in a node is not progress), never revisits a node, and ends at the *first* accepting
node it reaches after at least one edge (reaching acceptance completes the task, so no path continues
through one). Paths come in lexicographic order of their node sequences. Each edge carries the possible
letters that take it, in the order of `letters`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from agcl_dsl.ltlf.dfa import DFA, guard_holds

DEFAULT_PATH_LIMIT = 10_000


class PathLimitExceeded(Exception):
    """More trace paths than the limit allows."""

    def __init__(self, limit: int) -> None:
        self.limit = limit
        super().__init__(
            f"the objective's automaton has more than {limit} trace paths to acceptance; "
            f"simplify the objective or raise the path limit (limit=...)"
        )


@dataclass(frozen=True, slots=True)
class TracePath:
    nodes: tuple[int, ...]
    letters: tuple[tuple[frozenset[str], ...], ...]


def usable_edges(dfa: DFA, letters: Sequence[frozenset[str]]) -> dict[int, list[tuple[int, tuple]]]:
    """src -> [(dst, letters taking src->dst)] over non-self-loop edges some letter takes, by destination."""
    out: dict[int, list[tuple[int, tuple]]] = {s: [] for s in range(dfa.num_states)}
    for e in sorted(dfa.edges, key=lambda e: (e.src, e.dst)):
        if e.src != e.dst:
            taking = tuple(x for x in letters if guard_holds(e.guard, x))
            if taking:
                out[e.src].append((e.dst, taking))
    return out


def _co_reachable(dfa: DFA, succ: dict[int, list[tuple[int, tuple]]]) -> set[int]:
    pred: dict[int, list[int]] = {s: [] for s in range(dfa.num_states)}
    for s, outs in succ.items():
        for d, _ in outs:
            pred[d].append(s)
    seen = set(dfa.accepting)
    stack = list(seen)
    while stack:
        for p in pred[stack.pop()]:
            if p not in seen:
                seen.add(p)
                stack.append(p)
    return seen


def trace_paths(
    dfa: DFA, letters: Sequence[frozenset[str]], limit: int = DEFAULT_PATH_LIMIT
) -> tuple[TracePath, ...]:
    succ = usable_edges(dfa, letters)
    alive = _co_reachable(dfa, succ)
    found: list[TracePath] = []
    nodes = [dfa.initial]
    labels: list[tuple[frozenset[str], ...]] = []
    on_path = {dfa.initial}
    pending = [iter(succ[dfa.initial])]
    while pending:
        step = next(pending[-1], None)
        if step is None:
            pending.pop()
            if labels:
                on_path.discard(nodes.pop())
                labels.pop()
            continue
        dst, taking = step
        if dst in on_path or dst not in alive:
            continue
        if dst in dfa.accepting:
            if len(found) == limit:
                raise PathLimitExceeded(limit)
            found.append(TracePath((*nodes, dst), (*labels, taking)))
            continue
        nodes.append(dst)
        labels.append(taking)
        on_path.add(dst)
        pending.append(iter(succ[dst]))
    return tuple(found)
