"""Training one curriculum task: DQN on the vectorised env × DFA product until its threshold or its budget.

`train_task(job)` is a pure function of the job (task, initial network, budget, seed): the same job gives the
same weights and the same numbers, whichever process or machine runs it. That is what makes the executor's
parallel stages and `--resume` reproducible. The loop: act ε-greedily in all sub-envs at once (with
`eps_by_node`, each sub-env's ε by its DFA node: `runtime.dqn.Exploration`), store the transitions (n-step
ones with `n_step` > 1, `runtime.nstep`; with `hindsight` also the relabelled copies of failed episodes,
`runtime.hindsight`), take one gradient step per
`interactions_per_update` interactions (after `learning_starts`), sync the target network every
`target_update` steps, and stop as soon as the rolling success rate (or mean
return) over the last `window` episodes reaches the threshold, or (with `job.stop_on_plateau`, which the
executor sets for source tasks) when the learning curve has plateaued below it (`runtime.stopping`). The
update ratio and the books (episodes, threshold, curve) are `runtime.bookkeeping`'s, shared with the
baselines.
The loop itself is `training(job)`, a generator that stops wherever gradient steps are due and leaves them
to its driver: `train_task` takes them one by one, `runtime.lockstep` batches them across several jobs.

A job whose initial network is wider than the base width (`config.hidden`: a Σβ·Q of several sources) and
that carries `init_states` starts by distilling that network into a base-width one on those states
(`transfer.distill`; no env interaction, its wall time reported as `distill_wall_time_s`), so it trains a
base-width network. A job with `keep_states` returns a uniform sample of that many of its replay states
(float32) for its successors' distillation.
"""

from __future__ import annotations

import time
from collections.abc import Generator
from dataclasses import dataclass
from typing import Annotated, Any, Literal

import numpy as np
from torch import nn

from agcl_dsl import environments
from agcl_dsl.ltlf.dfa import DFA
from agcl_dsl.plan import PlanClass, PlanProposition, PlanThreshold
from agcl_dsl.typedjson import Doc
from runtime.agent import Agent
from runtime.bookkeeping import CurvePoint, LearningLog, ProgressFn, UpdateSchedule
from runtime.dqn import (
    Batch,
    DQNConfig,
    Exploration,
    ReplayBuffer,
    configure_torch,
    mlp,
    network_from_state,
    network_state,
    sized_to_task,
)
from runtime.envs import episode_horizon, make_vec_env
from runtime.hindsight import Hindsight
from runtime.product import ProductVecEnv
from runtime.shaping import DistanceShaping, ShapedProductVecEnv
from runtime.stopping import PlateauRule, StopReason, plateaued, stop_reason
from runtime.transfer import distill, needs_distillation

# a task's initial network: fresh, its sources' Σβ·Q as is, or Σβ·Q distilled to the base width first
InitKind = Literal["scratch", "transfer", "distilled"]


@dataclass(frozen=True, slots=True)
class TaskSpec:
    """Everything needed to build one task's product env, read from the plan."""

    vertex_id: str
    env_id: str
    classes: tuple[PlanClass, ...]
    initial: tuple[tuple[str, float], ...]
    settings: tuple[tuple[str, Any], ...]
    dfa: DFA
    accepting: tuple[int, ...]
    propositions: tuple[PlanProposition, ...]
    observe_dfa_state: bool
    is_target: bool
    shaping: DistanceShaping | None = None  # GSRS: potential-based shaping of the reward the learner sees


@dataclass(frozen=True, slots=True)
class SourceUse:
    """One in-edge of a task: its source, the plan's β, the weight it entered Σβ·Q with (0 when dropped)."""

    vertex_id: str
    beta: Annotated[float, Doc("the plan's β")]
    weight: Annotated[float, Doc("the β used: 0 when dropped, the kept ones rescaled to the plan's total")]
    dropped: Annotated[bool, Doc("the source missed its threshold and was left out")]


