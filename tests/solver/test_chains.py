"""`tasks_per_node`: chains of up to K source tasks per DFA node, built once in the instance."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from agcl_dsl.frontend import load_model
from runtime.schedule import task_specs
from solver import exhaustive, search
from solver.compile import compile_model
from solver.explain import explain
from solver.instance import GoalOp, Instance, ParamSpec, PathSpec, Slot
from solver.tasks import with_chains

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _one_node() -> Instance:
    """One parameter w ∈ [2, 10] (target 10, goal = initial), one node whose tasks have w ∈ [4, 10].
    Under `smooth` a unit of w moves its score by 1/8 of its range, where c(δ) = δ² exactly, and J = c(δ):
    one task: 4 → 7 → 10 is the best split (2 · 9/64, mean 9/64 over 2 tasks); two tasks: 4 → 6 → 8 → 10
    (3 · 4/64, mean 4/64 over 3 tasks), every other split of the 6 units is dearer (1, 2, 3: 14/64)."""
    p = ParamSpec("world.w", "int", 2.0, 10.0, 10.0, 10.0)
    slot = Slot(1, (0, 1), ("e",), (tuple(float(v) for v in range(4, 11)),), (GoalOp(False, 0.0),))
    return Instance((p,), (slot,), (PathSpec((0, 1), ("e",), (0,)),), (10.0,), (10.0,), (1,))


def test_two_tasks_per_node_put_an_easier_task_first():
    one = search.sequence(_one_node(), "smooth")
    assert one.configs == ((7.0,),) and one.score == pytest.approx(9 / 64)
    chained = with_chains(_one_node(), 2)
    assert [p.slots for p in chained.paths] == [(0,), (0, 1)]
    assert chained.slots[1] == dataclasses.replace(chained.slots[0], copy=1)
    two = search.sequence(chained, "smooth")
    assert (two.path, two.configs) == (1, ((6.0,), (8.0,)))
    assert two.score == pytest.approx(4 / 64)
    assert not two.tie
    ex = exhaustive.sequence(chained, "smooth")
    assert (ex.path, ex.configs) == (two.path, two.configs)


def test_max_tasks_leaves_longer_chains_out_and_k1_is_the_instance():
    inst = _one_node()
    assert with_chains(inst, 1) is inst
    assert with_chains(inst, 3, max_tasks=1).paths == inst.paths
    assert [p.slots for p in with_chains(inst, 3, max_tasks=2).paths] == [(0,), (0, 1)]
    assert [p.slots for p in with_chains(inst, 3).paths] == [(0,), (0, 1), (0, 1, 2)]
    got = search.graph(with_chains(inst, 3), "smooth", None, 2)
    assert len(got.configs) <= 2  # max_tasks counts a chain's copies


def test_the_graph_shares_a_chain_copy_between_the_paths_that_reach_it():
    chained = with_chains(_one_node(), 3)
    got = search.graph(chained, "smooth", None, 3)
    brute = exhaustive.best_subdag(chained, "smooth", None, 3)
    assert brute is not None
    assert got.kept == brute.kept == (0, 1, 2)  # most kept paths: all three chains on slots 0, 1, 2
    assert got.objective == pytest.approx(brute.objective, abs=1e-9)


@pytest.fixture(scope="module")
def compiled():
    model = load_model(EXAMPLES / "tree_and_rock.agcl")
    k1 = compile_model(model)
    k2 = compile_model(
        dataclasses.replace(model, curriculum=dataclasses.replace(model.curriculum, tasks_per_node=2))
    )
    return k1, k2


def test_chains_extend_the_instance_without_changing_its_trace_paths(compiled):
    k1, k2 = compiled
    n = len(k1.instance.paths)
    assert k2.instance.paths[:n] == k1.instance.paths
    assert k2.instance.slots[: len(k1.instance.slots)] == k1.instance.slots
    assert all(s.copy == 0 for s in k1.instance.slots)
    assert {s.copy for s in k2.instance.slots} == {0, 1}
    # every choice of chain lengths in {1, 2} per node, within max_tasks (default 6)
    assert len(k2.instance.paths) == sum(2 ** len(p.slots) for p in k1.instance.paths)


def test_a_chained_plan_has_unique_ids_and_shares_dfa_nodes(compiled):
    _, k2 = compiled
    plan = k2.plan
    ids = [v.id for v in plan.curriculum.vertices]
    assert len(ids) == len(set(ids))
    by_id = {v.id: v for v in plan.curriculum.vertices}
    copies = [v for v in plan.curriculum.vertices if "c" in v.id]
    assert copies, "the selection uses a chain on this task"
    for v in copies:
        first = by_id[v.id.rsplit("c", 1)[0]]
        assert (v.dfa_node, v.path) == (first.dfa_node, first.path)
        assert v.initial != first.initial  # an equal copy is merged into its predecessor
    assert all(e.src != e.dst for e in plan.curriculum.edges)
    specs = task_specs(plan)
    assert set(specs) == set(ids)
    text = explain(k2)
    assert "tasks_per_node = 2" in text and "task 2 of its chain" in text


def test_a_copy_equal_to_its_predecessor_is_one_vertex(compiled):
    _, k2 = compiled
    inst, plan = k2.instance, k2.plan
    ids = {v.id for v in plan.curriculum.vertices}
    used = {s for i in k2.kept_paths for s in inst.paths[i].slots}
    merged = [s for s in used if k2.slot_ids[s] != k2.chosen[k2.slot_ids[s]][0] and inst.slots[s].copy]
    assert merged, "this selection picks a copy equal to its predecessor (the tie-break's smallest task)"
    for s in merged:
        vid = k2.slot_ids[s]
        assert vid in ids
        first = k2.chosen[vid][0]
        assert inst.slots[first].node == inst.slots[s].node
    assert "(×2)" in explain(k2)
    assert len(ids) - 1 == len({k2.slot_ids[s] for s in used})


def test_too_many_chains_is_an_error_at_the_setting():
    from agcl_dsl.diagnostics import AgclError

    model = load_model(EXAMPLES / "ladder" / "pogo_chain.agcl")  # 7 nodes per trace path: 4^7 chains each
    cur = dataclasses.replace(model.curriculum, kind="sequence", max_tasks=None, tasks_per_node=4)
    with pytest.raises(AgclError) as err:
        compile_model(dataclasses.replace(model, curriculum=cur))
    (d,) = err.value.diagnostics
    assert d.code == "E101" and "tasks_per_node = 4" in d.message
    assert d.span is not None and d.span == model.span("curriculum.tasks_per_node")  # the block: unset here
