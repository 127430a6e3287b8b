"""`scale = log`: each parameter's similarity on log(1 + v) — scores by hand, the geometric spacing it gives a
1-parameter ladder, its place in the plan and in --explain, and the models it refuses."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from agcl_dsl.diagnostics import AgclError
from agcl_dsl.frontend import load_model
from agcl_dsl.plan import plan_from_json, plan_text
from solver import exhaustive, search
from solver.compile import compile_model
from solver.explain import explain
from solver.instance import GoalOp, Instance, IntRange, ParamSpec, PathSpec, Slot
from solver.similarity import Scorer, param_score, score_extent

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _side(scale: str) -> ParamSpec:
    return ParamSpec("world.side", "int", 6.0, 20.0, 20.0, 20.0, scale=scale)


def test_log_scores_by_hand():
    p = _side("log")
    assert param_score(6.0, p) == pytest.approx(math.log(7) / math.log(21))
    assert param_score(20.0, p) == 1.0
    assert score_extent(p, False) == pytest.approx(1 - math.log(7) / math.log(21))
    zero = ParamSpec("gems.env", "int", 0.0, 4.0, 0.0, 0.0, scale="log")  # the zero-target rule on log(1 + v)
    assert param_score(1.0, zero) == pytest.approx(1 - math.log(2) / math.log(5))
    assert param_score(4.0, zero) == pytest.approx(0.0)
    values = np.array([6.0, 9.0, 13.0, 20.0])  # an array is scored elementwise, as each value alone
    for q in (p, zero, _side("linear")):
        assert param_score(values, q).tolist() == [param_score(float(v), q) for v in values]
    # equal ratios of 1 + v are equal steps: 7 → 21 in two steps of ×√3
    assert param_score(7 * math.sqrt(3) - 1, p) - param_score(6.0, p) == pytest.approx(
        param_score(20.0, p) - param_score(7 * math.sqrt(3) - 1, p)
    )


def test_a_jump_on_the_log_scale_by_hand():
    """One parameter: J = ½ (c(Δf/R) + c(Δf^g/R^g)) / 1, with f and R on log(1 + v); 6 → 20 spans the whole
    range, δ = 1 on both states, and c(1) = 1."""
    p = _side("log")
    slot = Slot(1, (0, 1), ("e",), ((6.0, 13.0),), (GoalOp(False, 0.0),))
    inst = Instance((p,), (slot,), (PathSpec((0, 1), ("e",), (0,)),), (20.0,), (20.0,), (1,))
    scorer = Scorer.of(inst, "smooth")
    assert scorer.jump_between(scorer.scores(0, (6.0,)), scorer.scores(None, ())) == pytest.approx(1.0)
    half = scorer.jump_between(scorer.scores(0, (6.0,)), scorer.scores(0, (13.0,)))
    delta = (math.log(14) - math.log(7)) / (math.log(21) - math.log(7))
    assert half == pytest.approx(scorer.jump.component(delta))


def test_log_refuses_a_negative_value():
    with pytest.raises(ValueError, match="≥ 0"):
        param_score(-1.0, _side("log"))
    with pytest.raises(ValueError, match="≥ 0"):
        param_score(np.array([1.0, -2.0]), _side("log"))
    assert param_score(-1.0, _side("linear")) == -1 / 20


def _ladder(scale: str) -> Instance:
    """A world side in [6, 20] (target 20) and three source tasks, one per node of one path, each free in
    [6, 20]; under `smooth` the path starts from its origin, side 6, so four jumps lead 6 → 20."""
    dom = (tuple(float(v) for v in range(6, 21)),)
    slots = tuple(Slot(k, tuple(range(k + 1)), ("e",) * k, dom, (GoalOp(False, 0.0),)) for k in (1, 2, 3))
    path = PathSpec((0, 1, 2, 3), ("e", "e", "e"), (0, 1, 2))
    return Instance((_side(scale),), slots, (path,), (20.0,), (20.0,), (3,))


def test_a_one_parameter_ladder_is_spaced_geometrically_on_the_log_scale():
    log = search.sequence(_ladder("log"), "smooth")
    geometric = [7 * 3 ** (k / 4) - 1 for k in (1, 2, 3)]  # 1 + v from 7 to 21 in four equal ratios
    assert [c[0] for c in log.configs] == [float(round(v)) for v in geometric] == [8.0, 11.0, 15.0]
    linear = search.sequence(_ladder("linear"), "smooth")
    arithmetic = [6 + 3.5 * k for k in (1, 2, 3)]  # 6 → 20 in four equal steps
    assert all(abs(c[0] - v) <= 1 for c, v in zip(linear.configs, arithmetic, strict=True))  # ties: 9, 12, 16
    assert all(a[0] < b[0] for a, b in zip(log.configs, linear.configs, strict=True))
    for inst, got in ((_ladder("log"), log), (_ladder("linear"), linear)):
        brute = exhaustive.sequence(inst, "smooth")
        assert brute.configs == got.configs and brute.score == pytest.approx(got.score, abs=1e-12)


def test_an_integer_range_kept_as_an_interval_is_refused_on_the_log_scale():
    inst = _ladder("log")
    wide = dataclasses.replace(
        inst, slots=tuple(dataclasses.replace(s, domains=(IntRange.of(6, 20),)) for s in inst.slots)
    )
    with pytest.raises(ValueError, match="needs listed values"):
        search.sequence(wide, "smooth")
    linear = dataclasses.replace(wide, params=(_side("linear"),))
    assert search.sequence(linear, "smooth").configs == search.sequence(_ladder("linear"), "smooth").configs


def _with(model, **settings):
    return dataclasses.replace(model, curriculum=dataclasses.replace(model.curriculum, **settings))


def test_the_plan_records_a_log_scale_and_leaves_the_default_out():
    model = load_model(EXAMPLES / "tree_and_rock.agcl")
    linear = compile_model(model, backend="highs")
    log = compile_model(_with(model, scale="log"), backend="highs")
    assert "scale" not in json.loads(plan_text(linear.plan))["curriculum"]
    data = json.loads(plan_text(log.plan))
    assert data["curriculum"]["scale"] == "log"
    assert plan_from_json(data) == log.plan
    text = explain(log)
    assert "jump = smooth, scale = log" in text.splitlines()[0] and "log(1 + v)" in text
    assert "scale =" not in explain(linear).splitlines()[0]
    for v in log.plan.curriculum.vertices:  # the plan's similarities are the log scale's
        slot, config = log.chosen[v.id]
        assert v.sim_t == pytest.approx(log.scorer.point(slot, config)[0], abs=1e-9)
        assert log.instance.params[0].scale == "log"


def _refused(model, **kwargs) -> AgclError:
    with pytest.raises(AgclError) as e:
        compile_model(model, backend="highs", **kwargs)
    return e.value


def test_a_parameter_that_can_be_negative_is_refused_at_the_setting(tmp_path):
    text = (EXAMPLES / "tree_and_rock.agcl").read_text()
    text = text.replace("jump = smooth;", "jump = smooth;\n  scale = log;")
    gems = "  distractor class gems { env: int in [-2, 2]; }\n"
    text = text.replace("  class rocks {", gems + "  class rocks {")
    text = text.replace("    rocks.inv = 0;", "    rocks.inv = 0;\n    gems.env = 1;")
    path = tmp_path / "neg.agcl"
    path.write_text(text)
    (d,) = _refused(load_model(path)).diagnostics
    line = text.splitlines().index("  scale = log;") + 1
    assert (d.code, d.span.line, d.span.col) == ("E105", line, 3)
    assert "gems.env takes -2" in d.message and "[-2, 2]" in d.message
    assert any("scale = linear" in h for h in d.hints)


def test_log_needs_listed_values():
    model = _with(load_model(EXAMPLES / "turtlebot.agcl"), scale="log")
    (d,) = _refused(model, continuous="exact").diagnostics
    assert d.code == "E105" and "sampled values" in d.message
    wide = _with(load_model(EXAMPLES / "tree_and_rock.agcl"), scale="log")
    (d,) = _refused(wide, value_limit=3).diagnostics
    assert d.code == "E107" and "over the value limit" in d.message and "--value-limit" in d.hints[0]
