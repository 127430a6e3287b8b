"""Teacher–Student curriculum learning (Matiisen, Oliver, Cohen & Schulman, "Teacher–Student Curriculum
Learning", IEEE TNNLS 2019) as a benchmark method: a teacher picks, round by round, which task one DQN student
trains on, by the slope of that task's learning curve.

Tasks: the plan's source tasks (every non-target vertex of the curriculum) and the target, each with its
vertex's goal (`runtime.executor.task_specs`) and its own env (`make_product_env`, seeded from
`task_seed(seed, vertex)`). The student is ONE Q-network, ONE replay buffer and ONE ε schedule (over all
interactions) for all tasks; its step is `runtime.train`'s (ε-greedy act, store, one update per
`interactions_per_update` interactions after `learning_starts`, target sync every `target_update` updates).

Teacher: the paper's Window variant. After each round it stores the round's score for the task trained
(mean success of the round's episodes) with the teacher's time step; a task's value is the slope of a linear
regression over its last K (time, score) pairs, and the teacher takes the task with the largest ABSOLUTE slope
(so a task being forgotten is revisited), ties to the earlier task in curriculum order (sources in topological
order, the target last), a uniform task with probability ε (ε-greedy, as the authors' Minecraft code).
A task with fewer than two scores has no slope and is chosen first. K = 10, ε = 0.1 (`TeacherSettings`).

A round on a task: its sub-envs (the plan's `num_envs`) are reset, so every round starts fresh episodes, and
the round lasts until every sub-env has finished its first `episodes_per_env` episodes (1 by default: about
one episode length, ≤ 150 steps × num_envs interactions). Only those episodes are recorded (in sub-env
order, when the round ends), which selects them by start time, never by outcome; sub-envs that finish early
keep acting (the steps are counted and learned from) and the episodes they start there are abandoned at the
next reset. The target's threshold (`plan.training.threshold` over its last `window` recorded episodes) is
checked when a target round ends, and the run stops there or at `settings.budget` (every interaction on every
task counted). Simplifications: the Q-network sees the env observation only (no task id, as in the paper),
the teacher's score is success (not return) for every task, and a round cut by the budget is not recorded.
`out_dir` is unused (nothing is checkpointed).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from agcl_dsl.plan import Plan, PlanThreshold
from runtime.agent import Agent
from runtime.baselines import MethodResult, Progress
from runtime.bookkeeping import rolling_mean, threshold_holds
from runtime.dqn import DQNConfig, configure_torch, epsilon, mlp, refuse_options, sized_to_task
from runtime.envs import episode_horizon
from runtime.executor import RunSettings
from runtime.product import ProductStep, ProductVecEnv
from runtime.schedule import stages, task_seed, task_specs
from runtime.train import make_product_env

NAME = "teacher-student"


@dataclass(frozen=True, slots=True)
class TeacherSettings:
    window: int = 10  # K: scores per task in the slope's linear regression
    epsilon: float = 0.1  # probability of a uniformly random task
    episodes_per_env: int = 1  # recorded episodes per sub-env in one round

    def __post_init__(self) -> None:
        if self.window < 2:
            raise ValueError(f"the teacher's window must hold at least 2 scores, got {self.window}")
        if not 0.0 <= self.epsilon <= 1.0:
            raise ValueError(f"the teacher's epsilon must lie in [0, 1], got {self.epsilon}")
        if self.episodes_per_env < 1:
            raise ValueError(f"a round needs at least one episode per sub-env, got {self.episodes_per_env}")

    def describe(self) -> dict[str, object]:
        return {
            "variant": "window",
            "window": self.window,
            "exploration": "epsilon-greedy",
            "epsilon": self.epsilon,
            "value": "absolute slope",
            "score": "mean success of the round",
            "episodes_per_env": self.episodes_per_env,
        }


class Teacher:
    """The Window teacher over fixed tasks: `choose(rng)` the next task, `observe(task, score)` after it."""

    def __init__(self, tasks: Sequence[str], settings: TeacherSettings = TeacherSettings()):
        if not tasks or len(set(tasks)) != len(tasks):
            raise ValueError(f"the teacher needs distinct tasks, got {list(tasks)}")
        self.tasks = tuple(tasks)
        self.settings = settings
        self.time = 0
        self.scores: dict[str, deque[tuple[int, float]]] = {t: deque(maxlen=settings.window) for t in tasks}
        self.choices = dict.fromkeys(self.tasks, 0)

    def slope(self, task: str) -> float | None:
        """The least-squares slope of the task's last K scores against time; None below two scores."""
        points = self.scores[task]
        if len(points) < 2:
            return None
        t, score = np.array(points, dtype=np.float64).T
        return float(np.polyfit(t, score, 1)[0])

    def choose(self, rng: np.random.Generator) -> str:
        explore = (
            rng.random() < self.settings.epsilon
        )  # drawn every time: the stream does not depend on state
        unexplored = [t for t in self.tasks if len(self.scores[t]) < 2]
        if unexplored:
            task = unexplored[0]
        elif explore:
            task = self.tasks[int(rng.integers(len(self.tasks)))]
        else:
            task = max(self.tasks, key=lambda t: abs(self.slope(t) or 0.0))  # max keeps the first of ties
        self.choices[task] += 1
        return task

    def observe(self, task: str, score: float) -> None:
        self.time += 1
        self.scores[task].append((self.time, float(score)))


