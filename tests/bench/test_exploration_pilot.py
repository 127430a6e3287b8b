"""bench/exploration_pilot.py: one task trained from scratch under the levers, the same numbers for the same
arguments, the levers applied, and `--out` a run directory `agcl render` draws."""

from __future__ import annotations

import pytest

from agcl.cli import main
from bench.exploration_pilot import options_label, pilot
from runtime.dqn import DQNConfig
from tests.runtime.compiled import write_plan

SMALL = {"hidden": "16,16", "num_envs": 4, "learning_starts": 100, "batch_size": 16}


def test_the_pilot_is_deterministic_and_applies_the_levers(tmp_path):
    plan = write_plan("tree_and_rock", tmp_path / "plan.json")
    a = pilot(plan, "target", 800, 0, SMALL, {})
    b = pilot(plan, "target", 800, 0, SMALL, {})
    assert a.numbers() == b.numbers() and a.interactions == 800 and not a.transferred
    repeated = pilot(plan, "target", 800, 0, SMALL, {"action_repeat": 3})
    assert repeated.numbers() != a.numbers() and repeated.interactions >= 800
    sized = pilot(plan, "target", 800, 0, {**SMALL, "eps_decay_horizons": 0.5}, {})
    assert [p.epsilon for p in sized.curve] != [p.epsilon for p in a.curve]  # 300 interactions, not 20,000
    assert sized.curve[-1].epsilon == pytest.approx(0.05)


def test_out_keeps_a_run_directory_agcl_render_draws(tmp_path, capsys):
    plan = write_plan("tree_and_rock", tmp_path / "plan.json")
    run = tmp_path / "run"
    result = pilot(plan, "n2", 400, 1, SMALL, {}, out=run)
    assert (run / "run.json").is_file() and (run / "checkpoints" / "n2.pt").is_file()
    image = tmp_path / "n2.png"
    args = ["render", str(plan), "--run", str(run), "--task", "n2", "--out", str(image), "--max-steps", "4"]
    assert main(args) == 0
    assert image.stat().st_size > 0
    assert f"after {result.interactions} interactions" in capsys.readouterr().out


def test_evaluate_counts_fresh_episodes_deterministically(tmp_path):
    from bench.exploration_pilot import _spec, evaluate

    plan = write_plan("tree_and_rock", tmp_path / "plan.json")
    _, network = pilot(plan, "n2", 400, 0, SMALL, {}, keep=True)
    spec = _spec(plan, "n2", {})
    random = [evaluate(spec, network, 20, 7, 1.0) for _ in range(2)]
    assert random[0] == random[1] and 0 < random[0] <= 1  # one rock in a small world: chance finds it
    assert (random[0] * 20) == round(random[0] * 20)  # a share of exactly 20 episodes


def test_init_starts_from_a_kept_checkpoint(tmp_path):
    plan = write_plan("tree_and_rock", tmp_path / "plan.json")
    pilot(plan, "n2", 400, 1, SMALL, {}, out=tmp_path / "run")
    start = tmp_path / "run" / "checkpoints" / "n2.pt"
    a = pilot(plan, "target", 800, 0, SMALL, {}, init=start)
    assert a.transferred and a.numbers() == pilot(plan, "target", 800, 0, SMALL, {}, init=start).numbers()
    assert a.numbers() != pilot(plan, "target", 800, 0, SMALL, {}).numbers()


def test_the_header_names_every_option_the_pilot_trains_with_and_where_it_came_from():
    """A plan that sets options of its own (here hindsight and n_step) trains with them even where the
    command line sets none: the header says so, so a run labelled "default" is one."""
    plan_options = {"hindsight": True, "n_step": 3}
    given = {"eps_by_node": "true", "n_step": "2"}
    config = DQNConfig.from_options({**plan_options, **given})
    label = options_label(config, given, {"action_repeat": "2"})
    assert label == "n_step=2 hindsight=true (plan) eps_by_node=true action_repeat=2"
    plan_only = options_label(DQNConfig.from_options(plan_options), {}, {})
    assert plan_only == "n_step=3 (plan) hindsight=true (plan)"
    assert options_label(DQNConfig(), {}, {}) == "default"
