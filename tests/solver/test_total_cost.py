"""The total-cost model (solver.total_cost): the fit recovers known coefficients, a coefficient the data
cannot identify stays at its prior, censored targets enter the fit as censored (Tobit) and recover what
excluding them cannot, a task's DFA steps, the Fenton–Wilkinson sum, the model file round trip and its
errors, and the shipped model's predictions for a small curriculum."""

from __future__ import annotations

import json
import math
import random
from pathlib import Path

import pytest

from solver.total_cost import (
    ASSUMED_SD,
    PRIORS,
    CostModelError,
    LogNormal,
    Record,
    Shape,
    ShapeEdge,
    ShapeVertex,
    dfa_steps,
    fit,
    fit_part,
    load_model,
    lognormal_sum,
    model_text,
    parse_model,
    shipped_model,
    task_steps,
)

ROOT = Path(__file__).resolve().parents[2]


def _world(side: float, objects: int) -> dict[str, float]:
    return {"world_size.width": side, "world_size.height": side, "trees.env": objects, "trees.inv": 0.0}


def _source_x(side: float, objects: int, inherits: float, steps: float = 0.0) -> dict[str, float]:
    x = {"intercept": 1.0, "log_side": math.log(side / 12), "objects": objects, "inherits": inherits}
    return {**x, "steps": steps}


def _scratch_x(side: float, objects: int, steps: float = 0.0) -> dict[str, float]:
    return {"intercept": 1.0, "log_side": math.log(side / 12), "objects": objects, "steps": steps}


def test_fit_recovers_known_coefficients_from_synthetic_records():
    rng = random.Random(3)
    truth = {"intercept": 8.0, "log_side": 2.0, "objects": 0.3, "inherits": -0.8, "steps": 0.4}
    recs = []
    for _ in range(400):
        x = _source_x(rng.randint(6, 20), rng.randint(0, 6), float(rng.random() < 0.5), rng.randint(-3, 0))
        mu = sum(truth[k] * x[k] for k in truth)
        recs.append(Record("source", x, round(math.exp(mu + rng.gauss(0, 0.2))), True, "t", "agcl-graph"))
    scratch_truth = (10.5, 2.5, 0.1)
    for _ in range(200):
        side, objects = rng.randint(8, 24), rng.randint(2, 9)
        x0 = _scratch_x(side, objects)
        mu0 = scratch_truth[0] + scratch_truth[1] * x0["log_side"] + scratch_truth[2] * objects
        recs.append(Record("scratch", x0, round(math.exp(mu0 + rng.gauss(0, 0.3))), True, "t", "scratch"))
        xt = {
            "intercept": 1.0,
            "not_accepting": float(rng.random() < 0.5),
            "jump": rng.random() * 0.3,
            "steps": 0.0,
        }
        mut = mu0 - 1.0 + 0.7 * xt["not_accepting"] + 1.5 * xt["jump"]
        recs.append(Record("transfer", xt, round(math.exp(mut + rng.gauss(0, 0.3))), True, "t", "g", x0))
        xm = {"intercept": 1.0, "steps": 0.0}
        recs.append(Record("method", xm, round(math.exp(mu0 - 0.25)), True, "t", "gsrs", x0))
    m = fit(recs)
    src = dict(zip(m.parts["source"].features, m.parts["source"].coef, strict=True))
    for k, v in truth.items():
        assert src[k] == pytest.approx(v, abs=0.06), k
    assert m.parts["source"].sd == pytest.approx(0.2, abs=0.03)
    assert m.parts["scratch"].coef[:3] == pytest.approx(scratch_truth, abs=0.1)
    assert m.parts["scratch"].coef[3] == pytest.approx(0.0, abs=1e-9)  # steps never varies: at its prior
    assert m.parts["transfer"].coef[:3] == pytest.approx((-1.0, 0.7, 1.5), abs=0.25)
    assert m.methods["gsrs"].coef[0] == pytest.approx(-0.25, abs=0.1)