class Student:
    """One DQN learner for every task: `step` acts ε-greedily in an env, stores the transitions and learns."""

    def __init__(self, observation_size: int, num_actions: int, config: DQNConfig, seed: int):
        configure_torch(seed)
        self.config = config
        self.rng = np.random.default_rng(seed)
        self.agent = Agent.on(mlp(observation_size, config.hidden, num_actions), config)
        self.learner, self.buffer, self.schedule = self.agent.learner, self.agent.buffer, self.agent.schedule
        self.interactions = 0

    def step(self, env: ProductVecEnv, obs: np.ndarray) -> ProductStep:
        config = self.config
        eps = epsilon(config, self.interactions, False)
        actions = self.agent.act(obs, eps, self.rng)
        step = env.step(actions)
        self.buffer.add(obs, actions, step.reward * config.reward_scale, step.next_obs, step.terminated)
        self.interactions += step.env_steps  # env steps (more than num_envs with action repeat)
        self.schedule.run(self.interactions, self.rng)
        return step


@dataclass(slots=True)
class TaskLog:
    """One task's recorded episodes (the last `window`) and the interactions spent on it."""

    window: int
    successes: deque[float] = field(init=False)
    returns: deque[float] = field(init=False)
    interactions: int = 0
    episodes: int = 0

    def __post_init__(self) -> None:
        self.successes = deque(maxlen=self.window)
        self.returns = deque(maxlen=self.window)

    def record(self, successes: np.ndarray, returns: np.ndarray) -> None:
        self.successes.extend(successes.tolist())
        self.returns.extend(returns.tolist())
        self.episodes += len(successes)

    @property
    def success(self) -> float:
        return rolling_mean(self.successes)


def play_round(
    student: Student, env: ProductVecEnv, log: TaskLog, episodes_per_env: int, budget: int
) -> float | None:
    """One round on one task (see the module docstring): its mean success, None when the budget cut it
    (then nothing is recorded)."""
    n = env.num_envs
    success = np.zeros((n, episodes_per_env))
    returns = np.zeros((n, episodes_per_env))
    finished = np.zeros(n, dtype=np.int64)
    obs = env.reset()
    while (finished < episodes_per_env).any():
        if student.interactions >= budget:
            return None
        step = student.step(env, obs)
        log.interactions += step.env_steps
        for i in np.flatnonzero(step.done & (finished < episodes_per_env)):
            success[i, finished[i]] = step.success[i]
            returns[i, finished[i]] = step.episode_return[i]
            finished[i] += 1
        obs = step.obs
    log.record(success.ravel(), returns.ravel())
    return float(success.mean())


def task_order(plan: Plan) -> tuple[str, ...]:
    """Sources in topological order (sorted within a stage), the target last."""
    return tuple(vid for stage in stages(plan) for vid in stage)


def make_envs(plan: Plan, order: Sequence[str], num_envs: int, seed: int) -> dict[str, ProductVecEnv]:
    specs = task_specs(plan)
    envs = {vid: make_product_env(specs[vid], num_envs, task_seed(seed, vid)) for vid in order}
    shapes = {vid: (env.observation_size, env.num_actions) for vid, env in envs.items()}
    if len(set(shapes.values())) != 1:
        raise ValueError(f"one student needs one observation and action size for all tasks, got {shapes}")
    return envs


def run(
    plan: Plan,
    out_dir: Path,
    settings: RunSettings,
    config: DQNConfig,
    progress: Progress | None = None,
    teacher_settings: TeacherSettings = TeacherSettings(),
) -> MethodResult:
    order = task_order(plan)
    target = order[-1]
    refuse_options(
        config,
        "Teacher-Student's student",
        ("hindsight", "eps_by_node"),
        "switches tasks every episode, with no goal relabelling and one ε for all of them",
    )
    envs = make_envs(plan, order, config.num_envs, settings.seed)
    env = envs[target]
    config = sized_to_task(config, episode_horizon(plan.environment.id, dict(plan.environment.settings)))
    student = Student(env.observation_size, env.num_actions, config, task_seed(settings.seed, NAME))
    teacher = Teacher(order, teacher_settings)
    teacher_rng = np.random.default_rng(task_seed(settings.seed, f"{NAME}:teacher"))
    threshold: PlanThreshold = plan.training.threshold
    logs = {vid: TaskLog(threshold.window) for vid in order}
    curve: list[tuple[int, float]] = [(0, 0.0)]
    schedule: list[str] = []
    reached_at: int | None = None
    while student.interactions < settings.budget and reached_at is None:
        task = teacher.choose(teacher_rng)
        schedule.append(task)
        log = logs[task]
        score = play_round(student, envs[task], log, teacher_settings.episodes_per_env, settings.budget)
        if score is None:
            break
        teacher.observe(task, score)
        if task == target:
            curve.append((student.interactions, log.success))
            if threshold_holds(threshold, log.successes, log.returns):
                reached_at = student.interactions
        if progress is not None:
            progress(task, student.interactions, log.success)
    total = student.interactions
    if curve[-1][0] != total:
        curve.append((total, logs[target].success))
    source_interactions = sum(log.interactions for vid, log in logs.items() if vid != target)
    details = {
        "teacher": teacher_settings.describe(),
        "choices": dict(teacher.choices),
        "schedule": schedule,
        "rounds": len(schedule),
        "updates": student.schedule.updates,
        "tasks": {
            vid: {"interactions": log.interactions, "episodes": log.episodes, "final_success": log.success}
            for vid, log in logs.items()
        },
    }
    return MethodResult.of(
        NAME,
        settings,
        reached_at,
        total,
        source_interactions,
        logs[target].interactions,
        logs[target].success,
        curve,
        details,
    )
