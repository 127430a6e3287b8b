"""`minimise = total` (solver.total): the branch and bound finds the brute force's least expected total on
small random crafting-like instances and random cost models; the compiled plan's predicted total is the
objective; the language accepts the setting and refuses it where no cost model applies."""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from agcl_dsl.diagnostics import AgclError
from agcl_dsl.frontend import check_source, load_model
from solver.compile import compile_model
from solver.instance import GoalOp, Instance, ParamSpec, Slot
from solver.similarity import Scorer
from solver.total import TotalQuery, best_total, brute_force
from solver.total_cost import CRAFTING_ID, CostModel, shipped_model
from tests.properties.test_solver_search import instances

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples").glob("*.agcl")) + sorted((ROOT / "examples" / "ladder").glob("*.agcl"))


@st.composite
def crafting_instances(draw):
    """`instances` with every parameter an object count (`cK.env`) and two world-size parameters added."""
    inst: Instance = draw(
        instances(max_params=2, max_layers=3, max_width=2, max_values=2, with_patterns=True)
    )
    sizes = (6.0, 7.0, 8.0)
    w = ParamSpec("world_size.width", "int", 6.0, 8.0, draw(st.sampled_from(sizes)), 8.0)
    h = ParamSpec("world_size.height", "int", 6.0, 8.0, draw(st.sampled_from(sizes)), 8.0)
    params = tuple(dataclasses.replace(p, ref=f"c{j}.env") for j, p in enumerate(inst.params))
    slots = []
    for s in inst.slots:
        a = draw(st.sampled_from(sizes))
        b = draw(st.sampled_from(sizes))
        dw = tuple(v for v in sizes if a <= v <= max(a, b))
        slots.append(
            dataclasses.replace(
                s,
                domains=(dw, (draw(st.sampled_from(sizes)),), *s.domains),
                goal=(GoalOp(False, 0.0),) * 2 + s.goal,
            )
        )
    shift = lambda pats: tuple(tuple((j + 2, op, v) for j, op, v in p) for p in pats)  # noqa: E731
    return Instance(
        (w, h, *params),
        tuple(slots),
        inst.paths,
        (w.target, h.target, *inst.target_initial),
        (w.goal_target, h.goal_target, *inst.target_goal),
        inst.accepting,
        shift(inst.require),
        shift(inst.forbid),
    )


@st.composite
def cost_models(draw) -> CostModel:
    """The shipped model with its coefficients redrawn (signs included), its covariances kept."""
    cm = shipped_model()
    coef = st.floats(-2.0, 2.0, allow_nan=False)
    parts = {}
    for name, p in cm.parts.items():
        new = tuple(c if f == "intercept" else draw(coef) for f, c in zip(p.features, p.coef, strict=True))
        parts[name] = dataclasses.replace(p, coef=new)
    return dataclasses.replace(cm, parts=parts)