@dataclass(frozen=True, slots=True)
class TaskJob:
    spec: TaskSpec
    config: DQNConfig
    threshold: PlanThreshold
    budget: int  # interactions (env steps summed over sub-envs); rounded up to a multiple of num_envs
    seed: int
    init: dict[str, Any] | None  # network_state of the initial Q-network, None to start from scratch
    init_states: np.ndarray | None = None  # states to distil a too-wide `init` on; None: train it as is
    sources: tuple[SourceUse, ...] = ()  # how `init` was made (recorded in the result)
    stop_on_plateau: bool = False  # also stop when the curve plateaus below the threshold (runtime.stopping)
    keep_states: int = 0  # replay states to return in the outcome (for successors' distillation)


@dataclass(frozen=True, slots=True)
class TaskResult:
    vertex_id: str
    is_target: bool
    interactions: int
    episodes: int
    updates: int
    wall_time_s: float
    final_success: float
    final_return: float
    reached_threshold: bool
    threshold_interactions: int | None  # interactions of this task when the threshold first held
    budget: int
    seed: int
    transferred: bool
    distilled: bool  # the trained network was distilled before being handed on (distill_width_factor)
    curve: tuple[CurvePoint, ...]
    stop_reason: StopReason = "budget"
    init: InitKind = "scratch"
    sources: tuple[SourceUse, ...] = ()
    distill_wall_time_s: float = 0.0  # of the distillation before training (included in wall_time_s)
    relabelled_episodes: int = 0  # failed episodes also stored relabelled (the option hindsight)

    def numbers(self) -> dict[str, Any]:
        """The reproducible part of the result (everything except wall times)."""
        return {k: getattr(self, k) for k in self.__slots__ if not k.endswith("wall_time_s")}


@dataclass(frozen=True, slots=True)
class TaskOutcome:
    result: TaskResult
    network: dict[str, Any]  # network_state of the trained (and, if too wide, distilled) Q-network
    states: np.ndarray | None = None  # a sample of its replay states (float32 rows), when the job asked


def make_product_env(spec: TaskSpec, num_envs: int, seed: int) -> ProductVecEnv | ShapedProductVecEnv:
    """The task's env × DFA product; the goal reward is the env setting `goal_reward` (catalogue default).
    With `spec.shaping`, its reward carries the shaping term (runtime/shaping.py); nothing else changes."""
    settings = dict(spec.settings)
    env = make_vec_env(spec.env_id, spec.classes, dict(spec.initial), num_envs, seed, settings)
    goal_reward = float(settings.get("goal_reward", environments.ENVIRONMENTS[spec.env_id].goal_reward))
    product = ProductVecEnv(
        env, spec.dfa, frozenset(spec.accepting), spec.propositions, goal_reward, spec.observe_dfa_state
    )
    return product if spec.shaping is None else spec.shaping.wrap(product)


@dataclass(frozen=True, slots=True)
class UpdatesDue:
    """Where a training loop waits: the batches of the gradient steps now due for `schedule.learner`."""

    schedule: UpdateSchedule
    batches: tuple[Batch, ...]


TrainingLoop = Generator[UpdatesDue, None, TaskOutcome]


def train_task(job: TaskJob, progress: ProgressFn | None = None) -> TaskOutcome:
    """Trains one task (see the module docstring); deterministic in the job."""
    loop = training(job, progress)
    while True:
        try:
            due = next(loop)
        except StopIteration as stop:
            return stop.value
        due.schedule.take(due.batches)


