"""The min-sum route of the graph curriculum on shipped examples against the stated model: the cvxpy MILP
(`solver.formulate.graph_problem` and the smallest-tasks tie-break) chooses the same kept paths and the same
tasks."""

from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path

import pytest

from agcl_dsl.frontend import load_model
from solver import exhaustive, search, subdag
from solver.compile import DEFAULT_MAX_TASKS, _instance, build_dfa
from solver.instance import GoalOp, Instance, ParamSpec, PathSpec, Slot
from solver.similarity import Scorer
from solver.subdag import best_subdag, kept_sets
from solver.tasks import with_chains

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.parametrize("name", ["tree_and_rock.agcl", "pogo_stick.agcl"])
def test_min_sum_chooses_what_the_cvxpy_milp_chooses(name):
    model = load_model(EXAMPLES / name)
    inst, _ = _instance(model, build_dfa(model), 0, "sample")
    cur = model.curriculum
    k = cur.max_tasks if cur.max_tasks is not None else DEFAULT_MAX_TASKS
    fast = search.graph(inst, cur.jump, cur.eta, k, cur.min_tasks)
    milp = search.graph(inst, cur.jump, cur.eta, k, cur.min_tasks, backend="cvxpy", method="milp")
    assert fast.backend == "min-plus" and milp.backend == "cvxpy/HIGHS"
    assert fast.kept == milp.kept
    assert fast.configs == milp.configs
    assert fast.objective == pytest.approx(milp.objective, abs=1e-12)


def test_min_sum_elimination_equals_brute_force_on_cyclic_graphs():
    import itertools

    import numpy as np

    from solver.subdag import _min_sum

    rng = np.random.default_rng(0)
    for _ in range(200):
        n = int(rng.integers(1, 6))
        sizes = {v: int(rng.integers(1, 4)) for v in range(n)}
        factors = [((v,), rng.random(sizes[v])) for v in range(n) if rng.random() < 0.7]
        for a, b in itertools.combinations(range(n), 2):
            if rng.random() < 0.5:  # dense: most graphs have cycles
                scope = (a, b) if rng.random() < 0.5 else (b, a)
                factors.append((scope, rng.random((sizes[scope[0]], sizes[scope[1]]))))

        def value(pick, factors=factors) -> float:
            return sum(t[tuple(pick[u] for u in scope)] for scope, t in factors)

        got = _min_sum(factors, sizes)
        best = min(value(dict(enumerate(c))) for c in itertools.product(*(range(sizes[v]) for v in range(n))))
        assert got is not None and value(got) == pytest.approx(best, abs=1e-12)


def _two_routes() -> Instance:
    """Two trace paths a → b → c and a → d → c over one parameter w ∈ [0, 6] (target 6), every node's tasks
    w ∈ {1, 2, 3}; with tasks_per_node = 2 and max_tasks = 5 each path has 7 chains: 14 paths, more than the
    12 whose every subset `best_subdag` once listed (2^14 subsets, 95 of them fit 5 slots)."""
    p = ParamSpec("world.w", "int", 0.0, 6.0, 6.0, 6.0)
    dom = (1.0, 2.0, 3.0)

    def slot(node: int) -> Slot:
        return Slot(node, (0, node), ("e",), (dom,), (GoalOp(False, 0.0),))

    slots = (slot(1), slot(2), slot(3), slot(4))
    paths = (PathSpec((0, 1, 2, 3), ("e",) * 3, (0, 1, 2)), PathSpec((0, 1, 4, 3), ("e",) * 3, (0, 3, 2)))
    return with_chains(Instance((p,), slots, paths, (6.0,), (6.0,), (3,)), 2, max_tasks=5)


def _largest_qualifying(inst: Instance, candidates, max_tasks: int, top: int, min_tasks) -> list:
    """Brute force of `kept_sets`: every subset of the candidates, the largest size that qualifies."""
    for size in range(min(top, len(candidates)), 0, -1):
        got = []
        for kept in itertools.combinations(candidates, size):
            used = {s for i in kept for s in inst.paths[i].slots}
            if len(used) <= max_tasks and (min_tasks is None or len(used) >= min_tasks):
                got.append(kept)
        if got:
            return got
    return []


