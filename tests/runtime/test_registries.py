"""One truth per fact: what `agclc check` accepts in `environment { }` and `training { }` is what the runtime
accepts, and every key the runtime reads the check accepts. Both sides are derived here from the registries
(`agcl_dsl.environments`, `agcl_dsl.learners`), so a key added to one side only fails these tests."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from collections.abc import Iterator, Mapping
from pathlib import Path

import pytest

from agcl_dsl.checks.settings import TRAINING_FIELDS, training_block
from agcl_dsl.environments import ENVIRONMENTS
from agcl_dsl.frontend import check_source
from agcl_dsl.learners import KNOWN_ALGORITHMS, LEARNERS, Option
from agcl_dsl.plan.schema import plan_schema
from runtime.dqn import DQNConfig
from runtime.envs import CRAFTING_ID, PANDA_ID, make_vec_env
from runtime.envs.panda import TARGET_CLASSES as PANDA_CLASSES
from tests.agcl_dsl.test_golden_diagnostics import BASE
from tests.runtime.envs.worlds import POGO_CLASSES, TARGET

PANDA_CONFIG = {
    "world_size.length": 20.0,
    "world_size.width": 20.0,
    "world_size.height": 20.0,
    "objects.count": 1,
}
RUNTIMES = {"dqn": DQNConfig}  # each learner of the registry and the config class the runtime builds for it
_ANNOTATION = {"int": "int", "float": "float", "bool": "bool", "widths": "tuple[int, ...]"}


def _other_value(option: Option) -> tuple[str, object]:
    """A value other than the default, within range: (as written in .agcl, as the runtime holds it)."""
    if option.kind == "bool":
        return ("false" if option.default else "true"), not option.default
    if option.kind == "widths":
        return '"32x16"', (32, 16)
    if option.kind == "int":
        value = (
            option.default + 1 if option.hi is None or option.default + 1 <= option.hi else option.default - 1
        )
        return str(value), value
    value = option.default / 2
    assert option.lo is None or value >= option.lo
    return repr(value), value


def _with_training(settings: str) -> str:
    """BASE with `settings` in its training block, on the Panda: an environment where every option applies
    (`hindsight` needs a movable goal, E039)."""
    on_panda = BASE.replace(f'environment "{CRAFTING_ID}"', f'environment "{PANDA_ID}"', 1)
    assert on_panda != BASE
    return on_panda.replace("training { ", f"training {{ {settings} ", 1)


def test_every_learner_has_a_runtime_and_the_plan_schema_allows_exactly_them():
    assert set(RUNTIMES) == set(LEARNERS) == set(KNOWN_ALGORITHMS)
    training = plan_schema()["$defs"]["PlanTraining"]
    assert training["properties"]["algorithm"]["enum"] == list(KNOWN_ALGORITHMS)


@pytest.mark.parametrize("algorithm", sorted(LEARNERS))
def test_the_runtime_config_is_the_registry_entry(algorithm):
    learner, config = LEARNERS[algorithm], RUNTIMES[algorithm]
    fields = dataclasses.fields(config)
    assert tuple(f.name for f in fields) == learner.option_names
    assert dataclasses.asdict(config()) == {k: v for k, v in learner.defaults.items()}
    assert {f.name: f.type for f in fields} == {o.name: _ANNOTATION[o.kind] for o in learner.options}


@pytest.mark.parametrize("algorithm", sorted(LEARNERS))
def test_every_option_the_check_accepts_reaches_the_runtime(algorithm):
    learner, config = LEARNERS[algorithm], RUNTIMES[algorithm]
    accepted = set(training_block(algorithm).specs) - set(TRAINING_FIELDS)
    assert accepted == {f.name for f in dataclasses.fields(config)}  # what from_options reads
    written = {o.name: _other_value(o) for o in learner.options}
    text = "; ".join(f"{name} = {literal}" for name, (literal, _) in written.items())
    result = check_source(_with_training(f"algorithm = {algorithm}; {text};"), "all_options.agcl")
    assert result.diagnostics == ()
    built = config.from_options(dict(result.model.training.options))
    assert {name: getattr(built, name) for name in written} == {n: v for n, (_, v) in written.items()}


@pytest.mark.parametrize("algorithm", sorted(LEARNERS))
def test_every_field_the_runtime_reads_is_a_known_training_key(algorithm):
    for field in dataclasses.fields(RUNTIMES[algorithm]):
        literal, _ = _other_value(LEARNERS[algorithm].option(field.name))
        result = check_source(_with_training(f"{field.name} = {literal};"), "one_option.agcl")
        assert result.diagnostics == (), field.name


def _bounds(option: Option) -> Iterator[tuple[float, bool]]:
    """(value, whether the check accepts it) at and just past each bound of a numeric option."""
    step = 1 if option.kind == "int" else 1e-3
    if option.lo is not None:
        yield option.lo, not option.lo_open
        yield option.lo - step, False
        if option.lo_open:
            yield option.lo + step, True
    if option.hi is not None:
        yield option.hi, True
        yield option.hi + step, False


@pytest.mark.parametrize("algorithm", sorted(LEARNERS))
def test_the_check_and_the_runtime_agree_at_the_bounds(algorithm):
    """A value the check accepts the runtime builds; one past a bound the check refuses (E027)."""
    for option in LEARNERS[algorithm].options:
        for value, accepted in _bounds(option):
            literal = str(int(value)) if option.kind == "int" else repr(float(value))
            result = check_source(_with_training(f"{option.name} = {literal};"), "bound.agcl")
            assert [d.code for d in result.diagnostics] == ([] if accepted else ["E027"]), (
                option.name,
                value,
            )
            if accepted:
                built = RUNTIMES[algorithm].from_options(dict(result.model.training.options))
                assert getattr(built, option.name) == value


class _Recording(Mapping):
    """Settings that remember every key the runtime looks up."""

    def __init__(self, data: dict[str, object]):
        self.data, self.read = data, set()

    def __getitem__(self, key: str) -> object:
        self.read.add(key)
        return self.data[key]

    def __contains__(self, key: object) -> bool:
        self.read.add(key)
        return key in self.data

    def get(self, key, default=None):
        self.read.add(key)
        return self.data.get(key, default)

    def __iter__(self) -> Iterator[str]:
        return iter(self.data)

    def __len__(self) -> int:
        return len(self.data)

    def __bool__(self) -> bool:  # so that `settings or {}` keeps the recording
        return True


def _world(env_id: str):
    return (PANDA_CLASSES, PANDA_CONFIG) if env_id == PANDA_ID else (POGO_CLASSES, TARGET)


@pytest.mark.parametrize("env_id", sorted(ENVIRONMENTS))
def test_every_environment_key_the_runtime_reads_the_check_accepts(env_id):
    settings = _Recording({})
    classes, config = _world(env_id)
    make_vec_env(env_id, classes, config, 1, 0, settings)
    assert settings.read, "the recording saw no lookup"
    assert sorted(k for k in settings.read if not ENVIRONMENTS[env_id].accepts(k)) == []


def test_every_environment_key_the_check_accepts_the_runtime_accepts():
    values = {"max_steps": "20", "step_reward": "-0.5", "goal_reward": "100", "beam_encoding": '"paper"'}
    values |= {"craft_station": "trees", "action_repeat": "2"}
    entry = ENVIRONMENTS[CRAFTING_ID]
    text = " ".join(f"{k} = {values[k]};" for k in entry.settings) + " recipe.trees = 1;"
    result = check_source(BASE.replace("max_steps = 150;", text, 1), "env.agcl")
    assert result.diagnostics == ()
    settings = result.model.environment.settings_dict()
    assert set(settings) == {*entry.settings, "recipe.trees"}
    env = make_vec_env(CRAFTING_ID, POGO_CLASSES, TARGET, 1, 0, settings)
    assert env.max_steps == 20 and env.repeat == 2


def test_a_training_typo_gets_a_did_you_mean_at_its_line():
    result = check_source(_with_training("budgt = 10000;"), "typo.agcl")
    (d,) = result.diagnostics
    assert (d.code, d.span.line, d.span.col, d.message) == (
        "E019",
        14,
        12,
        "unknown training setting 'budgt'",
    )
    assert d.hints[0] == "did you mean 'budget'?"
    (d,) = check_source(_with_training("max_step = 150;"), "typo.agcl").diagnostics
    assert d.code == "E019" and "'max_steps' is an environment setting" in d.hints[0]


def test_the_language_reads_the_registries_without_torch():
    code = (
        "import sys; from agcl_dsl.frontend import check_source; "
        "from tests.agcl_dsl.test_golden_diagnostics import BASE; "
        "assert check_source(BASE, 'x.agcl').ok; assert 'torch' not in sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=Path(__file__).parents[2])
