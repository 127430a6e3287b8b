"""The paper's η-threshold DAG, computed without enumerating Ψ: forward and backward min-cost over each path.

For a path with tasks 1 … n (the last is the target) let F_k(x) be the least jump sum of a prefix ending
with x at position k and B_k(x) the least jump sum from x to the target. Some candidate through x has mean
jump ≤ η iff F_k(x) + B_k(x) ≤ η·n; an edge x → y (positions k−1, k) lies on such a candidate iff
F_{k−1}(x) + J(x, y) + B_k(y) ≤ η·n. The η-DAG (all candidates ≤ η, equal tasks merged) is the union of these
vertices and edges over the paths. Structure used: a slot's configurations are a product of per-parameter
sets and a jump is a sum of per-parameter terms, so F and B are sums of per-parameter functions, each found
by a min-plus pass over that parameter's few values. The work is Σ_k Σ_p |D_k,p|·|D_k+1,p| instead of |Ψ| =
Π_k Π_p |D_k,p|; listing the vertices and edges (`eta_dag`) is only for small instances, `count_eta_dag`
gives the size without listing.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product

import numpy as np

from solver.candidates import TIE_TOL, DagEdge, Lowest, MergedDag, TaskKey, target_key
from solver.instance import WORK_LIMIT, Config, Instance, LimitExceeded
from solver.minplus import ParamLayer, pair_jumps, param_layers
from solver.similarity import Scorer


@dataclass(frozen=True, slots=True)
class PathPass:
    """Per position k (slots then target) and parameter j: forward[k][j], backward[k][j] over layers[k][j]."""

    slots: tuple[int | None, ...]
    layers: tuple[tuple[ParamLayer, ...], ...]
    forward: tuple[tuple[np.ndarray, ...], ...]
    backward: tuple[tuple[np.ndarray, ...], ...]
    threshold: float  # η·n (+ tolerance)


def path_pass(scorer: Scorer, path: int, eta: float) -> PathPass:
    inst = scorer.instance
    if inst.is_continuous():
        raise ValueError("the min-plus passes need listed values; continuous parameters are solved as an LP")
    slots = (*inst.paths[path].slots, None)
    layers = tuple(param_layers(inst, s) for s in slots)
    nj = len(inst.params)
    start = scorer.origin(path)
    if start is None:
        first = tuple(np.zeros(len(layers[0][j].values)) for j in range(nj))
    else:
        first = tuple(
            scorer.param_jump(j, start[0][j], start[1][j], layers[0][j].t, layers[0][j].g) for j in range(nj)
        )
    fwd = [first]
    for a, b in zip(layers, layers[1:], strict=False):
        fwd.append(
            tuple((fwd[-1][j][:, None] + pair_jumps(scorer, j, a[j], b[j])).min(axis=0) for j in range(nj))
        )
    bwd = [tuple(np.zeros(len(layers[-1][j].values)) for j in range(nj))]
    for a, b in zip(reversed(layers[:-1]), reversed(layers[1:]), strict=True):
        bwd.append(
            tuple((pair_jumps(scorer, j, a[j], b[j]) + bwd[-1][j][None, :]).min(axis=1) for j in range(nj))
        )
    bwd.reverse()
    return PathPass(slots, layers, tuple(fwd), tuple(bwd), eta * len(slots) + TIE_TOL)


def best_score(instance: Instance, jump: str) -> float:
    """The least mean jump over all candidates (the sequence optimum), by the forward pass alone."""
    scorer = Scorer.of(instance, jump)
    best = np.inf
    for i, path in enumerate(instance.paths):
        pp = path_pass(scorer, i, 0.0)
        best = min(best, float(sum(f[0] for f in pp.forward[-1])) / path.num_tasks)
    return best


def _vertex_costs(pp: PathPass, k: int) -> np.ndarray:
    """F + B for every configuration at position k (configurations in lexicographic order)."""
    terms = [f + b for f, b in zip(pp.forward[k], pp.backward[k], strict=True)]
    if not terms:  # no parameters: one configuration, ()
        return np.zeros(1)
    total = terms[0]
    for t in terms[1:]:
        total = np.add.outer(total, t)
    return np.asarray(total).ravel()


def _edge_terms(scorer: Scorer, pp: PathPass, k: int) -> list[np.ndarray]:
    """Per parameter, F_{k−1} + J + B_k over its value pairs (rows: position k−1, columns: position k)."""
    out = []
    for j in range(len(scorer.instance.params)):
        a, b = pp.layers[k - 1][j], pp.layers[k][j]
        out.append(pp.forward[k - 1][j][:, None] + pair_jumps(scorer, j, a, b) + pp.backward[k][j][None, :])
    return out


def _key(instance: Instance, slot: int | None, config: Config) -> TaskKey:
    if slot is None:
        return target_key(instance)
    s = instance.slots[slot]
    return (s.node, config, s.goal_of(config))


def _configs(instance: Instance, slot: int | None) -> list[Config]:
    if slot is None:
        return [instance.target_initial]
    return list(instance.slots[slot].configs())


def eta_dag(instance: Instance, jump: str, eta: float) -> MergedDag:
    """The η-DAG vertex for vertex and edge for edge (it lists configurations: small instances only)."""
    scorer = Scorer.of(instance, jump)
    vertices: set[TaskKey] = set()
    edges: set[DagEdge] = set()
    for i in range(len(instance.paths)):
        pp = path_pass(scorer, i, eta)
        configs = [_configs(instance, s) for s in pp.slots]
        for k, s in enumerate(pp.slots):
            ok = _vertex_costs(pp, k) <= pp.threshold
            vertices.update(_key(instance, s, c) for c, keep in zip(configs[k], ok, strict=True) if keep)
        for k in range(1, len(pp.slots)):
            terms = _edge_terms(scorer, pp, k)
            index = [{v: n for n, v in enumerate(layer.values)} for layer in pp.layers[k - 1]]
            index_b = [{v: n for n, v in enumerate(layer.values)} for layer in pp.layers[k]]
            for x, y in product(configs[k - 1], configs[k]):
                total = sum(
                    t[index[j][xv], index_b[j][yv]]
                    for j, (t, xv, yv) in enumerate(zip(terms, x, y, strict=True))
                )
                if total <= pp.threshold:
                    edges.add((_key(instance, pp.slots[k - 1], x), _key(instance, pp.slots[k], y)))
    return MergedDag(frozenset(vertices), frozenset(edges), -1)


def count_at_most(terms: list[np.ndarray], threshold: float) -> int:
    """How many choices of one entry per array have a sum ≤ threshold (meet in the middle)."""
    flat = sorted((t.ravel() for t in terms), key=len)
    left, right = np.zeros(1), np.zeros(1)
    for t in flat:  # grow the smaller side, so both halves stay near √(product)
        if len(left) <= len(right):
            left = np.add.outer(left, t).ravel()
        else:
            right = np.add.outer(right, t).ravel()
    right.sort()
    return int(np.searchsorted(right, threshold - left, side="right").sum())


@dataclass(frozen=True, slots=True)
class DagSize:
    vertices: int  # exact
    edges: int  # exact when `edges_exact`, else the sum over paths (an upper bound of the merged count)
    edges_exact: bool


def count_eta_dag(instance: Instance, jump: str, eta: float) -> DagSize:
    """The η-DAG's size without listing its edges (vertices by one vectorised pass per slot)."""
    sizes = [s.size() for s in instance.slots]
    if max(sizes, default=1) > WORK_LIMIT:  # the vertex pass lists each slot's configurations
        raise LimitExceeded(
            f"counting the η-DAG lists a slot's {max(sizes):,} configurations, over the work limit of"
            f" {WORK_LIMIT:,}",
            "oomdp",
            "narrow the ranges",
        )
    scorer = Scorer.of(instance, jump)
    members: dict[int | None, np.ndarray] = {}
    edge_paths: dict[tuple[int | None, int | None], int] = {}
    edges = 0
    for i in range(len(instance.paths)):
        pp = path_pass(scorer, i, eta)
        for k, s in enumerate(pp.slots):
            ok = _vertex_costs(pp, k) <= pp.threshold
            members[s] = members[s] | ok if s in members else ok
        for k in range(1, len(pp.slots)):
            key = (pp.slots[k - 1], pp.slots[k])
            edge_paths[key] = edge_paths.get(key, 0) + 1
            edges += count_at_most(_edge_terms(scorer, pp, k), pp.threshold)
    by_task: set[TaskKey] = set()
    count = 0
    nodes = [s.node for s in instance.slots]
    shared_nodes = len(set(nodes)) != len(nodes)
    for s, ok in members.items():
        if shared_nodes and s is not None:
            by_task.update(
                _key(instance, s, c) for c, keep in zip(_configs(instance, s), ok, strict=True) if keep
            )
        else:
            count += int(ok.sum())
    exact = all(n == 1 for n in edge_paths.values()) and not shared_nodes
    return DagSize(count + len(by_task), edges, exact)