def training(job: TaskJob, progress: ProgressFn | None = None) -> TrainingLoop:
    """`train_task`'s loop, which yields wherever gradient steps are due (`UpdatesDue`) and returns the
    outcome. Whoever drives it runs, before advancing it, each batch's update on `schedule.learner`, in
    order, each followed by `schedule.taken()`: `train_task` with `UpdateSchedule.take`, `runtime.lockstep`
    with one batched update for several loops. Everything else, the global torch seed and the network's
    initialisation included, happens inside the loop, between its yields."""
    start = time.perf_counter()
    spec = job.spec
    horizon = episode_horizon(spec.env_id, dict(spec.settings))
    config = sized_to_task(job.config, horizon)  # ε's decay from eps_decay_horizons, when set
    configure_torch(job.seed)
    rng = np.random.default_rng(job.seed)
    env = make_product_env(spec, config.num_envs, job.seed)
    transferred = job.init is not None
    online, init, distill_time = _initial_network(job, env.observation_size, env.num_actions)
    plateau_rule = (
        PlateauRule(
            config.plateau_window,
            config.plateau_min_delta,
            config.plateau_min_interactions,
            config.plateau_min_success,
        )
        if job.stop_on_plateau
        else None
    )
    plateau = False
    agent = Agent.on(online, config)
    buffer, schedule = agent.buffer, agent.schedule
    hindsight = Hindsight(env, config.gamma, config.n_step, config.reward_scale) if config.hindsight else None
    log = LearningLog(job.threshold, config.log_every, job.budget, spec.vertex_id, progress)
    explore = Exploration(config, env.table.shape[0], transferred)
    interactions = 0
    obs = env.reset()
    while interactions < job.budget and not log.reached and not plateau:
        nodes = env.dfa_nodes
        eps = explore.epsilon(interactions, nodes)
        actions = agent.act(obs, eps, rng)
        step = env.step(actions)
        explore.count(nodes, step.env_steps)
        reward = step.reward * config.reward_scale
        agent.store(obs, actions, reward, step.next_obs, step.terminated, step.done)
        if hindsight is not None:
            hindsight.record(obs, actions, step, buffer)
        interactions += step.env_steps  # env steps: num_envs, or more with action repeat
        log.record(step, interactions)  # finished episodes: rolling success, the threshold
        obs = step.obs
        batches = schedule.due(interactions, rng)  # the gradient steps due (and their target syncs)
        if batches:
            yield UpdatesDue(schedule, tuple(batches))
        if log.point(interactions, float(np.mean(eps))) and plateau_rule is not None and not log.reached:
            plateau = plateaued([p.success for p in log.curve], interactions, plateau_rule)
    distilled = False
    wide = needs_distillation(online, config.hidden, config.distill_width_factor)
    if wide and not spec.is_target and buffer.size > 0:
        online = distill(
            online,
            buffer.states(),
            config.hidden,
            job.seed,
            config.distill_steps,
            config.distill_batch,
            config.lr,
        )
        distilled = True
    result = TaskResult(
        vertex_id=spec.vertex_id,
        is_target=spec.is_target,
        interactions=interactions,
        episodes=log.episodes,
        updates=schedule.updates,
        wall_time_s=time.perf_counter() - start,
        final_success=log.success,
        final_return=log.mean_return,
        reached_threshold=log.reached,
        threshold_interactions=log.reached_at,
        budget=job.budget,
        seed=job.seed,
        transferred=transferred,
        distilled=distilled,
        curve=tuple(log.curve),
        stop_reason=stop_reason(log.reached, plateau),
        init=init,
        sources=job.sources,
        distill_wall_time_s=distill_time,
        relabelled_episodes=0 if hindsight is None else hindsight.episodes,
    )
    states = state_sample(buffer, job.keep_states, job.seed) if job.keep_states > 0 else None
    return TaskOutcome(result, network_state(online), states)


def _initial_network(job: TaskJob, inputs: int, outputs: int) -> tuple[nn.Sequential, InitKind, float]:
    """The network the task trains, how it was made, and the seconds its distillation took."""
    config = job.config
    if job.init is None:
        return mlp(inputs, config.hidden, outputs), "scratch", 0.0
    net = network_from_state(job.init)
    if job.init_states is None or not needs_distillation(net, config.hidden, 1.0):
        return net, "transfer", 0.0
    start = time.perf_counter()
    student = distill(
        net, job.init_states, config.hidden, job.seed, config.distill_steps, config.distill_batch, config.lr
    )
    return student, "distilled", time.perf_counter() - start


def state_sample(buffer: ReplayBuffer, rows: int, seed: int) -> np.ndarray | None:
    """Up to `rows` of the buffer's stored states, drawn uniformly without replacement (seeded), in order."""
    if buffer.size == 0:
        return None
    rng = np.random.default_rng([seed, 1])
    idx = np.sort(rng.choice(buffer.size, size=min(rows, buffer.size), replace=False))
    return np.ascontiguousarray(buffer.states()[idx], dtype=np.float32)