def test_kept_sets_are_the_largest_qualifying_subsets_in_combinations_order():
    inst = _two_routes()
    n = len(inst.paths)
    assert n == 14
    cases = 0
    for max_tasks, top, min_tasks, candidates in itertools.product(
        (1, 3, 4, 5), (1, 2, 14), (None, 4, 5), (list(range(n)), [1, 4, 9, 12])
    ):
        got = kept_sets(inst, candidates, max_tasks, top, min_tasks)
        assert got == _largest_qualifying(inst, candidates, max_tasks, top, min_tasks)
        cases += bool(got)
    assert cases > 20
    assert len(kept_sets(inst, list(range(n)), 5, n)) == 8  # of 4 paths each: no 5 share 5 slots


def test_past_the_kept_set_limit_the_milp_decides(monkeypatch):
    inst = _two_routes()
    scorer = Scorer.of(inst, "smooth")
    assert best_subdag(inst, scorer, float("inf"), 5) is not None
    monkeypatch.setattr(subdag, "MAX_KEPT_SETS", 20)
    assert kept_sets(inst, list(range(len(inst.paths))), 5, len(inst.paths)) is None
    assert best_subdag(inst, scorer, float("inf"), 5) is None
    assert search.graph(inst, "smooth", None, 5, backend="highs").backend == "scipy/HIGHS"


@pytest.mark.parametrize("eta", [None, 0.07])
def test_a_chained_instance_of_14_paths_is_solved_without_the_milp(eta):
    inst = _two_routes()
    fast = search.graph(inst, "smooth", eta, 5)
    assert fast.backend == "min-plus"
    brute = exhaustive.best_subdag(inst, "smooth", eta, 5)
    milp = search.graph(inst, "smooth", eta, 5, backend="highs", method="milp")
    assert brute is not None
    assert len(fast.kept) == len(brute.kept) == len(milp.kept)
    assert fast.objective == pytest.approx(brute.objective, abs=1e-12)
    assert fast.objective == pytest.approx(milp.objective, abs=1e-9)
    assert len(fast.configs) <= 5


def _rung(name: str):
    model = load_model(EXAMPLES / "ladder" / name)
    inst, _ = _instance(model, build_dfa(model), 0, "sample")
    cur = model.curriculum
    return inst, (cur.jump, cur.eta, DEFAULT_MAX_TASKS, cur.min_tasks)


@pytest.mark.parametrize("name", ["pogo_20_k2.agcl", "pogo_20_k3.agcl"])
def test_the_chained_rungs_are_solved_without_the_milp(name):
    inst, (jump, eta, k, lo) = _rung(name)
    assert len(inst.paths) > 12
    got = search.graph(inst, jump, eta, k, lo)
    assert got.backend == "min-plus"
    assert len(got.configs) <= k and all(v <= eta for v in got.scores.values())


@pytest.mark.slow  # the MILP: ~8 s and ~28 s
@pytest.mark.parametrize("name", ["pogo_20_k2.agcl", "pogo_20_k3.agcl"])
def test_the_chained_rungs_reach_the_milp_optimum(name):
    inst, (jump, eta, k, lo) = _rung(name)
    fast = search.graph(inst, jump, eta, k, lo)
    milp = search.graph(inst, jump, eta, k, lo, method="milp")
    assert len(fast.kept) == len(milp.kept)
    assert fast.objective == pytest.approx(milp.objective, abs=1e-9)
    # several kept sets tie at the optimum; on the MILP's, elimination picks the MILP's tasks
    only = dataclasses.replace(inst, paths=tuple(inst.paths[i] for i in milp.kept))
    again = search.graph(only, jump, eta, k, lo)
    assert again.backend == "min-plus" and again.configs == milp.configs
