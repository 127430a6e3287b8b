"""The graph curriculum without a MILP, where that is provably exact: the sets of kept trace paths that can
be chosen, each solved by min-sum variable elimination per parameter.

The model is `solver.formulate.graph_problem` (most kept paths, then the least total mean jump, every kept
path's mean ≤ η, at most K = max_tasks source tasks) followed by the tie-break of `solver.search.graph` (the
smallest tasks: least Σ rank / domain size over the used slots). With the kept paths S fixed:
- the used slots are the union of S's slots (u_s = 1 exactly there), so Σu ≤ K and Σu ≥ min_tasks are
  properties of S alone;
- the objective Σ_{ζ∈S} mean_ζ = Σ_ζ (1/n_ζ) Σ_{steps of ζ} J is a sum over parameters (J is, see
  `solver.similarity`) and a slot's configurations are a product of per-parameter sets, so each parameter is
  an independent min-sum problem on the slot graph of S: unary terms for the step from a path's origin and the
  step into the target, one pairwise term per distinct slot → slot step (weighted by Σ 1/n over the kept
  paths that take it). Eliminating the slots one at a time (least table first) solves it exactly; the slot
  graphs of DFA paths are small and nearly trees (the largest table of the shipped examples is 25³);
- the tie-break is separable too: it is added to the same sum with weight `RANK_WEIGHT` per unit of
  rank / size, small enough to order only configurations whose jump sums tie (the MILP's second stage holds
  the total to within its 10⁻⁷ tolerance, so configurations closer than that but not tied are the one place
  the two could differ); np.argmin's first index (the smaller value) breaks what still ties, where the MILP
  leaves it to HiGHS.
The η bound couples the parameters: S's unconstrained optimum is a lower bound on its η-bounded one and equal
to it when every kept path's mean is ≤ η. A selection is returned only when it is proven: the best S (least
total; the first in lexicographic order among equal totals) of the largest size whose optimum meets η, where
no S of that size or larger whose optimum breaks η could do better by its lower bound, and where each path
alone is clearly inside or outside η. Otherwise `best_subdag` returns None and the caller solves the MILP;
also for task patterns (they couple parameters), continuous parameters, a search for the kept sets that visits
more than `MAX_KEPT_SETS` of them and tables over `TABLE_LIMIT` entries.
Which sets S are solved (`kept_sets`): only those of the largest size that qualifies (at most K used slots,
at least min_tasks, at most max_paths, no path whose optimum alone breaks η), since that size decides (its
best, or None). They are found depth first, adding paths in index order, so they come in lexicographic order
(that of `itertools.combinations`). Two prunings, both exact: a branch stops where the union of slots
exceeds K (the union only grows as paths are added, so every S that fits has all its index-ordered prefixes
fitting and is reached), and where even all the remaining paths would not reach the largest qualifying size
found so far (that size only grows, so no set of the final size is cut). With chains (`tasks_per_node`) a DFA
has many paths (45 for examples/ladder/pogo_20_k3.agcl: 2^45 subsets) but few sets fit K: 306 are visited
there and 24 sets of 4 paths solved. `MAX_KEPT_SETS` visits cover every subset of 12 paths.
A parameter whose domain is an interval (`solver.instance.IntRange`, an integer range too wide to list) is
solved per kept set by `solver.intervals.optimise_param` instead of elimination (exact under its conditions;
where they fail, the MILP).
`minimise = cost` is always the MILP (its η rows bind by design).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from solver.candidates import TIE_TOL
from solver.instance import Config, Instance, IntRange
from solver.intervals import optimise_param
from solver.minplus import pair_jumps, param_layers
from solver.similarity import Scorer

MAX_KEPT_SETS = 4096  # sets of kept paths `kept_sets` visits (2^12: all subsets of 12 paths); more: the MILP
TABLE_LIMIT = 4_000_000  # entries of one elimination table; larger: the MILP
RANK_WEIGHT = 1e-11  # weight of one unit of rank / domain size in the summed objective
ETA_MARGIN = 1e-9  # a mean this close to η (either side) is left to the MILP and its tolerances

Factor = tuple[tuple[int, ...], np.ndarray]  # (slots, table with one axis per slot, in that order)


@dataclass(frozen=True, slots=True)
class SubdagChoice:
    kept: tuple[int, ...]
    configs: dict[int, Config]  # slot → configuration, for the used slots
    means: dict[int, float]  # kept path → mean jump, recomputed by the Scorer
    total: float


def _expand(scope: tuple[int, ...], table: np.ndarray, full: tuple[int, ...]) -> np.ndarray:
    """`table` with its axes in `full` order and a length-1 axis for each slot of `full` it lacks."""
    order = sorted(range(len(scope)), key=lambda a: full.index(scope[a]))
    t = np.transpose(table, order)
    shape = [1] * len(full)
    for a in order:
        shape[full.index(scope[a])] = table.shape[a]
    return t.reshape(shape)


def _min_sum(factors: list[Factor], sizes: dict[int, int]) -> dict[int, int] | None:
    """The index per slot minimising the sum of the factors (variable elimination, exact); None when a table
    would exceed TABLE_LIMIT entries."""
    factors = list(factors)
    remaining = set(sizes)
    trace: list[tuple[int, tuple[int, ...], np.ndarray]] = []

    def table_size(v: int, factors: list[Factor]) -> tuple[int, int]:
        near = {u for scope, _ in factors if v in scope for u in scope} | {v}
        return math.prod(sizes[u] for u in near), v

    while remaining:
        v = min(remaining, key=lambda u: table_size(u, factors))
        if table_size(v, factors)[0] > TABLE_LIMIT:
            return None
        mine = [f for f in factors if v in f[0]]
        factors = [f for f in factors if v not in f[0]]
        full = (v, *sorted({u for scope, _ in mine for u in scope} - {v}))
        total = np.zeros([sizes[u] for u in full])
        for scope, table in mine:
            total = total + _expand(scope, table, full)
        trace.append((v, full[1:], np.argmin(total, axis=0)))
        factors.append((full[1:], total.min(axis=0)))
        remaining.discard(v)
    chosen: dict[int, int] = {}
    for v, rest, best in reversed(trace):
        chosen[v] = int(best[tuple(chosen[u] for u in rest)])
    return chosen


@dataclass
class _Tables:
    """The per-parameter jump tables of one instance, each computed once and shared by every kept set: a
    slot → slot step's pair table, the step from path i's origin into its first slot and the step from a
    slot into the target (unweighted; `_step_factors` weights them by 1/n per path)."""

    inst: Instance
    scorer: Scorer
    layers: dict
    pairs: dict[tuple[int, int, int], np.ndarray] = field(default_factory=dict)
    starts: dict[tuple[int, int], np.ndarray | None] = field(default_factory=dict)
    ends: dict[tuple[int, int], np.ndarray] = field(default_factory=dict)

    def pair(self, a: int, b: int, j: int) -> np.ndarray:
        if (a, b, j) not in self.pairs:
            self.pairs[(a, b, j)] = pair_jumps(self.scorer, j, self.layers[a][j], self.layers[b][j])
        return self.pairs[(a, b, j)]

    def start(self, i: int, j: int) -> np.ndarray | None:
        if (i, j) not in self.starts:
            origin = self.scorer.origin(i)
            first = self.layers[self.inst.paths[i].slots[0]][j]
            self.starts[(i, j)] = (
                None
                if origin is None
                else self.scorer.param_jump(j, origin[0][j], origin[1][j], first.t, first.g)
            )
        return self.starts[(i, j)]

    def end(self, s: int, j: int) -> np.ndarray:
        if (s, j) not in self.ends:
            last, target = self.layers[s][j], self.layers[None][j]
            self.ends[(s, j)] = self.scorer.param_jump(j, last.t, last.g, target.t[0], target.g[0])
        return self.ends[(s, j)]


def _step_factors(inst: Instance, kept: tuple[int, ...], j: int, tables: _Tables) -> list[Factor]:
    """Parameter j's terms of Σ_{ζ∈kept} mean_ζ, plus the rank tie-break of each used slot."""
    unary: dict[int, np.ndarray] = {}
    pair: dict[tuple[int, int], np.ndarray] = {}
    layers = tables.layers

    def add_unary(s: int, vec: np.ndarray) -> None:
        unary[s] = unary.get(s, 0.0) + vec

    for i in kept:
        slots = inst.paths[i].slots
        if not slots:
            continue
        w = 1.0 / inst.paths[i].num_tasks
        start = tables.start(i, j)
        if start is not None:
            add_unary(slots[0], w * start)
        for a, b in zip(slots, slots[1:], strict=False):
            pair[(a, b)] = pair.get((a, b), 0.0) + w * tables.pair(a, b, j)
        add_unary(slots[-1], w * tables.end(slots[-1], j))
    used = sorted({s for i in kept for s in inst.paths[i].slots})
    for s in used:
        d = len(layers[s][j].values)
        add_unary(s, RANK_WEIGHT * np.arange(d) / d)
    return [
        ((s,), np.broadcast_to(v, (len(layers[s][j].values),)).astype(float)) for s, v in unary.items()
    ] + [((a, b), t) for (a, b), t in pair.items()]


