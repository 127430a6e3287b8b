"""solver.repair: the easier replacements proposed for a source task (between its predecessor and it, a
smaller world), deterministic, inside the slot's domains, never dearer; written into plan.json only when the
training options ask for repair. And solver.total_cost.with_predictions: the sources' predicted interactions
in plan.json only when the options read them."""

from __future__ import annotations

from functools import cache
from pathlib import Path

import pytest

from agcl_dsl.frontend import load_model
from agcl_dsl.overrides import with_overrides
from agcl_dsl.plan import Plan, plan_text
from solver.compile import compile_model
from solver.cost import task_cost
from solver.instance import GoalOp, Instance, IntRange, ParamSpec, PathSpec, Slot
from solver.repair import SHRINK, nearest, replacements

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
POGO = EXAMPLES / "pogo_stick.agcl"


@cache
def _compiled(*items: str):
    return compile_model(with_overrides(load_model(POGO), items))


def _side(ref: str) -> ParamSpec:
    return ParamSpec(ref, "int", 5, 12, 12, 12, cost=(10.0, 3.0))


def _instance(domains, forbid=()) -> Instance:
    """Three parameters: the world's width and height (costed by the cube law) and an object count."""
    params = (
        _side("world_size.width"),
        _side("world_size.height"),
        ParamSpec("trees.env", "int", 0, 4, 4, 0),
    )
    goal = (GoalOp(False, 0.0), GoalOp(False, 0.0), GoalOp(False, -1.0))
    slot = Slot(3, (0, 3), ("tree",), tuple(domains), goal)
    path = PathSpec((0, 3), ("tree",), (0,))
    return Instance(params, (slot,), (path,), (12, 12, 4), (12, 12, 3), (3,), forbid=forbid)


def test_between_is_halfway_to_the_predecessor_rounded_toward_it_and_projected_onto_the_domain():
    inst = _instance([tuple(float(v) for v in range(5, 13))] * 2 + [(2.0, 3.0, 4.0)])
    found = replacements(inst, 0, (10.0, 10.0, 3.0), (7.0, 7.0, 0.0))
    between = next(r for r in found if r.kind == "between")
    # (7 + 10) / 2 = 8.5 → 8 (toward 7); (0 + 3) / 2 = 1.5 → 1, not in the domain {2, 3, 4}: its nearest, 2
    assert between.config == (8.0, 8.0, 2.0)
    assert between.goal == (8.0, 8.0, 1.0)  # the slot's goal map applied (one tree collected)


def test_the_smaller_world_shrinks_the_side_but_not_past_the_predecessors():
    inst = _instance([tuple(float(v) for v in range(5, 13))] * 2 + [(0.0, 1.0, 2.0, 3.0, 4.0)])
    (r,) = [r for r in replacements(inst, 0, (10.0, 10.0, 3.0), None) if r.kind == "smaller_world"]
    assert r.config == (float(int(10 * SHRINK)),) * 2 + (3.0,)  # no predecessor: 10 × 0.8 = 8
    near = replacements(inst, 0, (10.0, 10.0, 3.0), (9.0, 9.0, 3.0))
    assert [r.kind for r in near] == ["between"]  # the smaller world would be 9×9 with 3 trees too: one task
    assert near[0].config == (9.0, 9.0, 3.0)


def test_proposals_are_never_dearer_differ_from_the_task_and_come_easiest_first():
    inst = _instance([tuple(float(v) for v in range(5, 13))] * 2 + [(0.0, 1.0, 2.0, 3.0, 4.0)])
    config = (10.0, 10.0, 3.0)
    found = replacements(inst, 0, config, (8.0, 8.0, 1.0))
    # smaller_world: 10 × 0.8 = 8 (the predecessor's side too); between: (8 + 10) / 2 = 9, dearer
    assert [(r.kind, r.config) for r in found] == [
        ("smaller_world", (8.0, 8.0, 3.0)),
        ("between", (9.0, 9.0, 2.0)),
    ]
    costs = [task_cost(inst.params, r.config) for r in found]
    assert costs == sorted(costs) and all(c <= task_cost(inst.params, config) for c in costs)
    assert all(r.config != config for r in found)
    # a predecessor in a larger world: "between" would be dearer, so it is not proposed
    assert all(r.kind != "between" for r in replacements(inst, 0, (8.0, 8.0, 3.0), (12.0, 12.0, 3.0)))
    # the smallest world with a predecessor equal to it: nothing easier to propose
    assert replacements(inst, 0, (5.0, 5.0, 0.0), (5.0, 5.0, 0.0)) == ()


