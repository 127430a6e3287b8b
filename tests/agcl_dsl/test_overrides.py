"""`--set KEY=VALUE` over a checked model: read as the file's `training { }` reads it, with its codes."""

from __future__ import annotations

from pathlib import Path

import pytest

from agcl_dsl.clitools import UsageError
from agcl_dsl.frontend import load_model
from agcl_dsl.model import Threshold
from agcl_dsl.overrides import with_noise_seed, with_overrides

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def pogo():
    return load_model(EXAMPLES / "pogo_stick.agcl")


def test_options_merge_over_the_file_and_fields_replace_it(pogo):
    model = with_overrides(
        pogo,
        ["lr=0.0005", "double_dqn=false", 'hidden="32x32"', "budget=5000"]
        + ["threshold=success 0.9 over 20 episodes"],
    )
    options = dict(model.training.options)
    assert options["lr"] == 0.0005 and options["double_dqn"] is False and options["hidden"] == "32,32"
    assert {k: v for k, v in options.items() if k not in ("lr", "double_dqn", "hidden")} == {
        k: v for k, v in pogo.training.options if k not in ("lr", "double_dqn", "hidden")
    }
    assert [k for k, _ in model.training.options] == sorted(options)
    assert model.training.budget == 5000 and model.training.threshold == Threshold("success", 0.9, 20)
    assert model.training.source_threshold == pogo.training.source_threshold
    assert model.curriculum == pogo.curriculum and with_overrides(pogo, []) is pogo


@pytest.mark.parametrize(
    ("item", "code", "text"),
    [
        ("plateau_min_interactons=3", "E019", "did you mean 'plateau_min_interactions'?"),
        ("lr=-1", "E027", "'lr' must be greater than 0, not -1"),
        ("lr=abc", "E026", "'lr' expects a number"),
        ("num_envs=2.7", "E026", "expects an integer, not 2.7"),
        ('double_dqn="false"', "E026", "expects true or false"),
        ("threshold=success 2 over 40 episodes", "E027", "at most 1"),
        ("reward_scale=1e15", "E027", "'reward_scale' must be at most 1e+12"),
        ("num_envs=2048", "E027", "'num_envs' must be at most 1024, not 2048"),
        ("algorithm=ppo", "E301", "cannot be set on the command line"),
        ("lr", "E301", "expected KEY=VALUE"),
        ("lr=0.1; budget = 3", "E301", "cannot read it as"),
    ],
)
def test_mistakes_name_the_item_and_carry_the_languages_code(pogo, item, code, text):
    with pytest.raises(UsageError) as info:
        with_overrides(pogo, [item])
    error = info.value
    assert error.code == code and text in error.render() and (error.path or "").startswith("--set")


def test_a_key_given_twice_is_refused(pogo):
    with pytest.raises(UsageError, match="'lr' is set twice") as info:
        with_overrides(pogo, ["lr=0.1", "lr=0.2"])
    assert info.value.code == "E018"


def test_noise_seed_needs_a_noise_declaration(pogo):
    noisy = load_model(EXAMPLES / "pogo_noisy.agcl")
    assert with_noise_seed(noisy, 7).noise.seed == 7 and noisy.noise.seed != 7
    with pytest.raises(UsageError, match="declares no noise"):
        with_noise_seed(pogo, 7)