@dataclass(frozen=True, slots=True)
class DpChoice:
    path: int
    configs: tuple[Config, ...]
    score: float
    tie: bool  # another candidate reaches the same score


_PARAM_TOL = 1e-12


def _lexmin_sequence(scorer: Scorer, pp: PathPass, j: int) -> tuple[list[int], bool]:
    """Parameter j's lexicographically smallest optimal value sequence (indices) and whether it is unique."""
    layers = [layer[j] for layer in pp.layers]
    total = pp.forward[0][j] + pp.backward[0][j]
    best = total.min()
    ok = np.flatnonzero(total <= best + _PARAM_TOL)
    tie = len(ok) > 1
    seq = [int(ok[0])]
    for k in range(1, len(layers) - 1):
        u = seq[-1]
        cont = pair_jumps(scorer, j, layers[k - 1], layers[k])[u] + pp.backward[k][j]
        ok = np.flatnonzero(cont <= pp.backward[k - 1][j][u] + _PARAM_TOL)
        tie = tie or len(ok) > 1
        seq.append(int(ok[0]))
    return seq, tie


def argmin_sequence(instance: Instance, jump: str, max_tasks: int | None = None) -> DpChoice | None:
    """The sequence curriculum exactly, by the min-plus passes: least mean jump, ties broken as
    `solver.candidates` states (lowest path index, then lexicographically smallest configurations). Because a
    slot's configurations are a product and the jump a sum over parameters, the lexicographically smallest
    optimum is each parameter's own lexicographically smallest optimal sequence. No require / forbid patterns
    (they couple the parameters; `solver.search` solves those as a MILP). None when no path fits max_tasks."""
    if instance.require or instance.forbid:
        raise ValueError("task patterns need the MILP formulation")
    scorer = Scorer.of(instance, jump)
    lowest: Lowest[tuple[int, PathPass]] = Lowest()
    for i, path in enumerate(instance.paths):
        if max_tasks is not None and len(path.slots) > max_tasks:
            continue
        pp = path_pass(scorer, i, 0.0)
        lowest.offer(float(sum(f[0] for f in pp.forward[-1])) / path.num_tasks, (i, pp))
    if lowest.item is None:
        return None
    (path, pp), tie = lowest.item, lowest.tie
    slots = instance.paths[path].slots
    columns = []
    for j in range(len(instance.params)):
        seq, many = _lexmin_sequence(scorer, pp, j)
        tie = tie or many
        columns.append([float(pp.layers[k][j].values[v]) for k, v in enumerate(seq)])
    configs = tuple(tuple(col[k] for col in columns) for k in range(len(slots)))
    return DpChoice(path, configs, scorer.mean_jump(path, configs), tie)
