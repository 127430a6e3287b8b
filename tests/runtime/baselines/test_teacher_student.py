"""Teacher–Student: the Window teacher follows the absolute slope; a run counts every interaction once, stops
at the target's threshold, and is deterministic in the seed."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from agcl_dsl.plan import PlanThreshold
from runtime.baselines import METHODS, MethodResult, method_function
from runtime.baselines.teacher_student import (
    Student,
    TaskLog,
    Teacher,
    TeacherSettings,
    make_envs,
    play_round,
    run,
    task_order,
)
from runtime.dqn import DQNConfig
from runtime.executor import RunSettings
from tests.runtime.compiled import compiled_plan

GREEDY = TeacherSettings(epsilon=0.0)
TINY = DQNConfig(learning_starts=200, batch_size=32, hidden=(16, 16), num_envs=8, target_update=50)
ACTING = dataclasses.replace(TINY, learning_starts=10**9)  # acts and stores, never updates: fast
NEVER = PlanThreshold("success", 2.0, 40)  # unreachable: the run spends its whole budget


def _scripted(
    tasks: list[str], curves: dict[str, list[float]], settings: TeacherSettings = GREEDY
) -> Teacher:
    """A teacher that has seen each task's scores, interleaved round by round."""
    teacher = Teacher(tasks, settings)
    for i in range(max(len(c) for c in curves.values())):
        for task in tasks:
            if i < len(curves[task]):
                teacher.observe(task, curves[task][i])
    return teacher


@pytest.mark.parametrize("order", [["flat", "moving"], ["moving", "flat"]])
def test_a_rising_curve_is_chosen_over_a_flat_one(order: list[str]) -> None:
    teacher = _scripted(order, {"flat": [0.5] * 5, "moving": [0.1, 0.2, 0.3, 0.4, 0.5]})
    assert teacher.slope("moving") > 0 and teacher.slope("flat") == pytest.approx(0.0)
    assert teacher.choose(np.random.default_rng(0)) == "moving"


@pytest.mark.parametrize("order", [["flat", "moving"], ["moving", "flat"]])
def test_a_falling_curve_is_revisited_before_a_flat_one(order: list[str]) -> None:
    teacher = _scripted(order, {"flat": [0.5] * 5, "moving": [0.9, 0.8, 0.6, 0.5, 0.3]})
    assert teacher.slope("moving") < 0
    assert teacher.choose(np.random.default_rng(0)) == "moving"


def test_the_largest_absolute_slope_wins() -> None:
    teacher = _scripted(["rising", "forgotten"], {"rising": [0.1, 0.15, 0.2], "forgotten": [0.9, 0.5, 0.1]})
    assert teacher.choose(np.random.default_rng(0)) == "forgotten"


def test_the_slope_uses_only_the_last_k_scores() -> None:
    settings = TeacherSettings(window=3, epsilon=0.0)
    old = [0.0, 0.3, 0.6, 0.9, 0.9, 0.9]  # rose, then flat for the last 3
    teacher = _scripted(["old", "new"], {"old": old, "new": [0.0] * 3 + [0.1, 0.2, 0.3]}, settings)
    assert teacher.slope("old") == pytest.approx(0.0)
    assert teacher.choose(np.random.default_rng(0)) == "new"


def test_every_task_is_tried_twice_before_slopes_decide() -> None:
    teacher = Teacher(["a", "b", "c"], GREEDY)
    rng = np.random.default_rng(0)
    seen = []
    for _ in range(6):
        task = teacher.choose(rng)
        seen.append(task)
        teacher.observe(task, 0.0)
    assert seen == ["a", "a", "b", "b", "c", "c"]
    assert teacher.choices == {"a": 2, "b": 2, "c": 2}


def _play(settings: TeacherSettings, seed: int, rounds: int = 40) -> list[str]:
    """Scripted students: `a` learns with every round it gets and saturates, `b` is flat, `c` forgets."""
    teacher = Teacher(["a", "b", "c"], settings)
    rng = np.random.default_rng(seed)
    trained = dict.fromkeys("abc", 0)
    seen = []
    for _ in range(rounds):
        task = teacher.choose(rng)
        seen.append(task)
        trained[task] += 1
        score = {"a": min(1.0, 0.1 * trained["a"]), "b": 0.5, "c": max(0.0, 0.8 - 0.05 * teacher.time)}[task]
        teacher.observe(task, score)
    return seen


