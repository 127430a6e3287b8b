"""Language questions on a DFA over non-empty traces: emptiness, universality, equivalence, explicit tables.

`letters=None` means every letter of 2^atoms and is answered symbolically (a guard is usable iff it is not the
false guard; two guards overlap iff two of their cubes agree), so no 2^|AP| enumeration happens.
"""

from __future__ import annotations

from collections.abc import Sequence

from agcl_dsl.ltlf.dfa import DFA, Edge, Guard, guard_holds

Letters = Sequence[frozenset[str]] | None


def _usable(guard: Guard, letters: Letters) -> bool:
    if letters is None:
        return bool(guard)
    return any(guard_holds(guard, x) for x in letters)


def _reachable_after_one_step(dfa: DFA, letters: Letters) -> set[int]:
    succ: dict[int, set[int]] = {}
    for e in dfa.edges:
        if _usable(e.guard, letters):
            succ.setdefault(e.src, set()).add(e.dst)
    seen: set[int] = set()
    stack = sorted(succ.get(dfa.initial, ()))
    seen.update(stack)
    while stack:
        for d in succ.get(stack.pop(), ()):
            if d not in seen:
                seen.add(d)
                stack.append(d)
    return seen


def is_empty(dfa: DFA, letters: Letters = None) -> bool:
    """No non-empty trace over `letters` is accepted."""
    return not (_reachable_after_one_step(dfa, letters) & dfa.accepting)


def is_universal(dfa: DFA, letters: Letters = None) -> bool:
    """Every non-empty trace over `letters` is accepted."""
    return _reachable_after_one_step(dfa, letters) <= dfa.accepting


def restrict(dfa: DFA, accepting: frozenset[int]) -> DFA:
    """The same states and edges with another accepting set."""
    outside = sorted(s for s in accepting if not 0 <= s < dfa.num_states)
    if outside:
        raise ValueError(f"accepting states {outside} are not states of the DFA (0..{dfa.num_states - 1})")
    return DFA(dfa.atoms, dfa.num_states, dfa.initial, frozenset(accepting), dfa.edges)


def _out_edges(dfa: DFA) -> list[list[Edge]]:
    """The edges leaving each state, grouped in one pass over the edges."""
    out: list[list[Edge]] = [[] for _ in range(dfa.num_states)]
    for e in dfa.edges:
        out[e.src].append(e)
    return out


def _step(out_edges: list[list[Edge]], s: int, letter: frozenset[str]) -> int:
    for e in out_edges[s]:
        if guard_holds(e.guard, letter):
            return e.dst
    raise ValueError(f"DFA is incomplete: no edge from state {s} on {sorted(letter)}")


def transition_table(dfa: DFA, letters: Sequence[frozenset[str]]) -> tuple[tuple[int, ...], ...]:
    """`table[state][i]`: the successor of `state` on `letters[i]`."""
    out_edges = _out_edges(dfa)
    return tuple(tuple(_step(out_edges, s, x) for x in letters) for s in range(dfa.num_states))


def _overlap(a: Guard, b: Guard) -> bool:
    """Some letter satisfies both guards."""
    for ca in a:
        lits = dict(ca)
        for cb in b:
            if all(lits.get(atom, pol) == pol for atom, pol in cb):
                return True
    return False


def equivalent(d1: DFA, d2: DFA, letters: Letters = None) -> bool:
    """Whether the DFAs accept the same non-empty traces over `letters` (product reachability)."""
    outs1, outs2 = _out_edges(d1), _out_edges(d2)

    def successors(p: tuple[int, int]) -> set[tuple[int, int]]:
        if letters is not None:
            return {(_step(outs1, p[0], x), _step(outs2, p[1], x)) for x in letters}
        return {(e1.dst, e2.dst) for e1 in outs1[p[0]] for e2 in outs2[p[1]] if _overlap(e1.guard, e2.guard)}

    start = (d1.initial, d2.initial)
    seen: set[tuple[int, int]] = set()
    stack = sorted(successors(start))
    seen.update(stack)
    while stack:
        pair = stack.pop()
        if (pair[0] in d1.accepting) != (pair[1] in d2.accepting):
            return False
        for nxt in successors(pair):
            if nxt not in seen:
                seen.add(nxt)
                stack.append(nxt)
    return True
