"""Selection: the sequence curriculum (argmin of the mean jump) and the graph curriculum (max_tasks sub-DAG).

Sequence: without task patterns, the exact min-plus passes of `solver.dag.argmin_sequence` (milliseconds).
Otherwise, or with method="milp", one MILP per trace path gives its least mean jump; the best path wins (ties
within `TIE_TOL`: the lowest index). A second MILP on that path, constrained to that optimum, picks the
lexicographically smallest configurations — the tie-break `solver.candidates` states — and a third
(lexicographically largest) tells whether the choice was a tie. Graph (objective "jump"): first
`solver.subdag.best_subdag`, the same model and tie-break solved by min-sum elimination per set of kept paths,
which answers when it can prove its answer exact (no task patterns, no binding η); otherwise one MILP
(`solver.formulate.graph_problem`), then a second with the kept paths fixed and the total held at its
optimum that picks the smallest tasks (least Σ rank / domain size), so the plan does not hang on solver
internals. Every score reported is recomputed exactly from the chosen
configurations by `solver.similarity.Scorer`, never read back from a solver.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from solver.candidates import Lowest
from solver.formulate import Formulation, graph_problem, lexicographic_objective, sequence_problem
from solver.instance import Config, Instance
from solver.milp import DEFAULT_BACKEND, Solution, solve
from solver.similarity import Scorer

SOLVE_TOL = 1e-7  # slack on a fixed optimum when re-solving for the tie-break (solver feasibility tolerance)


class SearchError(ValueError):
    """The search found nothing to return; `reason` is one of "infeasible", "eta", "constraints"; `setting`
    names the curriculum setting at fault (a model key, e.g. "curriculum.max_tasks")."""

    def __init__(self, reason: str, message: str, setting: str = "curriculum"):
        super().__init__(message)
        self.reason = reason
        self.setting = setting


@dataclass(frozen=True, slots=True)
class SequenceResult:
    path: int
    configs: tuple[Config, ...]
    score: float
    tie: bool  # whether another candidate reaches the same score
    backend: str
    status: str


@dataclass(frozen=True, slots=True)
class GraphResult:
    kept: tuple[int, ...]  # kept path indices
    configs: dict[int, Config]  # slot → configuration, for the slots on kept paths
    scores: dict[int, float]  # kept path → mean jump
    objective: float  # Σ mean jump over kept paths
    backend: str
    status: str


def _configs(f: Formulation, x: np.ndarray, slots: tuple[int, ...]) -> tuple[Config, ...]:
    return tuple(f.tasks[s].values(x) for s in slots)


def _exact_ranges(inst: Instance, scorer: Scorer, kept: tuple[int, ...], configs: dict[int, Config]):
    """The MILP's configurations with each wide integer parameter set to its exact least optimum
    (`solver.intervals.refine`); unchanged when no domain is an `IntRange`."""
    if not inst.is_wide():
        return configs
    from solver.intervals import refine

    return refine(inst, scorer, kept, configs)


def _exact_path(inst: Instance, scorer: Scorer, path: int, configs: tuple[Config, ...]) -> tuple[Config, ...]:
    slots = inst.paths[path].slots
    got = _exact_ranges(inst, scorer, (path,), dict(zip(slots, configs, strict=True)))
    return tuple(got[s] for s in slots)


def _solve_or_raise(f: Formulation, backend: str) -> Solution:
    sol = solve(f.model, backend)
    if sol.status != "optimal":
        raise RuntimeError(f"solver returned {sol.status}")
    return sol


def _patterns_admit(inst: Instance, path: int) -> bool:
    """A path without slots has only the target: source-task patterns are met iff none is required."""
    return bool(inst.paths[path].slots) or not inst.require


def _tie_break(
    inst: Instance, f: Formulation, path: int, bound: float, backend: str, sign: float
) -> Solution:
    """Among configurations with mean jump ≤ bound: lexicographically smallest (sign 1) or largest (−1)."""
    n = inst.paths[path].num_tasks
    expr, const = f.path_jump_sums[path]
    f.model.add({v: a / n for v, a in expr.items()}, hi=bound - const / n)
    encs = [f.tasks[s] for s in inst.paths[path].slots]
    weights = lexicographic_objective(encs)
    if weights is None:
        weights = {}
        for e in encs:
            for expr, size in e.ranks:
                for v, a in expr.items():
                    weights[v] = weights.get(v, 0.0) + a / size
    f.model.objective = {v: sign * w for v, w in weights.items()}
    return _solve_or_raise(f, backend)


def sequence(
    inst: Instance,
    jump: str,
    backend: str = DEFAULT_BACKEND,
    max_tasks: int | None = None,
    method: str = "auto",
    objective: str = "jump",
    eta: float | None = None,
) -> SequenceResult:
    """method "auto": the exact min-plus passes (`solver.dag.argmin_sequence`) unless the model has task
    patterns, continuous parameters or integer ranges too wide to list, then the MILP; "milp" forces the MILP
    (both are checked against the exhaustive oracle). objective "cost": the graph MILP with one kept path
    (least predicted cost with mean jump ≤ η, then least mean jump, then smallest tasks); `tie` is then not
    computed (False)."""
    if objective == "cost":
        k = max_tasks if max_tasks is not None else max(1, len(inst.slots))
        g = graph(inst, jump, eta, k, None, backend, objective="cost", max_paths=1)
        (path,) = g.kept
        configs = tuple(g.configs[s] for s in inst.paths[path].slots)
        return SequenceResult(path, configs, g.scores[path], False, g.backend, g.status)
    if method == "auto" and not (inst.require or inst.forbid or inst.is_continuous()):
        if not inst.paths:
            raise SearchError("infeasible", "no trace path has a feasible task at every node")
        from solver import dag, intervals

        if inst.is_wide():  # integer ranges as intervals: exact per-parameter descent, else the MILP
            got = intervals.argmin_sequence(inst, jump, max_tasks)
            if got is None and any(len(p.slots) <= (max_tasks or len(p.slots)) for p in inst.paths):
                return _sequence_milp(inst, jump, backend, max_tasks)
        else:
            got = dag.argmin_sequence(inst, jump, max_tasks)
        if got is None:
            raise SearchError(
                "constraints",
                f"every trace path needs more than max_tasks = {max_tasks} source tasks",
                "curriculum.max_tasks",
            )
        return SequenceResult(got.path, got.configs, got.score, got.tie, "min-plus", "optimal")
    return _sequence_milp(inst, jump, backend, max_tasks)


def _sequence_milp(inst: Instance, jump: str, backend: str, max_tasks: int | None) -> SequenceResult:
    if not inst.paths:
        raise SearchError("infeasible", "no trace path has a feasible task at every node")
    scorer = Scorer.of(inst, jump)
    lowest: Lowest[int] = Lowest()
    for i, p in enumerate(inst.paths):
        if max_tasks is not None and len(p.slots) > max_tasks:
            continue
        if not _patterns_admit(inst, i):
            continue
        if not p.slots:
            score = 0.0
        else:
            f = sequence_problem(inst, scorer, i)
            sol = solve(f.model, backend)
            if sol.status == "infeasible":  # the task patterns rule this path out
                continue
            if sol.status != "optimal":
                raise RuntimeError(f"solver returned {sol.status}")
            score = scorer.mean_jump(i, _exact_path(inst, scorer, i, _configs(f, sol.x, p.slots)))
        lowest.offer(score, i)
    if lowest.score is None or lowest.item is None:
        if inst.require or inst.forbid:
            raise SearchError("constraints", "no candidate meets the curriculum's require / forbid patterns")
        raise SearchError(
            "constraints",
            f"every trace path needs more than max_tasks = {max_tasks} source tasks",
            "curriculum.max_tasks",
        )
    score, path, path_tie = lowest.score, lowest.item, lowest.tie
    slots = inst.paths[path].slots
    if not slots:
        return SequenceResult(path, (), 0.0, path_tie, backend, "optimal")
    n = inst.paths[path].num_tasks
    results = []
    for sign in (1.0, -1.0):
        f = sequence_problem(inst, scorer, path)
        sol = _tie_break(inst, f, path, score + SOLVE_TOL / n, backend, sign)
        results.append((_configs(f, sol.x, slots), sol))
    (low, sol), (high, _) = results
    tie = path_tie or low != high  # the MILP's own extremes (refining both would make them equal)
    low = _exact_path(inst, scorer, path, low)
    return SequenceResult(path, low, scorer.mean_jump(path, low), tie, sol.backend, sol.status)


def _least_jump_at_cost(f: Formulation, sol: Solution, backend: str) -> Solution:
    """Second stage of objective "cost": the predicted cost held at its optimum, most kept paths, then the
    least total mean jump (the "jump" objective)."""
    total = sum(sol.x[k] for k in f.costs.values()) / f.cost_scale
    f.model.add({k: 1.0 / f.cost_scale for k in f.costs.values()}, hi=total + SOLVE_TOL)
    f.model.objective = dict(f.jump_objective)
    again = solve(f.model, backend)
    return again if again.status == "optimal" else sol


def _smallest_tasks(
    inst: Instance, f: Formulation, sol: Solution, kept: tuple[int, ...], backend: str
) -> Solution:
    """Tie-break of the graph MILP: with the kept paths fixed and Σ mean jump held at its optimum, the
    smallest tasks (least Σ rank / domain size over the used slots' listed parameters)."""
    for i, y in f.kept.items():
        f.model.lb[y] = f.model.ub[y] = 1.0 if i in kept else 0.0
    total = sum(sol.x[w] for w in f.means.values())
    f.model.add({w: 1.0 for w in f.means.values()}, hi=total + SOLVE_TOL * len(f.means))
    weights: dict[int, float] = {}
    for s in sorted({s for i in kept for s in inst.paths[i].slots}):
        for expr, size in f.tasks[s].ranks:
            for v, a in expr.items():
                weights[v] = weights.get(v, 0.0) + a / size
    f.model.objective = weights
    again = solve(f.model, backend)
    return again if again.status == "optimal" else sol


def graph(
    inst: Instance,
    jump: str,
    eta: float | None,
    max_tasks: int,
    min_tasks: int | None = None,
    backend: str = DEFAULT_BACKEND,
    objective: str = "jump",
    max_paths: int | None = None,
    method: str = "auto",
) -> GraphResult:
    """objective "jump": most kept paths, then least Σ mean jump; "cost": least predicted cost of the source
    tasks (`solver.cost`), then most kept paths, then least Σ mean jump. Each kept path's mean ≤ η.
    method "auto": objective "jump" by `solver.subdag.best_subdag` where it proves its answer, else the MILP;
    "milp" forces the MILP (both are checked against the brute force, and against each other)."""
    if objective not in ("jump", "cost"):
        raise ValueError(f"objective must be 'jump' or 'cost', not {objective!r}")
    if method not in ("auto", "milp"):
        raise ValueError(f"method must be 'auto' or 'milp', not {method!r}")
    if not inst.paths:
        raise SearchError("infeasible", "no trace path has a feasible task at every node")
    if min_tasks is not None and min_tasks > max_tasks:
        raise SearchError(
            "constraints", f"min_tasks = {min_tasks} exceeds max_tasks = {max_tasks}", "curriculum.max_tasks"
        )
    if min_tasks is not None and min_tasks > len(inst.slots):
        raise SearchError(
            "constraints", f"min_tasks = {min_tasks} exceeds the {len(inst.slots)} possible tasks"
        )
    scorer = Scorer.of(inst, jump)
    limit = float("inf") if eta is None else float(eta)
    if method == "auto" and objective == "jump":
        from solver.subdag import best_subdag

        got = best_subdag(inst, scorer, limit, max_tasks, min_tasks, max_paths)
        if got is not None:
            return GraphResult(got.kept, got.configs, got.means, got.total, "min-plus", "optimal")
    f = graph_problem(inst, scorer, limit, max_tasks, min_tasks, objective, max_paths)
    sol = solve(f.model, backend)
    if sol.status != "optimal" and objective == "cost":
        raise SearchError("eta", f"no candidate has a mean jump ≤ η = {eta} within the task limits")
    if sol.status != "optimal":
        raise SearchError(
            "constraints", "the curriculum constraints (task counts, require / forbid) admit no sub-DAG"
        )
    if objective == "cost":
        sol = _least_jump_at_cost(f, sol, backend)
    kept = tuple(i for i, y in sorted(f.kept.items()) if sol.x[y] > 0.5)
    if kept:
        sol = _smallest_tasks(inst, f, sol, kept, backend)
    slots = sorted({s for i in kept for s in inst.paths[i].slots})
    configs = _exact_ranges(inst, scorer, kept, {s: f.tasks[s].values(sol.x) for s in slots})
    scores = {i: scorer.mean_jump(i, tuple(configs[s] for s in inst.paths[i].slots)) for i in kept}
    if not kept:
        if all(len(set(p.slots)) > max_tasks for p in inst.paths):
            raise SearchError(
                "constraints",
                f"every trace path needs more than max_tasks = {max_tasks} source tasks",
                "curriculum.max_tasks",
            )
        also = " and honours the forbid patterns" if inst.forbid else ""
        raise SearchError("eta", f"no candidate has a mean jump ≤ η = {eta}{also}")
    bad = [i for i, v in scores.items() if v > limit + SOLVE_TOL]
    if bad:
        raise RuntimeError(f"solver kept paths {bad} above η")
    return GraphResult(kept, configs, scores, float(sum(scores.values())), sol.backend, sol.status)