def test_a_coefficient_the_data_cannot_identify_stays_at_its_prior():
    # one world side and one object count: only the intercept is seen
    xs = [{"intercept": 1.0, "log_side": 0.0, "objects": 7.0}] * 6
    ys = [math.log(v) for v in (30_000, 35_000, 40_000, 32_000, 38_000, 36_000)]
    coef, cov, sd, dof, assumed = fit_part(("intercept", "log_side", "objects"), xs, ys, [0.0] * 6)
    assert coef[1] == pytest.approx(PRIORS["log_side"][0]) and coef[2] == pytest.approx(0.0, abs=1e-9)
    assert math.sqrt(cov[1][1]) == pytest.approx(PRIORS["log_side"][1])
    assert coef[0] + 7 * coef[2] == pytest.approx(sum(ys) / 6)
    assert dof == pytest.approx(5.0) and not assumed
    # one record leaves no degree of freedom: the sd is the stated assumption
    *_, sd1, dof1, assumed1 = fit_part(("intercept",), xs[:1], ys[:1], [0.0])
    assert assumed1 and sd1 == ASSUMED_SD and dof1 == pytest.approx(0.0)


def test_censored_targets_enter_as_censored_and_sources_are_kept_at_what_they_spent():
    x0 = _scratch_x(12, 7)
    xs = _source_x(10, 5, 1.0)
    recs = [
        Record("scratch", x0, 30_000, True, "t", "scratch"),
        Record("scratch", x0, 40_000, True, "t", "scratch"),
        Record("scratch", x0, 35_000, True, "t", "scratch"),
        Record("scratch", x0, 300_000, False, "t", "scratch"),
        Record("source", xs, 10_000, True, "t", "g"),
        Record("source", xs, 20_000, False, "t", "g"),
    ]
    m = fit(recs)
    s = m.parts["scratch"]
    assert (s.records, s.censored) == (4, 1)
    # the censored run says "more than 300,000": the median rises above the three that reached it
    reached_only = fit([r for r in recs if r.reached or r.part == "source"])
    assert reached_only.parts["scratch"].censored == 0
    assert m.alone(_shape()).median > 1.2 * reached_only.alone(_shape()).median
    src = m.parts["source"]
    assert (src.records, src.unreached) == (2, 1)
    assert "transfer" not in m.parts  # no records: no part, and no prediction of a curriculum
    assert m.predict(_shape()) is None


def test_the_censored_fit_recovers_what_dropping_censored_runs_biases():
    """Log-normal times cut at a cap: the Tobit fit finds the true mean and sd; the reached runs alone are
    biased low."""
    rng = random.Random(5)
    mu, sd, cap = math.log(200_000), 0.8, 300_000
    xs, ys, cens = [], [], []
    for _ in range(400):
        y = mu + rng.gauss(0, sd)
        xs.append({"intercept": 1.0})
        ys.append(min(y, math.log(cap)))
        cens.append(y >= math.log(cap))
    assert 0.2 < sum(cens) / len(cens) < 0.5
    coef, cov, fitted_sd, dof, assumed = fit_part(("intercept",), xs, ys, [0.0] * len(xs), cens)
    assert coef[0] == pytest.approx(mu, abs=0.1) and fitted_sd == pytest.approx(sd, abs=0.1)
    assert math.sqrt(cov[0][0]) < 0.1 and not assumed
    kept = [y for y, c in zip(ys, cens, strict=True) if not c]
    (low,), *_ = fit_part(("intercept",), xs[: len(kept)], kept, [0.0] * len(kept))
    assert low < mu - 0.2


def test_a_tasks_steps_are_its_fewest_dfa_transitions_less_four():
    # 0 → 1 → 2 → 3 (accepting), a shortcut 0 → 2, self-loops left out
    steps = dfa_steps(0, [(0, 0), (0, 1), (1, 2), (0, 2), (2, 3), (3, 3)])
    assert steps == {0: 0, 1: 1, 2: 1, 3: 2}
    shape = _shape()
    assert shape.steps == {0: 0, 1: 1, 2: 2}
    assert [task_steps(shape, v) for v in ("a", "b", "target")] == [-3.0, -2.0, -2.0]


