"""Passes: the environment id is one the runtime knows (W002; a warning, the runtime may register more), a
known environment accepts each of its settings (E019; the catalogue `agcl_dsl.environments`), and its
rewards, with the training block's `reward_scale`, are within the learner's float32 bound (E027,
`agcl_dsl.rewards`), and the training option `hindsight` is set only for an environment with a movable goal
and without action repeat (E039, what `runtime.hindsight` refuses at run time as E215)."""

from __future__ import annotations

from collections.abc import Iterator

from agcl_dsl import ast
from agcl_dsl.checks.context import Context, did_you_mean, error, warning
from agcl_dsl.checks.settings import values
from agcl_dsl.diagnostics import Diagnostic
from agcl_dsl.environments import ENVIRONMENTS, KNOWN_ENVIRONMENTS
from agcl_dsl.rewards import SCALE_OPTION, reward_excess


def check_environment(ctx: Context) -> Iterator[Diagnostic]:
    for env in ctx.sections(ast.Environment):
        entry = ENVIRONMENTS.get(env.id.value)
        if entry is None:
            yield warning(
                "W002",
                f'unknown environment "{env.id.value}"',
                env.id,
                *did_you_mean(env.id.value, KNOWN_ENVIRONMENTS),
                f"known environments: {', '.join(KNOWN_ENVIRONMENTS)}",
            )
            continue
        for s in env.settings:
            if not entry.accepts(s.key.text):
                yield error(
                    "E019",
                    f"environment \"{entry.id}\" has no setting '{s.key.text}'",
                    s.key,
                    *did_you_mean(s.key.text, entry.settings),
                    f"its settings: {entry.describe_settings()}",
                )


def check_rewards(ctx: Context) -> Iterator[Diagnostic]:
    """E027 at the value of the setting to blame when the first environment block's rewards, summed over an
    episode and times the first training block's `reward_scale`, exceed the bound (values that are not
    numbers or out of their own ranges are other passes' errors and left at their defaults here)."""
    env, training = ctx.first(ast.Environment), ctx.first(ast.Training)
    if env is None:
        return
    options = values("training", training.settings) if training is not None else {}
    excess = reward_excess(env.id.value, values("environment", env.settings), options)
    if excess is None:
        return
    block = training if excess.key == SCALE_OPTION and training is not None else env
    setting = next((s for s in block.settings if s.key.text == excess.key), None)
    yield error("E027", excess.message, setting.value if setting is not None else block, excess.hint)


def check_hindsight(ctx: Context) -> Iterator[Diagnostic]:
    """E039 at `hindsight = true` when the first environment block's environment has no movable goal (a known
    one; an unknown id is W002's) or repeats actions."""
    env, training = ctx.first(ast.Environment), ctx.first(ast.Training)
    if env is None or training is None or values("training", training.settings).get("hindsight") is not True:
        return
    setting = next(s for s in training.settings if s.key.text == "hindsight")
    entry = ENVIRONMENTS.get(env.id.value)
    if entry is not None and not entry.movable_goal:
        movable = ", ".join(e.id for e in ENVIRONMENTS.values() if e.movable_goal)
        yield error(
            "E039",
            f'the training option hindsight moves a goal, and environment "{entry.id}" has none to move',
            setting.value,
            f"environments with a movable goal: {movable}; remove `hindsight = true`",
        )
    elif values("environment", env.settings).get("action_repeat", 1) != 1:
        yield error(
            "E039",
            "the training option hindsight relabels single steps, and this environment repeats actions",
            setting.value,
            "set `action_repeat = 1` in `environment`, or remove `hindsight = true`",
        )
