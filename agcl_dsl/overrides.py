"""Training settings given on the command line over a checked model: `agclc compile --set KEY=VALUE`.

Each `KEY=VALUE` is read exactly as `KEY = VALUE;` inside `training { }` would be: the same parser, the same
table of keys and values (`agcl_dsl.checks.settings`, the learner registry of the model's algorithm), the
same diagnostics (E019 with a did-you-mean for an unknown key, E026/E027 for a value of the wrong kind or out
of range, E018 for a key given twice; E027 too for a `reward_scale` that takes the file's rewards over their
bound, `agcl_dsl.rewards`). A setting of the training block's own (`budget`, `threshold`, ...)
replaces the file's; an option of the algorithm is merged over the file's options. `algorithm` cannot be set
here: the options the file was checked against are the algorithm's. Errors name the `--set` item they come
from (code E301's location style: `--set KEY=VALUE: message`).

`with_noise_seed` is the other command-line override a benchmark needs: the seed of the file's noise draw.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

from agcl_dsl import ast
from agcl_dsl.checks.settings import TRAINING_FIELDS, check_block, interpret, spec_for, training_block
from agcl_dsl.clitools import UsageError
from agcl_dsl.model import Model
from agcl_dsl.parser import parse_section
from agcl_dsl.rewards import reward_excess

_PREFIX = "training { "
_WRITTEN = 'values are written as in the file: 0.001, true, "64,64", success 0.8 over 40 episodes'
_DECLARE = "declare it in `oomdp { }`, e.g. `noise gaussian { sigma = range / 6; }`"


def parse_overrides(items: Sequence[str]) -> tuple[ast.Setting, ...]:
    """Each `KEY=VALUE` as a training setting; raises UsageError naming the item."""
    settings = []
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip() or not value.strip():
            hint = "e.g. --set lr=0.0005"
            raise UsageError(f"expected KEY=VALUE, not {item!r}", path="--set", hints=(hint,))
        if key.strip() == "algorithm":
            raise UsageError(
                "the algorithm cannot be set on the command line",
                path=f"--set {item}",
                hints=("write `algorithm = NAME;` in the file's training block",),
            )
        section, diagnostics = parse_section(f"{_PREFIX}{key.strip()} = {value.strip()}; }}", "--set")
        errors = [d for d in diagnostics if d.severity == "error"]
        if section is None or errors or not isinstance(section, ast.Training) or len(section.settings) != 1:
            first = errors[0].message if errors else "not one setting"
            raise UsageError(
                f"cannot read it as `{key.strip()} = {value.strip()};`: {first}",
                path=f"--set {item}",
                hints=(_WRITTEN,),
            )
        settings.append(section.settings[0])
    return tuple(settings)


def with_overrides(model: Model, items: Sequence[str]) -> Model:
    """`model` with the `--set` items applied to its training block; raises UsageError."""
    if not items:
        return model
    block = training_block(model.training.algorithm)
    first: dict[str, str] = {}  # key → the item that set it
    fields: dict[str, object] = {}
    options = dict(model.training.options)
    for setting, item in zip(parse_overrides(items), items, strict=True):
        key = setting.key.text
        if key in first:
            hint = f"the first is --set {first[key]}"
            raise UsageError(f"'{key}' is set twice", code="E018", path=f"--set {item}", hints=(hint,))
        first[key] = item
        for d in check_block("training", (setting,), None, block):
            raise UsageError(d.message, code=d.code, path=f"--set {item}", hints=d.hints)
        spec = spec_for(block, key)
        assert spec is not None  # check_block refused unknown keys
        value = interpret(key, spec, setting.value)
        (fields if key in TRAINING_FIELDS else options)[key] = value
    training = dataclasses.replace(model.training, **fields, options=tuple(sorted(options.items())))  # type: ignore[arg-type]
    changed = dataclasses.replace(model, training=training)
    _check_rewards(changed, first)
    return changed


def _check_rewards(model: Model, first: dict[str, str]) -> None:
    """The rewards' bound (`agcl_dsl.rewards`) under the new options: a `--set reward_scale=...` can break it
    for a file that keeps it (UsageError E027 naming the item)."""
    env = model.environment
    excess = reward_excess(env.id, env.settings_dict(), dict(model.training.options))
    if excess is not None:
        item = first.get(excess.key)
        where = "--set" if item is None else f"--set {item}"
        raise UsageError(excess.message, code="E027", path=where, hints=(excess.hint,))


def with_noise_seed(model: Model, seed: int) -> Model:
    """`model` with its noise drawn from `seed`; raises UsageError when the file declares no noise."""
    if model.noise is None:
        raise UsageError("the file declares no noise", path="--noise-seed", hints=(_DECLARE,))
    return dataclasses.replace(model, noise=dataclasses.replace(model.noise, seed=seed))
