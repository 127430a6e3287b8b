"""The paper's Algorithm 1, literally: enumerate Ψ, score every candidate, argmin or threshold, merge.

It is the oracle for the tests and the baseline for the benchmarks, and it refuses instances with more than
`EXHAUSTIVE_LIMIT` candidates (`ExhaustiveLimitError`). The argmin's tie-break and a task's identity
(`TaskKey`) come from `solver.candidates`, shared with the searches it checks.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from itertools import product

from solver.candidates import TIE_TOL, DagEdge, MergedDag, TaskKey, task_keys
from solver.instance import Config, Instance
from solver.similarity import Scorer

EXHAUSTIVE_LIMIT = 200_000


class ExhaustiveLimitError(ValueError):
    """The instance has more candidates than the exhaustive algorithm is allowed to enumerate."""


@dataclass(frozen=True, slots=True)
class Choice:
    path: int
    configs: tuple[Config, ...]
    score: float


def candidates(instance: Instance) -> Iterator[tuple[int, tuple[Config, ...]]]:
    """Ψ: every path with every choice of one configuration per slot (lines 4–7 of Algorithm 1), less those
    that break the model's require / forbid patterns."""
    if instance.is_continuous():
        raise ExhaustiveLimitError("the exhaustive algorithm needs listed values, not continuous parameters")
    total = instance.num_candidates()
    if total > EXHAUSTIVE_LIMIT:
        raise ExhaustiveLimitError(
            f"{total} candidates exceed the exhaustive algorithm's limit of {EXHAUSTIVE_LIMIT}"
        )
    for i, path in enumerate(instance.paths):
        for configs in product(*(list(instance.slots[s].configs()) for s in path.slots)):
            if instance.admissible(configs):
                yield i, configs


def score_all(instance: Instance, jump: str) -> dict[tuple[int, tuple[Config, ...]], float]:
    """The curriculum → mean jump dictionary 𝒥 (lines 8–16)."""
    scorer = Scorer.of(instance, jump)
    return {(i, c): scorer.mean_jump(i, c) for i, c in candidates(instance)}


def argmin(scores: dict[tuple[int, tuple[Config, ...]], float]) -> Choice:
    """The sequence curriculum (lines 17–18), with the module's tie-break."""
    if not scores:
        raise ValueError("no admissible candidate")
    best = min(scores.values())
    tied = sorted(k for k, v in scores.items() if v <= best + TIE_TOL)
    path, configs = tied[0]
    return Choice(path, configs, scores[(path, configs)])


def merge(instance: Instance, scores: dict[tuple[int, tuple[Config, ...]], float], eta: float) -> MergedDag:
    """The graph curriculum (lines 19–22): T' = {ψ : mean jump ≤ η}, equal tasks merged."""
    vertices: set[TaskKey] = set()
    edges: set[DagEdge] = set()
    kept = 0
    for (path, configs), score in scores.items():
        if score > eta + TIE_TOL:
            continue
        kept += 1
        keys = task_keys(instance, path, configs)
        vertices.update(keys)
        edges.update(zip(keys, keys[1:], strict=False))
    return MergedDag(frozenset(vertices), frozenset(edges), kept)


def sequence(instance: Instance, jump: str) -> Choice:
    return argmin(score_all(instance, jump))


def eta_dag(instance: Instance, jump: str, eta: float) -> MergedDag:
    return merge(instance, score_all(instance, jump), eta)


@dataclass(frozen=True, slots=True)
class SubDag:
    kept: tuple[int, ...]
    configs: dict[int, Config]
    objective: float  # Σ mean jump over the kept paths
    cost: float = 0.0  # predicted interactions of the used slots' tasks (solver.cost)


def best_subdag(
    instance: Instance,
    jump: str,
    eta: float | None,
    max_tasks: int,
    min_tasks: int | None = None,
    objective: str = "jump",
    max_paths: int | None = None,
) -> SubDag | None:
    """Brute force of the max_tasks selection: every set of kept paths whose tasks (one configuration per
    slot, shared) number at most max_tasks, every configuration of those slots, each kept path's mean jump
    ≤ η. objective "jump": most kept paths first, then least Σ mean jump; "cost": least predicted cost of the
    used slots' tasks, then most kept paths, then least Σ mean jump (ties within TIE_TOL, relative for the
    cost: the first found in this enumeration order). At most `max_paths` kept paths. None when no set
    qualifies."""
    from itertools import combinations

    from solver.cost import task_cost

    scorer = Scorer.of(instance, jump)
    limit = float("inf") if eta is None else eta
    paths = range(len(instance.paths))
    top = len(instance.paths) if max_paths is None else min(max_paths, len(instance.paths))
    best: SubDag | None = None

    def better(a: SubDag, b: SubDag) -> bool:
        if objective == "cost" and abs(a.cost - b.cost) > TIE_TOL * max(1.0, abs(b.cost)):
            return a.cost < b.cost
        if len(a.kept) != len(b.kept):
            return len(a.kept) > len(b.kept)
        return a.objective < b.objective - TIE_TOL

    for size in range(top, 0, -1):
        for kept in combinations(paths, size):
            used = sorted({s for i in kept for s in instance.paths[i].slots})
            if len(used) > max_tasks or (min_tasks is not None and len(used) < min_tasks):
                continue
            for choice in product(*(list(instance.slots[s].configs()) for s in used)):
                if not instance.admissible(choice):
                    continue
                configs = dict(zip(used, choice, strict=True))
                scores = [
                    scorer.mean_jump(i, tuple(configs[s] for s in instance.paths[i].slots)) for i in kept
                ]
                if max(scores) > limit + TIE_TOL:
                    continue
                cost = sum(task_cost(instance.params, c) for c in choice)
                here = SubDag(kept, configs, sum(scores), cost)
                if best is None or better(here, best):
                    best = here
        if best is not None and objective == "jump":
            return best
    return best
