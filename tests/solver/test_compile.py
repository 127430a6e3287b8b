"""compile_model on the pogo-stick example: the graph and sequence curricula the method should find."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from agcl_dsl.diagnostics import AgclError
from agcl_dsl.frontend import load_model
from solver import exhaustive
from solver.compile import compile_model, compile_path
from solver.similarity import Scorer

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


SLOW_MACHINE_LIMIT = 300.0  # seconds of solver time for the heavier searches below


@pytest.fixture(scope="module")
def model():
    return load_model(EXAMPLES / "pogo_stick.agcl")


@pytest.fixture(scope="module")
def graph(model):
    return compile_model(model)


@pytest.fixture(scope="module")
def sequence(model):
    return compile_model(
        dataclasses.replace(model, curriculum=dataclasses.replace(model.curriculum, kind="sequence"))
    )


def _monotone(plan) -> bool:
    v = {x.id: x for x in plan.curriculum.vertices}
    return all(
        v[e.src].sim_t <= v[e.dst].sim_t and v[e.src].sim_g <= v[e.dst].sim_g for e in plan.curriculum.edges
    )


def _node_after(dfa, *events: str) -> int:
    """The DFA node reached by one event per step (numbering-independent names for the tests)."""
    return dfa.run([{e} for e in events])


def test_graph_has_a_source_task_at_each_intermediate_dfa_node(graph):
    plan = graph.plan
    cur = plan.curriculum
    dfa = plan.dfa
    sources = [v for v in cur.vertices if not v.is_target]
    assert len(sources) == 6
    nodes = {
        _node_after(dfa, *events)
        for events in (
            ("tree",),
            ("rock",),
            ("tree", "tree"),
            ("tree", "rock"),
            ("tree", "tree", "rock"),
            ("tree", "tree", "rock", "pogo"),  # the accepting node: the whole objective in an easier world
        )
    }
    assert {v.dfa_node for v in sources} == nodes
    (crafting,) = [v for v in sources if v.dfa_node in dfa.accepting]
    assert crafting.initial_dict()["crafting_table.env"] == 1
    assert crafting.sim_t < 1.0  # easier than the target
    assert cur.stages[-1] == ("target",)
    # "1 tree" and "1 rock" learn in parallel
    assert set(cur.stages[0]) == {f"n{_node_after(dfa, 'tree')}", f"n{_node_after(dfa, 'rock')}"}
    assert cur.vertex("target").accepting == tuple(sorted(graph.dfa.accepting))
    assert all(v.accepting == (v.dfa_node,) for v in sources)
    assert _monotone(plan)
    assert len(graph.kept_paths) == 3


def test_graph_tasks_are_what_their_dfa_node_needs(graph):
    init = {v.dfa_node: v.initial_dict() for v in graph.plan.curriculum.vertices if not v.is_target}
    dfa = graph.plan.dfa
    assert init[_node_after(dfa, "tree")]["trees.env"] >= 1
    assert init[_node_after(dfa, "rock")]["rocks.env"] >= 1
    assert init[_node_after(dfa, "tree", "tree")]["trees.env"] >= 2
    ready = init[_node_after(dfa, "tree", "tree", "rock")]
    assert ready["trees.env"] >= 2 and ready["rocks.env"] >= 1
    init = {v.id: v.initial_dict() for v in graph.plan.curriculum.vertices}
    assert init["target"]["world_size.width"] == 12


def test_betas_sum_to_one_and_follow_inverse_jump(graph):
    cur = graph.plan.curriculum
    for v in cur.vertices:
        ins = cur.in_edges(v.id)
        if ins:
            assert sum(e.beta for e in ins) == pytest.approx(1.0, abs=1e-9)
        if len(ins) == 2:
            a, b = ins
            assert a.beta / b.beta == pytest.approx(b.jump / a.jump, rel=1e-6)


def test_sequence_is_short_monotone_and_optimal(sequence):
    plan = sequence.plan
    cur = plan.curriculum
    assert 3 <= len(cur.vertices) <= 5
    assert cur.vertices[-1].id == "target"
    assert all(len(s) == 1 for s in cur.stages)
    assert all(e.beta == 1.0 for e in cur.edges)
    assert _monotone(plan)
    # its score is the least mean jump (the DP over all 9×10^11 candidates agrees)
    from solver.dag import best_score

    assert plan.solver.objective == pytest.approx(best_score(sequence.instance, "smooth"), abs=1e-9)


def _narrowed(model, **bounds):
    """The model with some parameter ranges replaced: bounds maps "class_param" to (lo, hi)."""

    def param(c, p):
        lo, hi = bounds.get(f"{c.name}_{p.name}", (p.lo, p.hi))
        return dataclasses.replace(p, lo=float(lo), hi=float(hi))

    return dataclasses.replace(
        model,
        classes=tuple(
            dataclasses.replace(c, params=tuple(param(c, p) for p in c.params)) for c in model.classes
        ),
    )


def test_sequence_on_a_small_model_equals_the_exhaustive_argmin(model):
    small = _narrowed(
        model,
        world_size_width=(12, 12),
        world_size_height=(12, 12),
        crafting_table_env=(1, 1),
        trees_inv=(0, 2),
        rocks_inv=(0, 1),
    )
    small = dataclasses.replace(small, curriculum=dataclasses.replace(model.curriculum, kind="sequence"))
    c = compile_model(small)
    assert 1000 < c.instance.num_candidates() <= exhaustive.EXHAUSTIVE_LIMIT
    ex = exhaustive.sequence(c.instance, "smooth")
    configs = tuple(c.chosen[v.id][1] for v in c.plan.curriculum.vertices if not v.is_target)
    assert (c.kept_paths[0], configs) == (ex.path, ex.configs)
    assert c.plan.solver.objective == pytest.approx(ex.score, abs=1e-9)


def test_paper_jump_warns_about_the_tie(model):
    paper = dataclasses.replace(model, curriculum=dataclasses.replace(model.curriculum, jump="paper"))
    c = compile_model(paper)
    assert [d.code for d in c.warnings if d.code != "W103"] == ["W101"]  # W103: test_explain.py
    assert c.warnings[0].span == model.span("curriculum.jump")
    assert Scorer.of(c.instance, "paper").jump.name == "paper"


def test_eta_admitting_nothing_is_a_diagnostic_at_eta(model):
    low = dataclasses.replace(model, curriculum=dataclasses.replace(model.curriculum, eta=0.001))
    with pytest.raises(AgclError) as err:
        compile_model(low)
    (d,) = err.value.diagnostics
    assert d.code == "E104" and d.span == model.span("curriculum.eta")


def test_max_tasks_below_every_path_is_contradictory(model):
    k2 = dataclasses.replace(model, curriculum=dataclasses.replace(model.curriculum, max_tasks=2))
    with pytest.raises(AgclError) as err:
        compile_model(k2)
    assert err.value.diagnostics[0].code == "E105"


def test_a_default_setting_at_fault_is_reported_at_the_task_header(tmp_path):
    """No `curriculum` section: the default max_tasks is too small for the chain, and the error still has a
    position (the header) and says which section to add."""
    from agcl_dsl.frontend import check_source

    text = (EXAMPLES / "ladder" / "pogo_chain.agcl").read_text()
    start = text.index("curriculum graph {")
    text = text[:start] + text[text.index("}\n", start) + 2 :]
    checked = check_source(text, "chain.agcl")
    assert checked.ok and checked.model.span("curriculum") is None
    with pytest.raises(AgclError) as err:
        compile_model(checked.model)
    (d,) = err.value.diagnostics
    assert d.code == "E105" and "max_tasks = 6" in d.message
    assert d.span == checked.model.span("task") and str(d.span).startswith("chain.agcl:")
    assert any("add `curriculum graph { max_tasks = ...; }`" in h for h in d.hints)


def test_max_tasks_keeps_the_paths_that_fit(model):
    # each order needs 4 source tasks; two orders share 3 of them (5 in all); all three need 6
    for k, kept in ((4, 1), (5, 2), (6, 3)):
        small = dataclasses.replace(model, curriculum=dataclasses.replace(model.curriculum, max_tasks=k))
        c = compile_model(small)
        sources = [v for v in c.plan.curriculum.vertices if not v.is_target]
        assert len(sources) <= k
        assert len(c.kept_paths) == kept


def test_compile_path_is_deterministic():
    a = compile_path(EXAMPLES / "pogo_stick.agcl")
    b = compile_path(EXAMPLES / "pogo_stick.agcl")
    assert a == b and a.solver.time_s is None


@pytest.mark.parametrize("kind", ["graph", "sequence"])
def test_require_and_forbid_patterns_are_honoured(model, kind):
    from agcl_dsl.model import Condition

    forbid = ((Condition("world_size.width", "<=", 7.0), Condition("world_size.height", "<=", 7.0)),)
    require = ((Condition("rocks.env", ">=", 2.0), Condition("trees.env", ">=", 4.0)),)
    cur = dataclasses.replace(model.curriculum, kind=kind, forbid=forbid, require=require)
    # about 2-5 s of solver time: a limit far above it, so a loaded machine does not fail the test (E107)
    plan = compile_model(dataclasses.replace(model, curriculum=cur), time_limit=SLOW_MACHINE_LIMIT).plan
    sources = [v.initial_dict() for v in plan.curriculum.vertices if not v.is_target]
    assert not any(all(c.holds(s) for c in forbid[0]) for s in sources)
    assert any(all(c.holds(s) for c in require[0]) for s in sources)
    unconstrained = [
        v.initial_dict() for v in compile_model(model).plan.curriculum.vertices if not v.is_target
    ]
    assert any(all(c.holds(s) for c in forbid[0]) for s in unconstrained)  # the patterns did change something


def test_impossible_require_is_contradictory(model):
    from agcl_dsl.model import Condition

    cur = dataclasses.replace(model.curriculum, require=((Condition("trees.env", ">=", 9.0),),))
    with pytest.raises(AgclError) as err:
        compile_model(dataclasses.replace(model, curriculum=cur))
    assert err.value.diagnostics[0].code == "E105"


def test_objective_without_an_accepting_trace_path(model):
    from agcl_dsl.ltlf.formula import And, Atom, Eventually

    # satisfiable over 2^AP, but not by an environment reporting one event per step (the checker also rejects
    # it; the compiler does not rely on that)
    both = dataclasses.replace(
        model, objective=And(Eventually(Atom("pogo")), Eventually(And(Atom("tree"), Atom("rock"))))
    )
    with pytest.raises(AgclError) as err:
        compile_model(both)
    (d,) = err.value.diagnostics
    assert d.code == "E102" and d.span == model.span("objective")


@pytest.mark.parametrize("kind", ["graph", "sequence"])
def test_exact_continuous_optimum_is_at_most_the_sampled_one(kind):
    tb = load_model(EXAMPLES / "turtlebot.agcl")
    tb = dataclasses.replace(tb, curriculum=dataclasses.replace(tb.curriculum, kind=kind))
    sampled = compile_model(tb)
    exact = compile_model(tb, continuous="exact")
    assert exact.instance.is_continuous() and not sampled.instance.is_continuous()
    assert exact.plan.solver.candidates == "inf"
    # every sampled curriculum is feasible for the exact problem; graphs are compared with the same kept paths
    if kind == "sequence" or len(exact.kept_paths) == len(sampled.kept_paths):
        # up to the LP/MILP solver's feasibility tolerance on the continuous values
        assert exact.plan.solver.objective <= sampled.plan.solver.objective + 1e-6
    for v in exact.plan.curriculum.vertices:
        w = v.initial_dict()["world_size.width"]
        assert 2.0 <= w <= 4.0
    from agcl_dsl.plan import plan_to_json
    from agcl_dsl.plan.schema import validate_schema

    validate_schema(plan_to_json(exact.plan))


def test_observe_dfa_state_is_no_setting_and_every_plan_observes_the_dfa_state(graph, sequence):
    """The plan's `observe_dfa_state` is the compiler's constant (the paper's product); a .agcl file that
    tries to turn it off is refused (E019) rather than silently ignored."""
    from agcl_dsl.frontend import check_source

    assert graph.plan.observe_dfa_state is True and sequence.plan.observe_dfa_state is True
    text = EXAMPLES.joinpath("pogo_stick.agcl").read_text(encoding="utf-8")
    tried = text.replace(
        'environment "agcl/Crafting-v0" {', 'environment "agcl/Crafting-v0" {\n  observe_dfa_state = 0;'
    )
    assert tried != text
    found = [d for d in check_source(tried, "tried.agcl").diagnostics if d.code == "E019"]
    assert found and "observe_dfa_state" in found[0].message