SETTINGS = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(crafting_instances(), cost_models(), st.sampled_from(["smooth", "paper"]), st.data())
def test_branch_and_bound_finds_the_brute_force_optimum(inst, cm, jump, data):
    scorer = Scorer.of(inst, jump)
    from solver.exhaustive import score_all

    means = sorted(score_all(inst, jump).values())
    # η from none to binding: between the least and the largest mean jump of any candidate
    eta = data.draw(st.sampled_from([None, *means[:: max(1, len(means) // 4)]])) if means else None
    k = data.draw(st.integers(1, 4))
    max_paths = data.draw(st.sampled_from([None, 1]))
    q = TotalQuery(inst, scorer, cm, CRAFTING_ID, eta, k, None, max_paths)
    want, got = brute_force(q), best_total(q)
    if want is None:
        assert got is None
        return
    assert got is not None
    assert math.isclose(got.total, want.total, rel_tol=1e-9)
    limit = math.inf if eta is None else eta
    assert all(m <= limit + 1e-9 for m in got.means.values())
    assert len(got.configs) <= k and inst.admissible(list(got.configs.values()))


def _with(text: str, setting: str) -> str:
    return text.replace("curriculum graph {", "curriculum graph {\n  " + setting)


def load_model_text(text: str, name: str):
    result = check_source(text, name)
    if result.model is None:
        raise AgclError(result.errors)
    return result.model


def test_the_plan_predicts_the_objective_and_beats_every_other_selection():
    text = (ROOT / "examples" / "pogo_stick.agcl").read_text()
    model = load_model_text(_with(text, "minimise = total;"), "pogo_total.agcl")
    c = compile_model(model)
    assert c.prediction is not None
    for minimise in ("jump", "cost"):
        other = compile_model(
            dataclasses.replace(model, curriculum=dataclasses.replace(model.curriculum, minimise=minimise))
        )
        assert other.prediction is not None
        assert c.prediction.total.mean <= other.prediction.total.mean * (1 + 1e-9)
    # the objective is the plan's predicted expected total
    inst = c.instance
    got = best_total(TotalQuery(inst, c.scorer, shipped_model(), CRAFTING_ID, model.curriculum.eta, 6))
    assert got is not None
    assert math.isclose(got.total, c.prediction.total.mean, rel_tol=1e-6)


def test_total_is_deterministic_and_leaves_the_default_alone():
    text = (ROOT / "examples" / "pogo_stick.agcl").read_text()
    from agcl_dsl.plan import plan_text

    a = compile_model(load_model_text(_with(text, "minimise = total;"), "t.agcl")).plan
    b = compile_model(load_model_text(_with(text, "minimise = total;"), "t.agcl")).plan
    assert plan_text(a) == plan_text(b)
    default = compile_model(load_model_text(text, "t.agcl")).plan
    assert plan_text(default) != plan_text(a)  # a different selection, and the default kept its own


def test_total_is_refused_without_a_cost_model():
    text = (ROOT / "examples" / "panda.agcl").read_text()
    with pytest.raises(AgclError) as e:
        compile_model(load_model_text(_with(text, "minimise = total;"), "panda.agcl"))
    d = e.value.diagnostics[0]
    assert d.code == "E105" and "minimise = total" in d.message and d.span is not None


# CPU seconds, so that the machine's load does not decide: 2 s on every example (the slowest, pogo_36, took
# 0.26 s under the shipped model; docs/curriculum.md)
TOTAL_CPU_S = 2.0


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_total_compiles_every_crafting_example_within_its_cpu_bound(path):
    model = load_model(path)
    if model.environment.id != CRAFTING_ID:
        pytest.skip("the cost model predicts crafting tasks only")
    model = dataclasses.replace(model, curriculum=dataclasses.replace(model.curriculum, minimise="total"))
    compile_model(model)  # warm: imports, the shipped model
    start = time.process_time()
    compile_model(model)
    assert time.process_time() - start < TOTAL_CPU_S


def _slot(node: int, widths: tuple[float, ...]) -> Slot:
    return Slot(node, (0, node), (), (widths, (6.0, 7.0), (0.0, 1.0)), (GoalOp(False, 0.0),) * 3)


def test_several_last_slots_with_the_last_level_not_one_of_them():
    """Kept paths (a, x, y), (y) and (b): the target's in-edges come from y and b, and the slot searched last
    is x (its least position is 1): its configurations all see one target term."""
    from solver.instance import PathSpec
    from solver.total import _Search

    params = (
        ParamSpec("world_size.width", "int", 6.0, 8.0, 8.0, 8.0),
        ParamSpec("world_size.height", "int", 6.0, 8.0, 8.0, 8.0),
        ParamSpec("c0.env", "int", 0.0, 1.0, 1.0, 1.0),
    )
    slots = (_slot(1, (6.0, 7.0)), _slot(2, (6.0, 8.0)), _slot(3, (7.0, 8.0)), _slot(4, (6.0, 8.0)))
    paths = (
        PathSpec((0, 1, 2, 3, 5), ("e",) * 4, (0, 1, 2)),
        PathSpec((0, 3, 5), ("e",) * 2, (2,)),
        PathSpec((0, 4, 5), ("e",) * 2, (3,)),
    )
    inst = Instance(params, slots, paths, (8.0, 8.0, 1.0), (8.0, 8.0, 1.0), (5,))
    scorer = Scorer.of(inst, "smooth")
    for cm in (shipped_model(), _flat_sources(shipped_model())):
        q = TotalQuery(inst, scorer, cm, CRAFTING_ID, None, 4)
        search = _Search(q)
        search.solve_set((0, 1, 2))  # x last: the target term is one value
        assert search.found is not None and search.found.kept == (0, 1, 2)
        want, got = brute_force(q), best_total(q)
        assert want is not None and got is not None
        assert math.isclose(got.total, want.total, rel_tol=1e-9)


def _flat_sources(cm: CostModel) -> CostModel:
    """Sources nearly free and the jump costly: a model under which more in-edges can pay."""
    parts = dict(cm.parts)
    s, t = parts["source"], parts["transfer"]
    parts["source"] = dataclasses.replace(s, coef=(0.0, *s.coef[1:]))
    parts["transfer"] = dataclasses.replace(t, coef=(t.coef[0], t.coef[1], 8.0, *t.coef[3:]))
    return dataclasses.replace(cm, parts=parts)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(cost_models(), st.data())
def test_chains_of_copies_against_brute_force(cm, data):
    """`tasks_per_node` chains: node 1 has copies 0 and 1 (the same domains), chosen freely; a copy equal to
    the previous one is not searched, in both the search and the brute force."""
    from solver.instance import PathSpec

    sizes = (6.0, 7.0, 8.0)

    def dom():
        return tuple(sorted(set(data.draw(st.lists(st.sampled_from(sizes), min_size=1, max_size=3)))))

    params = (
        ParamSpec("world_size.width", "int", 6.0, 8.0, 8.0, 8.0),
        ParamSpec("world_size.height", "int", 6.0, 8.0, 8.0, 8.0),
        ParamSpec("c0.env", "int", 0.0, 1.0, 1.0, 1.0),
    )
    goal = (GoalOp(False, 0.0),) * 3
    first = (dom(), dom(), (0.0, 1.0))
    slots = (
        Slot(1, (0, 1), (), first, goal),
        Slot(1, (0, 1), (), first, goal, copy=1),
        Slot(2, (0, 1, 2), (), (dom(), dom(), (1.0,)), goal),
    )
    paths = (
        PathSpec((0, 1, 2, 3), ("e",) * 3, (0, 2)),
        PathSpec((0, 1, 2, 3), ("e",) * 3, (0, 1, 2)),
    )
    inst = Instance(params, slots, paths, (8.0, 8.0, 1.0), (8.0, 8.0, 1.0), (3,))
    jump = data.draw(st.sampled_from(["smooth", "paper"]))
    scorer = Scorer.of(inst, jump)
    eta = data.draw(st.sampled_from([None, 0.02, 0.05, 0.1]))
    q = TotalQuery(inst, scorer, cm, CRAFTING_ID, eta, 3)
    want, got = brute_force(q), best_total(q)
    assert (want is None) == (got is None)
    if want is not None and got is not None:
        assert math.isclose(got.total, want.total, rel_tol=1e-9)
        if 1 in got.configs:
            assert got.configs[1] != got.configs[0]