def test_forbidden_and_unbuildable_proposals_are_left_out():
    domains = [tuple(float(v) for v in range(5, 13))] * 2 + [(0.0, 1.0, 2.0, 3.0, 4.0)]
    config, pred = (10.0, 10.0, 3.0), (7.0, 7.0, 1.0)
    assert {r.kind for r in replacements(_instance(domains), 0, config, pred)} == {"between", "smaller_world"}
    forbid_small = (((0, "<=", 8.0),),)  # no source task of width ≤ 8
    assert replacements(_instance(domains, forbid=forbid_small), 0, config, pred) == ()
    # between is (8, 8, 2), the smaller world (8, 8, 3): an environment that builds only the latter
    three_trees = replacements(_instance(domains), 0, config, pred, realisable=lambda c: c[2] == 3.0)
    assert [(r.kind, r.config) for r in three_trees] == [("smaller_world", (8.0, 8.0, 3.0))]


def test_nearest_on_an_unlisted_range_steps_over_its_exclusions_toward_the_predecessor():
    domain = IntRange.of(0, 1_000, excluded=(8, 9))
    assert nearest(domain, 8.0, 0.0) == 7.0
    assert nearest(domain, 9.0, 20.0) == 10.0
    assert nearest(domain, 2_000.0, 0.0) == 1_000.0
    assert nearest((2.0, 4.0), 3.0, 5.0) == 4.0  # a tie goes toward the predecessor
    assert nearest((1.0, 3.0), 5.0, 0.0, continuous=True) == 3.0


def test_the_pogo_stick_plan_gets_the_same_repairs_on_every_compile():
    plan = _compiled("repair_failed_sources = true").plan
    again = compile_model(with_overrides(load_model(POGO), ["repair_failed_sources = true"])).plan
    assert plan_text(plan) == plan_text(again)
    n7 = plan.curriculum.vertex("n7")
    assert n7.initial_dict()["world_size.width"] == 10 and n7.initial_dict()["trees.env"] == 3
    assert [r.kind for r in n7.repairs] == ["between", "smaller_world"]
    between, smaller = (dict(r.initial) for r in n7.repairs)
    assert between == {**n7.initial_dict(), "world_size.width": 9, "world_size.height": 9, "trees.env": 2}
    assert smaller == {**n7.initial_dict(), "world_size.width": 9, "world_size.height": 9}
    assert dict(n7.repairs[0].goal)["trees.inv"] == 2 and dict(n7.repairs[0].goal)["crafting_table.env"] == 1
    assert all(v.repairs for v in plan.curriculum.vertices if not v.is_target)
    assert not plan.curriculum.vertex("target").repairs


@pytest.mark.parametrize("items", [(), ("repair_failed_sources = false",)])
def test_without_the_option_no_repairs_are_written_and_the_plan_is_unchanged(items):
    plan = _compiled(*items).plan
    assert all(not v.repairs and v.predicted_interactions is None for v in plan.curriculum.vertices)
    assert '"repairs"' not in plan_text(plan) and '"predicted_interactions"' not in plan_text(plan)


@pytest.mark.parametrize("item", ["budget_by_prediction = true", "plateau_min_predicted = 2.5"])
def test_the_predictions_are_written_when_the_options_read_them(item):
    c = _compiled(item)
    assert c.prediction is not None
    medians = {vid: round(p.median) for vid, p in c.prediction.tasks}
    got = {v.id: v.predicted_interactions for v in c.plan.curriculum.vertices if not v.is_target}
    assert got == medians and all(m >= 1 for m in medians.values())
    assert c.plan.curriculum.vertex("target").predicted_interactions is None
    assert not any(v.repairs for v in c.plan.curriculum.vertices)


def test_the_plan_refuses_repairs_on_the_target_and_repairs_of_other_parameters(tmp_path):
    import dataclasses

    from agcl_dsl.plan import PlanError, check_integrity, load_plan

    plan = _compiled("repair_failed_sources = true").plan
    cur = plan.curriculum
    n7 = cur.vertex("n7")

    def with_vertex(vid: str, **changes) -> Plan:
        vertices = tuple(dataclasses.replace(v, **changes) if v.id == vid else v for v in cur.vertices)
        return dataclasses.replace(plan, curriculum=dataclasses.replace(cur, vertices=vertices))

    where = {v.id: i for i, v in enumerate(cur.vertices)}
    with pytest.raises(PlanError) as e:
        check_integrity(with_vertex("target", repairs=n7.repairs))
    assert e.value.path == f"$.curriculum.vertices[{where['target']}].repairs"
    with pytest.raises(PlanError) as e:
        check_integrity(with_vertex("target", predicted_interactions=5))
    assert e.value.path == f"$.curriculum.vertices[{where['target']}].predicted_interactions"
    short = dataclasses.replace(n7.repairs[0], initial=n7.repairs[0].initial[1:])
    with pytest.raises(PlanError) as e:
        check_integrity(with_vertex("n7", repairs=(short,)))
    assert e.value.path == f"$.curriculum.vertices[{where['n7']}].repairs[0].initial"
    path = tmp_path / "plan.json"
    path.write_text(plan_text(plan), encoding="utf-8")
    assert load_plan(path) == plan  # the repairs read back as written
