"""Throughput of the crafting runtime, side by side with stable-baselines3 in the same process.

    .venv/bin/python bench/throughput.py [--repeats 3] [--interactions 20000] [--num-envs 16] [--ratio R]

Prints (1) env steps/s of the single gymnasium env and of the vectorised env at several widths, and (2) DQN
training throughput (interactions/s and gradient updates/s) of `runtime.train.train_task` and of SB3's DQN on
the same task (the pogo-stick target: 12×12, 4 trees, 2 rocks, a table, product with the objective's DFA), at
the same update ratio (`--ratio`: interactions per gradient step of batch 128; default the DQN default),
the same network (64, 64), the same learning_starts and buffer size; the two run alternately A B A B and
the ratio is reported pair by pair with its median. torch uses one thread in both. SB3 steps one env (its
DQN's usual form); ours steps `--num-envs` envs at once, which is the point of the vectorised design.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agcl_dsl.plan import Plan, PlanThreshold  # noqa: E402
from runtime.dqn import DQNConfig  # noqa: E402
from runtime.envs import CraftingEnv, CraftingLayout, make_vec_env  # noqa: E402
from runtime.schedule import task_specs  # noqa: E402
from runtime.train import TaskJob, TaskSpec, make_product_env, train_task  # noqa: E402

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "pogo_stick.agcl"
DEFAULTS = DQNConfig()
BATCH, HIDDEN, STARTS, BUFFER = (
    DEFAULTS.batch_size,
    DEFAULTS.hidden,
    DEFAULTS.learning_starts,
    DEFAULTS.buffer_size,
)


def target_spec(plan: Plan) -> TaskSpec:
    return task_specs(plan)["target"]


def env_single(spec: TaskSpec, steps: int) -> float:
    layout = CraftingLayout.from_classes(spec.classes, dict(spec.settings))
    env = CraftingEnv(layout, dict(spec.initial), seed=0)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.integers(0, 5, size=steps)
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(int(a))
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def env_vector(spec: TaskSpec, num_envs: int, steps: int) -> float:
    env = make_vec_env(spec.env_id, spec.classes, dict(spec.initial), num_envs, 0, dict(spec.settings))
    env.reset()
    rng = np.random.default_rng(0)
    n = max(1, steps // num_envs)
    start = time.perf_counter()
    for _ in range(n):
        out = env.step(rng.integers(0, 5, size=num_envs))
        if out.truncated.any():
            env.reset_where(out.truncated)
    return n * num_envs / (time.perf_counter() - start)


class ProductGymEnv(gym.Env):
    """The task's env × DFA product with one sub-env, as a gymnasium env for SB3 (same rewards, scaled)."""

    def __init__(self, spec: TaskSpec, reward_scale: float):
        self.product = make_product_env(spec, 1, 0)
        self.reward_scale = reward_scale
        self.action_space = gym.spaces.Discrete(self.product.num_actions)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (self.product.observation_size,), np.float32)
        self._obs = None

    def reset(self, *, seed=None, options=None):  # noqa: ANN001, ANN201
        super().reset(seed=seed)
        self._obs = self.product.reset()
        return self._obs[0], {}

    def step(self, action):  # noqa: ANN001, ANN201
        out = self.product.step(np.array([action]))
        self._obs = out.obs
        reward = float(out.reward[0]) * self.reward_scale
        return out.next_obs[0], reward, bool(out.terminated[0]), bool(out.truncated[0]), {}


def ours(spec: TaskSpec, interactions: int, num_envs: int, ratio: int) -> tuple[float, float]:
    config = DQNConfig(
        hidden=HIDDEN,
        batch_size=BATCH,
        interactions_per_update=ratio,
        learning_starts=STARTS,
        buffer_size=BUFFER,
        num_envs=num_envs,
    )
    job = TaskJob(spec, config, PlanThreshold("success", 2.0, 40), interactions, 0, None)
    start = time.perf_counter()
    result = train_task(job).result
    wall = time.perf_counter() - start
    return result.interactions / wall, result.updates / wall


def sb3(spec: TaskSpec, interactions: int, ratio: int) -> tuple[float, float]:
    from stable_baselines3 import DQN

    env = ProductGymEnv(spec, DQNConfig().reward_scale)
    model = DQN(
        "MlpPolicy",
        env,
        learning_rate=1e-3,
        buffer_size=BUFFER,
        learning_starts=STARTS,
        batch_size=BATCH,
        train_freq=ratio,
        gradient_steps=1,
        target_update_interval=1000,
        policy_kwargs={"net_arch": list(HIDDEN)},
        seed=0,
        device="cpu",
        verbose=0,
    )
    start = time.perf_counter()
    model.learn(total_timesteps=interactions)
    wall = time.perf_counter() - start
    updates = (interactions - STARTS) // ratio
    return interactions / wall, updates / wall


def load_target_plan() -> Plan:
    from solver.compile import compile_path

    return compile_path(EXAMPLE, seed=0)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--interactions", type=int, default=20_000)
    parser.add_argument("--num-envs", type=int, default=DEFAULTS.num_envs)
    parser.add_argument(
        "--ratio",
        type=int,
        default=DEFAULTS.interactions_per_update,
        help="interactions per gradient step, for both (default: the DQN default)",
    )
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    spec = target_spec(load_target_plan())
    print(f"env: {spec.env_id}, target config {dict(spec.initial)}")
    single = statistics.median(env_single(spec, 20_000) for _ in range(3))
    print(f"single env (gymnasium CraftingEnv): {single:,.0f} steps/s")
    for n in (16, 64, 256, 1024):
        rate = statistics.median(env_vector(spec, n, 200_000) for _ in range(3))
        print(f"vectorised env, {n:>4} envs: {rate:,.0f} steps/s")
    print(
        f"DQN training, {args.interactions:,} interactions, 1 update (batch {BATCH}) per {args.ratio} "
        f"interactions, net {HIDDEN}; ours with {args.num_envs} envs, SB3 with 1:"
    )
    ratios = []
    for r in range(args.repeats):
        a_int, a_upd = ours(spec, args.interactions, args.num_envs, args.ratio)
        b_int, b_upd = sb3(spec, args.interactions, args.ratio)
        ratios.append(a_int / b_int)
        print(
            f"  pair {r + 1}: ours {a_int:,.0f} interactions/s ({a_upd:,.0f} updates/s) | "
            f"SB3 {b_int:,.0f} interactions/s ({b_upd:,.0f} updates/s) | ratio {a_int / b_int:.2f}x"
        )
    print(f"median ratio {statistics.median(ratios):.2f}x (min {min(ratios):.2f}, max {max(ratios):.2f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
