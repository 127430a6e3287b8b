"""The search's choice in vertex ids: which source tasks, which edges, which kept paths (`Selection`).

A source task's id is "n<DFA node>" ("n<node>_<k>" when one node has several slots), the target's is
"target"; a chain copy (`tasks_per_node`) equal to the previous copy is that copy's vertex. The sequence is
`solver.search.sequence`'s argmin, the graph `solver.search.graph`'s sub-DAG of at most `max_tasks` source
tasks (default `DEFAULT_MAX_TASKS`), and `minimise = total` `solver.total`'s least predicted total (a
sequence is its one-path case).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

from agcl_dsl.model import Model
from solver import search
from solver.errors import error_at
from solver.instance import Config, Instance
from solver.similarity import Scorer
from solver.total_cost import CostModel

DEFAULT_MAX_TASKS = 6


def max_tasks_of(model: Model) -> int | None:
    """The bound on a curriculum's source tasks: `max_tasks`, for a graph `DEFAULT_MAX_TASKS` when unset."""
    cur = model.curriculum
    if cur.max_tasks is None and cur.kind == "graph":
        return DEFAULT_MAX_TASKS
    return cur.max_tasks


def vertex_ids(inst: Instance) -> dict[int, str]:
    by_node: dict[int, list[int]] = {}
    for i, s in enumerate(inst.slots):
        if s.copy == 0:
            by_node.setdefault(s.node, []).append(i)
    ids = {}
    for node, slots in by_node.items():
        for k, s in enumerate(slots):
            ids[s] = f"n{node}" if len(slots) == 1 else f"n{node}_{k}"
    for p in inst.paths:  # copy c of a chain (tasks_per_node): its first task's id and "c<c>"
        first = -1
        for s in p.slots:
            if inst.slots[s].copy == 0:
                first = s
            else:
                ids[s] = f"{ids[first]}c{inst.slots[s].copy}"
    return ids


@dataclass(frozen=True, slots=True)
class Selection:
    """What the search chose, in vertex ids: tasks, edges, kept paths, and the solver's account."""

    chosen: dict[str, tuple[int | None, Config]]  # vertex id → (slot, configuration); the target: (None, ())
    edges: tuple[tuple[str, str], ...]
    kept: tuple[int, ...]
    objective: float
    status: str
    backend: str
    tie: bool
    slot_ids: dict[int, str] = dataclasses.field(default_factory=dict)  # chosen slot → its vertex id


def _chain_ids(inst: Instance, ids: dict[int, str], configs: dict[int, Config]) -> dict[int, str]:
    """The vertex id of every chosen slot: a chain copy (`tasks_per_node`) whose configuration equals the
    previous copy's is the same task, so it is that task's vertex (equal tasks are one vertex, as the paper
    merges them). A copy's only predecessor is the previous copy, so this never closes a cycle; without
    chains every slot keeps its own id."""
    out = {s: ids[s] for s in configs}
    for p in inst.paths:
        for a, b in zip(p.slots, p.slots[1:], strict=False):
            if b in configs and inst.slots[b].copy and configs[b] == configs[a]:
                out[b] = out[a]
    return out


def _path_edges(slot_ids: dict[int, str], slots: tuple[int, ...]) -> list[tuple[str, str]]:
    seq = [slot_ids[s] for s in slots] + ["target"]
    return [(a, b) for a, b in zip(seq, seq[1:], strict=False) if a != b]


def select_sequence(inst: Instance, model: Model, ids: dict[int, str], backend: str) -> Selection:
    cur = model.curriculum
    res = search.sequence(inst, cur.jump, backend, cur.max_tasks, objective=cur.minimise, eta=cur.eta)
    slots = inst.paths[res.path].slots
    slot_ids = _chain_ids(inst, ids, dict(zip(slots, res.configs, strict=True)))
    chosen: dict[str, tuple[int | None, Config]] = {}
    for s, c in zip(slots, res.configs, strict=True):
        chosen.setdefault(slot_ids[s], (s, c))
    chosen["target"] = (None, ())
    edges = tuple(_path_edges(slot_ids, slots))
    return Selection(chosen, edges, (res.path,), res.score, res.status, res.backend, res.tie, slot_ids)


def _total_result(inst: Instance, model: Model, cm: CostModel) -> search.GraphResult:
    """`minimise = total` (solver.total): a sequence is the one-path case of the same search."""
    from solver.total import NoModel, TotalQuery, best_total

    cur = model.curriculum
    k = max_tasks_of(model)
    seq = cur.kind == "sequence"
    bound = k if k is not None else max(1, len(inst.slots))
    try:
        got = best_total(
            TotalQuery(
                inst,
                Scorer.of(inst, cur.jump),
                cm,
                model.environment.id,
                cur.eta,
                bound,
                None if seq else cur.min_tasks,
                1 if seq else None,
            )
        )
    except NoModel as e:
        raise error_at(
            model,
            "E105",
            f"`minimise = total` needs a cost model that predicts these tasks: {e}",
            "curriculum.minimise",
            "use `minimise = jump`, or a model for this environment (`--cost-model FILE`)",
        ) from None
    if got is None:
        raise search.SearchError(
            "eta", f"no candidate has a mean jump ≤ η = {cur.eta} within the task limits"
        )
    total = sum(got.means.values())
    return search.GraphResult(got.kept, got.configs, got.means, total, "branch-and-bound", "optimal")


def select_graph(
    inst: Instance, model: Model, ids: dict[int, str], backend: str, cm: CostModel | None = None
) -> Selection:
    cur = model.curriculum
    k = max_tasks_of(model)
    if cur.minimise == "total":
        assert cm is not None
        res = _total_result(inst, model, cm)
    else:
        assert k is not None
        res = search.graph(inst, cur.jump, cur.eta, k, cur.min_tasks, backend, objective=cur.minimise)
    slot_ids = _chain_ids(inst, ids, res.configs)
    edges: set[tuple[str, str]] = set()
    for i in res.kept:
        edges.update(_path_edges(slot_ids, inst.paths[i].slots))
    chosen: dict[str, tuple[int | None, Config]] = {
        ids[s]: (s, res.configs[s])
        for s in sorted(res.configs, key=lambda s: ids[s])
        if slot_ids[s] == ids[s]
    }
    chosen["target"] = (None, ())
    # the paper score telescopes: a kept path's mean depends on its first task only, the others are free
    free = [inst.slots[s] for i in res.kept for s in inst.paths[i].slots[1:]]
    tie = (
        cur.jump == "paper"
        and cur.minimise != "total"
        and any(s.is_continuous() or s.size() > 1 for s in free)
    )
    return Selection(
        chosen, tuple(sorted(edges)), res.kept, res.objective, res.status, res.backend, tie, slot_ids
    )


Select = Callable[[Instance, Model, dict[int, str], str], Selection]


def selector(model: Model, cm: CostModel | None = None) -> Select:
    """The selection the model asks for: least predicted total (`cm`), else its sequence or graph."""
    if model.curriculum.minimise == "total":

        def select(inst: Instance, model: Model, ids: dict[int, str], backend: str) -> Selection:
            return select_graph(inst, model, ids, backend, cm)

        return select
    return select_sequence if model.curriculum.kind == "sequence" else select_graph
