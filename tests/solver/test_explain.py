"""`--explain`'s total-cost section (solver.explain, solver.total_cost) and the W103 verdict of
`agclc compile`: each task's prediction with its range, the total and the target alone; the warning for the
pogo-stick curriculum under the shipped model, and plan.json the same bytes with it, without it and with no
model."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from agcl_dsl.frontend import load_model
from agcl_dsl.plan import plan_text
from solver.cli import main
from solver.compile import compile_model
from solver.explain import explain
from solver.total_cost import Shape, model_doc, parse_model, shipped_model

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "pogo_stick.agcl"
NUMBER = r"[\d,]+"


@pytest.fixture(scope="module")
def compiled():
    return compile_model(load_model(EXAMPLE))


def test_explain_prints_each_prediction_the_total_and_the_target_alone(compiled):
    text = explain(compiled)
    section = text[text.index("predicted total cost") :]
    p = compiled.prediction
    assert p is not None
    for vid, q in p.tasks:
        assert re.search(
            rf"^  {vid}\s+{q.median:,.0f}  \[\s*{q.low:,.0f} – \s*{q.high:,.0f}\]$", section, re.M
        )
    for label, q in (
        ("sources", p.sources),
        ("target after transfer", p.target),
        ("total", p.total),
        (r"target alone \(scratch\)", p.alone),
    ):
        assert re.search(rf"^  {label}\s+{q.median:,.0f}  \[", section, re.M), label
    assert "from n7 (accepting node) β 1.00" in section
    runs = shipped_model().fit["runs"]
    assert f"fitted on {sum(runs.values())} runs of " in section and "pogo_stick" in section
    assert re.search(
        rf"verdict: the curriculum is predicted to cost more than the target alone \(predicted"
        rf" medians {NUMBER} ≥ {NUMBER}(, with DFA shaping)?\)",
        section,
    )
    # the total is the sum's: more than the sum of the medians is possible, never less than the largest part
    assert p.total.median >= max(q.median for _, q in p.tasks)


def test_the_verdict_warns_for_pogo_stick_and_leaves_the_plan_unchanged(tmp_path, capsys):
    warned, quiet, none = tmp_path / "a.json", tmp_path / "b.json", tmp_path / "c.json"
    assert main(["compile", str(EXAMPLE), "-o", str(warned)]) == 0
    err = capsys.readouterr().err
    assert re.search(
        rf"warning\[W103\]: the curriculum is predicted to cost more than training the target alone: {NUMBER}"
        rf" interactions \(sources {NUMBER}, target after transfer {NUMBER}\) against {NUMBER} from scratch"
        rf"( and {NUMBER} with DFA shaping \(gsrs\))?",
        err,
    )
    p = compile_model(load_model(EXAMPLE)).prediction
    assert p is not None and p.costs_more
    # the hint names what is predicted cheaper: the target alone, else the target alone with shaping
    scratch_hint = "hint: training the target alone (`agcl run plan.json --scratch`) is predicted cheaper"
    shaping_hint = (
        "hint: training the target alone with `training { shaping = dfa_distance; }` is predicted cheaper"
    )
    assert (scratch_hint in err, shaping_hint in err) == (
        p.total.median >= p.alone.median,
        p.total.median < p.alone.median,
    )
    # a target-only method is named when the model predicts it below the curriculum's total
    gsrs = dict(p.methods)["gsrs"]
    assert ("gsrs (reward shaping)" in err) == (gsrs.median < p.total.median)
    # a model under which the curriculum is cheaper: no warning, the same plan
    doc = model_doc(shipped_model())
    doc["parts"]["scratch"]["coefficients"]["intercept"] += 2.0
    cheap = tmp_path / "cheap_scratch_is_dear.json"
    cheap.write_text(json.dumps(doc), encoding="utf-8")
    assert main(["compile", str(EXAMPLE), "-o", str(quiet), "--cost-model", str(cheap)]) == 0
    assert "W103" not in capsys.readouterr().err
    plain = compile_model(load_model(EXAMPLE), predict=False)
    assert plain.prediction is None and not plain.warnings
    none.write_text(plan_text(plain.plan), encoding="utf-8")
    assert warned.read_bytes() == quiet.read_bytes() == none.read_bytes()


def test_compile_model_reports_the_verdict_as_a_warning(compiled):
    (w,) = compiled.warnings
    assert w.code == "W103" and w.severity == "warning"
    assert compiled.prediction is not None and compiled.prediction.costs_more


def test_a_bad_cost_model_file_is_e109_exit_2(tmp_path, capsys):
    bad = tmp_path / "m.json"
    bad.write_text(json.dumps({"version": "agcl-cost-model/0"}), encoding="utf-8")
    out = tmp_path / "p.json"
    assert main(["compile", str(EXAMPLE), "-o", str(out), "--cost-model", str(bad)]) == 2
    assert capsys.readouterr().err.startswith(f"error[E109]: {bad}: not a cost model: version")
    assert not out.exists()


def test_an_environment_without_a_model_gets_no_prediction_and_no_verdict():
    c = compile_model(load_model(ROOT / "examples" / "turtlebot.agcl"))
    assert c.prediction is None and not [w for w in c.warnings if w.code == "W103"]
    assert "predicted total cost: no prediction (it covers agcl/Crafting-v0 only" in explain(c)


def test_a_model_for_another_environment_predicts_nothing(compiled):
    doc = model_doc(shipped_model())
    doc["environment"] = "agcl/Other-v0"
    assert parse_model(doc).predict(Shape.of_plan(compiled.plan)) is None