def _placeholders(inst: Instance) -> Instance:
    """`inst` with each `IntRange` domain replaced by its lower end, so `param_layers` lists only listed
    domains (`_solve_kept` never reads the placeholder layers: it optimises those parameters by descent)."""
    if not inst.is_wide():
        return inst
    slots = tuple(
        dataclasses.replace(
            s, domains=tuple((float(d.lo),) if isinstance(d, IntRange) else d for d in s.domains)
        )
        for s in inst.slots
    )
    return dataclasses.replace(inst, slots=slots)


def _solve_kept(inst: Instance, kept: tuple[int, ...], tables: _Tables) -> SubdagChoice | None:
    layers, scorer = tables.layers, tables.scorer
    used = sorted({s for i in kept for s in inst.paths[i].slots})
    picks: dict[int, list[float]] = {s: [] for s in used}
    for j in range(len(inst.params)):
        if any(isinstance(inst.slots[s].domains[j], IntRange) for s in used):
            got = optimise_param(inst, scorer, kept, j)  # an interval: exact descent, never listed
            if got is None:
                return None
            for s in used:
                picks[s].append(got.values[s])
            continue
        sizes = {s: len(layers[s][j].values) for s in used}
        chosen = _min_sum(_step_factors(inst, kept, j, tables), sizes)
        if chosen is None:
            return None
        for s in used:
            picks[s].append(float(layers[s][j].values[chosen[s]]))
    configs = {s: tuple(v) for s, v in picks.items()}
    means = {i: scorer.mean_jump(i, tuple(configs[s] for s in inst.paths[i].slots)) for i in kept}
    return SubdagChoice(kept, configs, means, float(sum(means.values())))


