"""Plans compiled from random small models: they validate against the generated schema, pass the integrity
checks (β sums to 1 per vertex with in-edges, stages topological), load back equal, and compile to the same
bytes twice."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from agcl_dsl.frontend import load_model
from agcl_dsl.plan import check_integrity, plan_from_json, plan_text, plan_to_json
from agcl_dsl.plan.schema import validate_schema
from solver.compile import compile_model

BASE = load_model(Path(__file__).resolve().parents[2] / "examples" / "tree_and_rock.agcl")


@st.composite
def models(draw):
    classes = []
    target = dict(BASE.target.initial)
    for c in BASE.classes:
        params = []
        for p in c.params:
            if c.name == "world_size":  # buildable worlds (unbuildable ones: tests/solver/test_noise.py)
                lo = draw(st.integers(6, 8))
            else:
                lo = draw(st.integers(0, 2)) if p.name != "inv" else 0
            hi = lo + draw(st.integers(1, 3))
            params.append(dataclasses.replace(p, lo=float(lo), hi=float(hi)))
            ref = c.ref(p.name)
            target[ref] = float(draw(st.integers(max(lo, 1) if p.name == "env" else lo, hi)))
            if p.name == "inv":
                target[ref] = 0.0
        classes.append(dataclasses.replace(c, params=tuple(params)))
    cur = dataclasses.replace(
        BASE.curriculum,
        kind=draw(st.sampled_from(["graph", "sequence"])),
        jump=draw(st.sampled_from(["smooth", "paper"])),
        eta=draw(st.sampled_from([None, 0.5, 1.0])),
        max_tasks=draw(st.sampled_from([None, 1, 2])),
    )
    tgt = dataclasses.replace(BASE.target, initial=tuple(sorted(target.items())))
    return dataclasses.replace(BASE, classes=tuple(classes), curriculum=cur, target=tgt)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(models(), st.integers(0, 3))
def test_random_plans_are_valid_and_deterministic(model, seed):
    from agcl_dsl.diagnostics import AgclError

    try:
        compiled = compile_model(model, seed)
    except AgclError as e:  # a max_tasks or η that admits nothing is a user error, never a crash
        assert {d.code for d in e.diagnostics} <= {"E103", "E104", "E105"}
        return
    data = plan_to_json(compiled.plan)
    validate_schema(data)
    check_integrity(compiled.plan)
    assert plan_from_json(data) == compiled.plan
    for v in compiled.plan.curriculum.vertices:
        ins = compiled.plan.curriculum.in_edges(v.id)
        if ins:
            assert abs(sum(e.beta for e in ins) - 1.0) <= 1e-9
    assert plan_text(compile_model(model, seed).plan) == plan_text(compiled.plan)