def test_without_exploration_the_choice_does_not_depend_on_the_rng() -> None:
    greedy = _play(GREEDY, 0)
    assert greedy == _play(GREEDY, 1)
    assert greedy[6:].count("a") > greedy[6:].count("b")  # the learning task gets the rounds
    explore = TeacherSettings(epsilon=0.5)
    assert _play(explore, 0) != _play(explore, 1)


def test_bad_teacher_settings_are_refused() -> None:
    for bad in ({"window": 1}, {"epsilon": 1.5}, {"episodes_per_env": 0}):
        with pytest.raises(ValueError):
            TeacherSettings(**bad)
    with pytest.raises(ValueError):
        Teacher(["a", "a"])


def test_a_round_records_the_first_episodes_of_every_sub_env() -> None:
    plan = compiled_plan("tree_and_rock")
    env = make_envs(plan, ["n1"], TINY.num_envs, 0)["n1"]
    student = Student(env.observation_size, env.num_actions, ACTING, 0)
    log = TaskLog(window=100)
    score = play_round(student, env, log, episodes_per_env=2, budget=10**6)
    assert log.episodes == 2 * TINY.num_envs == len(log.successes)
    assert score == pytest.approx(np.mean(log.successes))
    assert log.interactions == student.interactions and log.interactions % TINY.num_envs == 0
    cut = TaskLog(window=100)
    assert play_round(student, env, cut, 1, budget=student.interactions + TINY.num_envs) is None
    assert cut.episodes == 0 and cut.interactions == TINY.num_envs


def _run(
    seed: int = 0, budget: int = 10_000, threshold: PlanThreshold = NEVER, config: DQNConfig = TINY
) -> MethodResult:
    plan = compiled_plan("tree_and_rock")
    plan = dataclasses.replace(plan, training=dataclasses.replace(plan.training, threshold=threshold))
    return run(plan, Path("unused"), RunSettings(budget=budget, seed=seed, workers=1), config)


def _numbers(result: MethodResult) -> dict:
    return {k: v for k, v in dataclasses.asdict(result).items() if k != "wall_time_s"}


def test_a_short_run_is_well_formed_and_counts_every_interaction() -> None:
    result = _run()
    tasks = result.details["tasks"]
    assert set(tasks) == set(task_order(compiled_plan("tree_and_rock")))
    assert result.method == "teacher-student" and not result.reached and result.censored
    assert result.source_interactions == sum(t["interactions"] for vid, t in tasks.items() if vid != "target")
    assert result.target_interactions == tasks["target"]["interactions"] > 0
    spent = result.source_interactions + result.target_interactions
    assert result.time_to_threshold == spent and 10_000 <= spent < 10_000 + TINY.num_envs
    assert (
        sum(result.details["choices"].values()) == result.details["rounds"] == len(result.details["schedule"])
    )
    assert result.curve[-1] == (spent, result.final_success)
    assert all(a[0] <= b[0] for a, b in zip(result.curve, result.curve[1:], strict=False))


def test_a_run_is_deterministic_in_the_seed() -> None:
    first = _numbers(_run(seed=3, budget=4_000))
    assert first == _numbers(_run(seed=3, budget=4_000))
    assert first != _numbers(_run(seed=4, budget=4_000))


def test_the_run_stops_when_the_target_threshold_first_holds() -> None:
    always = PlanThreshold("success", 0.0, 1)  # holds after any target round
    result = _run(budget=100_000, threshold=always, config=ACTING)
    assert result.reached
    assert result.details["schedule"][-1] == "target" and result.details["choices"]["target"] == 1
    assert result.time_to_threshold == result.source_interactions + result.target_interactions < 100_000


def test_registered_as_a_method() -> None:
    assert "teacher-student" in METHODS
    assert method_function("teacher-student") is run
