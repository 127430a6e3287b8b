"""The letters an environment can produce: sets of propositions true at one step.

`events_per_step=k` allows at most k propositions per step (k=1: the empty letter and the singletons, the
common case of an environment that reports one event at a time); `None` allows every subset of the atoms.
The order is fixed: by size, then lexicographically by position in `atoms` (so ∅ first, then each atom in
order).
"""

from __future__ import annotations

from itertools import combinations


def possible_letters(atoms: tuple[str, ...], events_per_step: int | None) -> tuple[frozenset[str], ...]:
    if events_per_step is not None and events_per_step < 0:
        raise ValueError(f"events_per_step must be >= 0 or None, not {events_per_step}")
    top = len(atoms) if events_per_step is None else min(events_per_step, len(atoms))
    return tuple(frozenset(c) for size in range(top + 1) for c in combinations(atoms, size))
