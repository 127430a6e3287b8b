"""`agcl bench` method `agcl-auto`: its plan is compiled with `--kind auto` (plan.json records the choice),
kept in a file of its own, and run with the result named agcl-auto and the choice in its details."""

from __future__ import annotations

import json
from pathlib import Path

from agcl.bench.experiment import load_experiment
from agcl.bench.plans import VARIANTS, build_jobs
from agcl_dsl.plan import plan_from_json
from runtime.baselines import METHODS, run_method
from runtime.dqn import DQNConfig
from runtime.executor import RunSettings

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
TINY = DQNConfig(learning_starts=200, batch_size=32, hidden=(16, 16), num_envs=8, target_update=50)


def _jobs(tmp_path: Path):
    path = tmp_path / "exp.toml"
    path.write_text(
        f'task = "{EXAMPLES / "tree_and_rock.agcl"}"\nmethods = ["agcl-auto", "agcl-sequence", "scratch"]\n'
        "seeds = 1\nbudget = 1200\n"
    )
    exp = load_experiment(str(path))
    return {j.method: j for j in build_jobs(exp, exp.tasks, exp.methods, 1, None)}


def test_agcl_auto_is_a_method_compiled_with_curriculum_auto(tmp_path):
    assert "agcl-auto" in METHODS and VARIANTS["agcl-auto"] == (("kind", "auto"),)
    jobs = _jobs(tmp_path)
    auto = plan_from_json(json.loads(jobs["agcl-auto"].plan.text))
    assert auto.auto is not None
    assert jobs["agcl-auto"].plan.path == Path("plans/tree_and_rock/auto-smooth.json")
    assert len({j.plan.path for j in jobs.values()}) == 3  # no other method's file is overwritten
    assert plan_from_json(json.loads(jobs["agcl-sequence"].plan.text)).auto is None
    assert auto.training.shaping == auto.auto.shaping


def test_agcl_auto_runs_the_chosen_plan(tmp_path):
    plan = plan_from_json(json.loads(_jobs(tmp_path)["agcl-auto"].plan.text))
    assert plan.auto is not None
    got = run_method("agcl-auto", plan, tmp_path / "run", RunSettings(budget=1_200, seed=1, workers=1), TINY)
    assert got.method == "agcl-auto"
    assert got.details["auto"] == {"strategy": plan.auto.strategy, "shaping": plan.auto.shaping}
    assert set(got.details["tasks"]) == {v.id for v in plan.curriculum.vertices}


def test_a_plan_of_the_target_alone_runs_as_the_target_alone(tmp_path):
    """`curriculum auto` choosing none (under a model that prices every transfer high) gives a plan whose one
    task is the target; it runs, spending all of the budget on the target."""
    import dataclasses

    from agcl_dsl.frontend import check_source
    from solver.compile import compile_model
    from solver.total_cost import shipped_model

    cm = shipped_model()
    tr = cm.parts["transfer"]
    cm = dataclasses.replace(
        cm, parts={**cm.parts, "transfer": dataclasses.replace(tr, coef=(tr.coef[0] + 5, *tr.coef[1:]))}
    )
    text = (EXAMPLES / "tree_and_rock.agcl").read_text().replace("curriculum graph {", "curriculum auto {")
    model = check_source(text, "tree_and_rock.agcl").model
    assert model is not None
    plan = compile_model(model, cost_model=cm).plan
    assert plan.auto is not None and plan.auto.strategy == "none"
    got = run_method("agcl-auto", plan, tmp_path / "run", RunSettings(budget=800, seed=1, workers=1), TINY)
    assert got.source_interactions == 0 and set(got.details["tasks"]) == {"target"}
    assert got.target_interactions == 800 or got.reached