def applies(inst: Instance) -> bool:
    """Whether `best_subdag` may answer (otherwise the MILP is the only route)."""
    if inst.require or inst.forbid or inst.is_continuous():
        return False
    return bool(inst.paths)


def kept_sets(
    inst: Instance, candidates: list[int], max_tasks: int, top: int, min_tasks: int | None = None
) -> list[tuple[int, ...]] | None:
    """The sets of kept paths of the largest size among those that qualify — drawn from `candidates`
    (sorted), at most `top` paths, at most `max_tasks` distinct slots and at least `min_tasks` — in
    lexicographic order (that of `itertools.combinations`); [] when none qualifies, None past
    `MAX_KEPT_SETS` sets visited. Depth first over the paths in index order (module docstring: why no
    qualifying set is missed)."""
    slots = [frozenset(inst.paths[i].slots) for i in candidates]
    best: list[tuple[int, ...]] = []
    size = 0  # the size of the sets in `best`
    visited = 0

    def grow(chosen: tuple[int, ...], union: frozenset[int], start: int) -> bool:
        nonlocal best, size, visited
        for a in range(start, len(candidates)):
            if len(chosen) + len(candidates) - a < size:  # every path from here on would still be too few
                return True
            joined = union | slots[a]
            if len(joined) > max_tasks:
                continue
            visited += 1
            if visited > MAX_KEPT_SETS:
                return False
            here = (*chosen, candidates[a])
            if min_tasks is None or len(joined) >= min_tasks:
                if len(here) > size:
                    best, size = [], len(here)
                if len(here) == size:
                    best.append(here)
            if len(here) < top and not grow(here, joined, a + 1):
                return False
        return True

    return best if grow((), frozenset(), 0) else None


def best_subdag(
    inst: Instance,
    scorer: Scorer,
    eta: float,
    max_tasks: int,
    min_tasks: int | None = None,
    max_paths: int | None = None,
) -> SubdagChoice | None:
    """The graph curriculum (objective "jump") when it is proven without a MILP, else None (module docstring).
    `eta`: inf for no bound."""
    if not applies(inst):
        return None
    listed = _placeholders(inst)
    tables = _Tables(inst, scorer, {s: param_layers(listed, s) for s in (*range(len(inst.slots)), None)})
    n_paths = len(inst.paths)
    top = n_paths if max_paths is None else min(max_paths, n_paths)
    fits = [i for i in range(n_paths) if len(set(inst.paths[i].slots)) <= max_tasks]  # the others: never kept
    if len(fits) > MAX_KEPT_SETS:
        return None
    alone: dict[int, SubdagChoice] = {}
    for i in fits:
        got = _solve_kept(inst, (i,), tables)
        if got is None:
            return None
        alone[i] = got
    if any(eta - ETA_MARGIN < c.total <= eta + 1e-6 for c in alone.values()):
        return None
    inside = [i for i, c in alone.items() if c.total <= eta + 1e-6]  # no kept set holds the others
    sets = kept_sets(inst, inside, max_tasks, top, min_tasks)
    if sets is None:
        return None
    feasible: list[SubdagChoice] = []
    bounds: list[float] = []  # lower bounds of the kept sets whose optimum breaks η
    for kept in sets:
        got = alone[kept[0]] if len(kept) == 1 else _solve_kept(inst, kept, tables)
        if got is None:
            return None
        if all(m <= eta - ETA_MARGIN for m in got.means.values()):
            feasible.append(got)
        else:
            bounds.append(got.total)
    if not feasible:  # none qualifies, or one might meet η with other tasks: only the MILP can tell
        return None
    least = min(c.total for c in feasible)
    best = next(c for c in feasible if c.total <= least + TIE_TOL)  # the first of equal totals
    if any(b < best.total - TIE_TOL for b in bounds):
        return None
    return best
