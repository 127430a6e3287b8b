"""`curriculum auto` (solver.auto): the cheapest predicted strategy is chosen and recorded in plan.json;
"none" when the cost model predicts no gain (a model file of the test's own making), with W104 carrying both
predictions; the plan reads back, is byte-deterministic and carries the chosen shaping."""

from __future__ import annotations

import dataclasses
from dataclasses import astuple
from pathlib import Path

import pytest

from agcl_dsl.diagnostics import AgclError
from agcl_dsl.frontend import check_source
from agcl_dsl.plan import check_integrity, plan_from_json, plan_text, plan_to_json
from solver.auto import SHAPING_METHOD, shaped
from solver.compile import compile_model
from solver.total_cost import LogNormal, Shape, load_model, lognormal_sum, model_text, shipped_model

ROOT = Path(__file__).resolve().parents[2]
POGO = (ROOT / "examples" / "pogo_stick.agcl").read_text()


def _model(text: str):
    result = check_source(text, "auto.agcl")
    if result.model is None:
        raise AgclError(result.errors)
    return result.model


def _auto(text: str = POGO, training: str = ""):
    text = text.replace("curriculum graph {", "curriculum auto {")
    if training:
        text = text.replace("training {", "training {\n  " + training)
    return _model(text)


def _model_file(tmp_path: Path, transfer_shift: float = 0.0, gsrs_shift: float = 0.0) -> Path:
    """The shipped model with the target-after-transfer and GSRS intercepts moved (log interactions)."""
    cm = shipped_model()
    tr = cm.parts["transfer"]
    parts = dict(cm.parts)
    parts["transfer"] = dataclasses.replace(tr, coef=(tr.coef[0] + transfer_shift, *tr.coef[1:]))
    g = cm.methods[SHAPING_METHOD]
    methods = dict(cm.methods)
    methods[SHAPING_METHOD] = dataclasses.replace(g, coef=(g.coef[0] + gsrs_shift, *g.coef[1:]))
    path = tmp_path / "model.json"
    path.write_text(model_text(dataclasses.replace(cm, parts=parts, methods=methods)), encoding="utf-8")
    return path


def test_auto_picks_the_least_predicted_mean_and_records_every_candidate():
    c = compile_model(_auto())
    a = c.plan.auto
    assert a is not None
    means = [s.mean for s in a.candidates]
    assert means == sorted(means)
    assert (a.candidates[0].strategy, a.candidates[0].shaping) == (a.strategy, a.shaping)
    assert {(s.strategy, s.shaping) for s in a.candidates} == {
        (k, s) for k in ("none", "sequence", "graph") for s in ("none", "dfa_distance")
    }
    assert all(s.low <= s.median <= s.high and s.median <= s.mean for s in a.candidates)
    assert c.plan.training.shaping == a.shaping
    assert a.strategy in a.reason or "curriculum" in a.reason
    from solver.explain import explain

    text = explain(c)
    assert "curriculum auto" in text and f"chosen: {a.strategy}, shaping = {a.shaping}" in text
    assert text.count("source tasks: mean") == len(a.candidates)


def test_auto_picks_none_when_the_model_predicts_no_gain(tmp_path):
    cm = load_model(_model_file(tmp_path, transfer_shift=3.0, gsrs_shift=2.0))
    c = compile_model(_auto(), cost_model=cm)
    a = c.plan.auto
    assert a is not None and (a.strategy, a.shaping) == ("none", "none")
    cur = c.plan.curriculum
    assert [v.id for v in cur.vertices] == ["target"] and cur.edges == () and cur.stages == (("target",),)
    w = [d for d in c.warnings if d.code == "W104"]
    assert len(w) == 1 and "W103" not in {d.code for d in c.warnings}
    alone = next(s for s in a.candidates if s.strategy == "none" and s.shaping == "none")
    best_cur = min((s for s in a.candidates if s.strategy != "none"), key=lambda s: s.mean)
    assert f"{alone.mean:,.0f}" in w[0].message and f"{best_cur.mean:,.0f}" in w[0].message
    # plan.json: reads back strictly, passes the integrity checks, same bytes twice
    back = plan_from_json(plan_to_json(c.plan))
    check_integrity(back)
    assert plan_text(back) == plan_text(c.plan)
    assert plan_text(compile_model(_auto(), cost_model=cm).plan) == plan_text(c.plan)


def test_auto_picks_shaping_when_the_model_predicts_it_cheaper(tmp_path):
    cm = load_model(_model_file(tmp_path, gsrs_shift=-2.0))
    c = compile_model(_auto(), cost_model=cm)
    assert c.plan.auto is not None and c.plan.auto.shaping == "dfa_distance"
    assert c.plan.training.shaping == "dfa_distance"
    assert '"shaping": "dfa_distance"' in plan_text(c.plan)


def test_a_written_shaping_is_the_only_one_weighed():
    c = compile_model(_auto(training="shaping = none;"))
    assert c.plan.auto is not None
    assert {s.shaping for s in c.plan.auto.candidates} == {"none"}


def test_a_shaped_curriculum_is_its_sources_plus_the_shaped_target_alone():
    cm = shipped_model()
    c = compile_model(_auto())
    shape = Shape.of_plan(c.plan)
    gsrs = cm.method(SHAPING_METHOD, shape)
    one = LogNormal(9.0, 0.3)
    got = shaped(cm, shape, [one])
    assert got is not None and gsrs is not None
    assert (got.mu, got.sd) == pytest.approx(astuple(lognormal_sum([one, gsrs])))
    assert got.mean == pytest.approx(one.mean + gsrs.mean)  # so never below the shaped target alone


def test_auto_picks_a_curriculum_when_the_model_predicts_it_cheapest(tmp_path):
    cm = load_model(_model_file(tmp_path, transfer_shift=-3.0, gsrs_shift=3.0))
    c = compile_model(_auto(), cost_model=cm)
    a = c.plan.auto
    assert a is not None and a.strategy in ("sequence", "graph") and a.shaping == "none"
    assert len(c.plan.curriculum.vertices) > 1 and not [d for d in c.warnings if d.code == "W104"]


def test_auto_is_refused_without_a_cost_model_for_the_environment():
    text = (ROOT / "examples" / "panda.agcl").read_text().replace("curriculum graph {", "curriculum auto {")
    with pytest.raises(AgclError) as e:
        compile_model(_model(text))
    d = e.value.diagnostics[0]
    assert d.code == "E105" and d.span is not None and "`curriculum auto` needs a cost model" in d.message


def test_plans_without_auto_keep_their_bytes():
    text = plan_text(compile_model(_model(POGO)).plan)
    assert '"auto"' not in text and '"shaping"' not in text