def test_lognormal_sum_matches_mean_and_variance():
    parts = [LogNormal(8.0, 0.3), LogNormal(9.0, 0.6), LogNormal(7.5, 0.1)]
    s = lognormal_sum(parts)
    assert s.mean == pytest.approx(sum(p.mean for p in parts))
    var = sum((math.exp(p.sd**2) - 1) * math.exp(2 * p.mu + p.sd**2) for p in parts)
    assert (math.exp(s.sd**2) - 1) * s.mean**2 == pytest.approx(var)
    one = lognormal_sum([LogNormal(5.0, 0.4)])
    assert (one.mu, one.sd) == pytest.approx((5.0, 0.4))


def _shape() -> Shape:
    """A two-source chain on the crafting env: a → b → target, b at the accepting node 2."""
    return Shape(
        "agcl/Crafting-v0",
        (
            ShapeVertex("a", _world(7, 1), 1, False),
            ShapeVertex("b", _world(10, 5), 2, False),
            ShapeVertex("target", _world(12, 7), 2, True),
        ),
        (ShapeEdge("a", "b", 0.1, 1.0), ShapeEdge("b", "target", 0.08, 1.0)),
        frozenset({2}),
        dfa_steps(0, [(0, 1), (1, 2)]),
    )


def test_prediction_of_a_curriculum_adds_its_tasks_and_offsets_the_target_by_scratch():
    m = shipped_model()
    shape = _shape()
    p = m.predict(shape)
    assert p is not None and [vid for vid, _ in p.tasks] == ["a", "b"]
    src = m.parts["source"]
    a = dict(zip(src.features, src.coef, strict=True))
    want_a = a["intercept"] + a["log_side"] * math.log(7 / 12) + a["objects"] * 1 - 3 * a["steps"]
    assert p.tasks[0][1].mu == pytest.approx(want_a)
    assert p.tasks[1][1].mu == pytest.approx(
        want_a + a["log_side"] * math.log(10 / 7) + 4 * a["objects"] + a["inherits"] + a["steps"]
    )
    t = dict(zip(m.parts["transfer"].features, m.parts["transfer"].coef, strict=True))
    assert p.target.mu == pytest.approx(p.alone.mu + t["intercept"] + t["jump"] * 0.08 - 2 * t["steps"])
    assert p.total.mean == pytest.approx(sum(q.mean for _, q in p.tasks) + p.target.mean)
    assert p.costs_more == (p.total.median >= p.alone.median)
    # another environment: no prediction
    other = Shape("agcl/Turtlebot-v0", shape.vertices, shape.edges, shape.accepting, shape.steps)
    assert m.predict(other) is None


def test_model_file_round_trips_and_bad_files_are_e109(tmp_path):
    m = shipped_model()
    again = parse_model(json.loads(model_text(m)))
    assert again.parts == m.parts and again.methods == m.methods
    assert model_text(again) == model_text(m)
    bad = tmp_path / "m.json"
    bad.write_text("{}", encoding="utf-8")
    with pytest.raises(CostModelError) as e:
        load_model(bad)
    assert e.value.code == "E109" and "version" in str(e.value)
    bad.write_text("not json", encoding="utf-8")
    with pytest.raises(CostModelError, match="not a cost model"):
        load_model(bad)
    with pytest.raises(CostModelError, match="cannot read"):
        load_model(tmp_path / "missing.json")


def test_the_shipped_model_is_the_packaged_file_and_names_its_fit_data():
    path = ROOT / "solver" / "data" / "cost_model.json"
    doc = json.loads(path.read_text(encoding="utf-8"))
    assert model_text(shipped_model()) == path.read_text(encoding="utf-8")
    fit_data = doc["fit"]
    assert fit_data["dirs"] and fit_data["runs"] and fit_data["source_commits"]
    assert set(doc["parts"]) == {"source", "scratch", "transfer"}
    assert {"residual_sd", "leave_one_task_out", "checks"} <= set(fit_data["quality"])
