"""Asymmetric self-play (Sukhbaatar, Lin, Kostrikov, Synnaeve, Szlam & Fergus, "Intrinsic Motivation and
Automatic Curricula via Asymmetric Self-Play", ICLR 2018), repeat mode, as a benchmark baseline.

A self-play game (the paper's Algorithm 1, repeat mode, t_max = `SELF_PLAY_STEPS` = 150): Alice starts from a
fresh initial state of the target task s_0 and acts until she takes her extra STOP action or her t_max-th turn
comes (that turn's action is not executed); her state then is the goal s*. Bob starts from the same s_0 (the
same layout and pose: the env's `snapshot` / `restore_where`) and acts until he reaches s* or Alice's and his
turns together reach t_max. t_A counts Alice's turns, STOP included (so she took t_A − 1 env steps), t_B Bob's
steps; r_B = −1 per step, r_A = max(0, t_B − t_A) (`alice_reward`), both scaled by
`SELF_PLAY_REWARD_SCALE` = 0.01. The other episodes are the target task itself, played by Bob's policy in the
env × DFA product (`runtime.train.make_product_env`: goal reward, success and termination as for every
method); self-play is `SELF_PLAY_SHARE` = 10% of all episodes (a game counts as one episode).

Choices made here (the paper's own setting differs):
- Learners: the project's DQN for both (the paper used REINFORCE), with the plan's hyperparameters (`config`)
  and `runtime.dqn`'s pieces. Bob's Q-network reads observation ⊕ goal ⊕ flag: in self-play the goal is the
  encoding of s* and the flag 1; on the target task both are zero (the paper's s* = 0), so what Bob learns in
  self-play shapes the very policy that is measured on the target. Alice's reads observation ⊕ the encoding
  of s_0 (the paper's π_A(s_t, s_0); in repeat mode from the target's fixed initial inventory that part is the
  same in every game) and has one action more: STOP. "Observation" is the product's (the env's observation,
  plus the one-hot DFA node when the plan observes it; in self-play the DFA node is tracked on the env's
  events exactly as the product does).
- Alice's reward arrives on her last transition (her STOP, or her last env step when t_max stopped her), which
  is terminal; her earlier transitions have reward 0. Bob's transition that reaches s* is terminal; one cut by
  t_max is not (it bootstraps, as a time limit does on the target).
- "Bob reached s*": an env's exact state (pose and every object) is too strict ever to match, so the env
  declares what a goal is (`runtime.envs.snapshot`): its goal encoding of a state (`goal_of`) and the test
  that a state reaches a goal (`goal_reached`). A state matches s* when the env's test holds and the DFA node
  is s*'s (which sub-goals were made true); Bob's goal input is the env's encoding ⊕ the one-hot DFA node.
  The crafting worlds (gridworld, Turtlebot) encode the inventory counts (raw, as the observation holds
  them) and match them exactly (what was collected and crafted); the Panda encodes which cube is held and
  every cube's centre, and matches the held cube and each centre to within its place tolerance. A game in
  which Alice changed neither ends with t_B = 0.
- Updates: each learner takes one gradient step per `interactions_per_update` interactions of the run (every
  interaction counted, whoever made it) once the run has made `learning_starts` and the learner's buffer
  holds a batch: the same update ratio as every other method, applied to both learners. Alice's own
  transitions are a small share of the run, so on her own clock she would hardly learn within a budget.
  ε follows the run's interactions for both (`runtime.dqn.epsilon`).
- Vectorisation: the target task runs on the plan's `num_envs` sub-envs continuously (finished episodes are
  reset, as in `runtime.train`); a self-play round is one game in each of `num_envs` sub-envs of a second env
  of the same task, stepped together. A round is played whenever it keeps the self-play share of the episodes
  at or under 10% (between rounds the share stays within one round of 10%), and only when the budget left
  covers its longest possible length (num_envs · (t_max − 1) interactions), so no game is cut. While the
  round is on, the target env waits (its episodes in progress go on afterwards). Sub-envs whose game is over,
  or whose Alice has just stopped, are stepped with a placeholder action that nothing observes or learns
  from (the env is restored or reset before its next use); those steps are not interactions.
- Interactions: every one of Alice's and Bob's self-play steps counts in the budget and in the time to the
  threshold; `source_interactions` are those, `target_interactions` the target episodes' steps. The time to
  the threshold is the run's total when the target's rolling success (or mean return) over the last
  `threshold.window` target episodes first reaches the plan's threshold; the run stops there.

Seeds: the target env is seeded as scratch's target (`task_seed(seed, vertex id)`), the self-play env and the
learners (torch initialisation, ε draws, replay sampling) from seeds derived the same way, so a run is a pure
function of (plan, settings, config). Bob's and Alice's networks are written to OUT_DIR/self_play.pt.

The method needs an env whose sub-envs can be put back in a saved state and that declares its goal rule
(`snapshot` / `restore_where` / `goal_of` / `goal_reached`: the crafting gridworld, both Turtlebots and the
Panda have them); any other env is a `ValueError` with a message, which the caller reports.
"""

from __future__ import annotations

from collections.abc import Callable
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from agcl_dsl.plan import Plan, PlanThreshold
from runtime.agent import Agent
from runtime.baselines import MethodResult, Progress
from runtime.baselines.target import target_spec
from runtime.bookkeeping import LearningLog
from runtime.checkpoints import atomic_torch_save
from runtime.dqn import (
    DQNConfig,
    ReplayBuffer,
    configure_torch,
    epsilon,
    mlp,
    network_state,
    refuse_options,
    sized_to_task,
)
from runtime.envs import action_repeat, episode_horizon
from runtime.envs.snapshot import is_restorable
from runtime.executor import RunSettings
from runtime.product import ProductVecEnv
from runtime.schedule import task_seed
from runtime.train import TaskSpec, make_product_env

METHOD = "self-play"
SELF_PLAY_SHARE = Fraction(1, 10)  # of all episodes (a game counts as one)
SELF_PLAY_STEPS = 150  # t_max: Alice's turns and Bob's steps together in one game
SELF_PLAY_REWARD_SCALE = 0.01  # the paper's scale of r_A and r_B
NETWORKS_FILE = "self_play.pt"
ALICE, BOB, OVER = 0, 1, 2  # the phase of a game
GoalTest = Callable[[np.ndarray, np.ndarray], np.ndarray] | None  # an env's goal_reached


def alice_reward(alice_turns: int, bob_steps: int) -> float:
    """r_A = max(0, t_B − t_A), unscaled."""
    return float(max(0, bob_steps - alice_turns))


def self_play_due(self_play_episodes: int, target_episodes: int, round_size: int) -> bool:
    """Whether a round of `round_size` games keeps self-play at or under its share of all episodes."""
    total = self_play_episodes + round_size + target_episodes
    return self_play_episodes + round_size <= SELF_PLAY_SHARE * total


def goal_encoding(features: np.ndarray, nodes: np.ndarray, num_nodes: int) -> np.ndarray:
    """What a goal state is to Bob: the env's goal encoding ⊕ one-hot DFA node, one row per game."""
    return np.concatenate([features.astype(np.float32), _one_hot(nodes, num_nodes)], axis=1)


def _one_hot(nodes: np.ndarray, num_nodes: int) -> np.ndarray:
    out = np.zeros((len(nodes), num_nodes), dtype=np.float32)
    out[np.arange(len(nodes)), nodes] = 1.0
    return out


def _agent(inputs: int, num_actions: int, config: DQNConfig) -> Agent:
    """One DQN learner on the run's update clock: the steps that fall due while its buffer holds less than a
    batch are skipped."""
    return Agent.on(mlp(inputs, config.hidden, num_actions), config, min_buffer=config.batch_size)


class SelfPlayRun:
    """The run's state: the two envs, Alice and Bob, the counters and the target's learning curve."""

    def __init__(
        self,
        spec: TaskSpec,
        threshold: PlanThreshold,
        settings: RunSettings,
        config: DQNConfig,
        progress: Progress | None = None,
    ):
        if action_repeat(dict(spec.settings)) != 1:
            raise ValueError(
                "asymmetric self-play counts its games in env steps (Alice's and Bob's turns), so it does "
                "not run with the environment setting action_repeat; leave it at 1"
            )
        refuse_options(
            config,
            "asymmetric self-play",
            ("hindsight", "eps_by_node"),
            "has no DFA path to relabel or to explore by (its games are Alice's and Bob's turns)",
        )
        horizon = episode_horizon(spec.env_id, dict(spec.settings))
        config = sized_to_task(config, horizon)  # ε's decay from eps_decay_horizons, when set
        self.spec, self.settings, self.config = spec, settings, config
        self.target: ProductVecEnv = make_product_env(
            spec, config.num_envs, task_seed(settings.seed, spec.vertex_id)
        )
        if not is_restorable(self.target.env):
            raise ValueError(
                f"asymmetric self-play starts Bob where Alice started, so it needs an environment that can "
                f"put a sub-env back in a saved state and says when a state reaches another (snapshot / "
                f"restore_where / goal_of / goal_reached); {spec.env_id} cannot"
            )
        self.play = make_product_env(
            spec, config.num_envs, task_seed(settings.seed, f"{spec.vertex_id}/self-play")
        )
        self.n = config.num_envs
        self.num_nodes = spec.dfa.num_states
        self.goal_size = self.play.env.goal_of(self.play.env.snapshot()).shape[1] + self.num_nodes
        seed = task_seed(settings.seed, f"{spec.vertex_id}/learners")
        configure_torch(seed)
        self.rng = np.random.default_rng(seed)
        obs_size = self.target.observation_size
        self.bob = _agent(obs_size + self.goal_size + 1, self.target.num_actions, config)
        self.alice = _agent(obs_size + self.goal_size, self.target.num_actions + 1, config)
        self.stop = self.target.num_actions  # Alice's extra action
        self.no_goal = np.zeros((self.n, self.goal_size + 1), dtype=np.float32)
        self.log = LearningLog(threshold, config.log_every, settings.budget, spec.vertex_id, progress)
        self.interactions = self.target_interactions = self.alice_interactions = self.bob_interactions = 0
        self.self_play_episodes = self.rounds = 0
        self.alice_turns = self.bob_steps = self.bob_reached = 0  # summed over finished games

    @property
    def target_episodes(self) -> int:
        return self.log.episodes

    # --- the loop ----------------------------------------------------------------------------------------

    def train(self) -> None:
        budget, longest_round = self.settings.budget, self.n * (SELF_PLAY_STEPS - 1)
        obs = self.target.reset()
        while self.interactions < budget and not self.log.reached:
            if budget - self.interactions >= longest_round and self_play_due(
                self.self_play_episodes, self.target_episodes, self.n
            ):
                self.self_play_round()
            else:
                obs = self.target_step(obs)

    def target_step(self, obs: np.ndarray) -> np.ndarray:
        """One step of the target task in every sub-env, by Bob's policy with a zero goal and flag."""
        eps = epsilon(self.config, self.interactions, False)
        x = np.concatenate([obs, self.no_goal], axis=1)
        actions = self.bob.act(x, eps, self.rng)
        step = self.target.step(actions)
        next_x = np.concatenate([step.next_obs, self.no_goal], axis=1)
        self.bob.buffer.add(x, actions, step.reward * self.config.reward_scale, next_x, step.terminated)
        self.interactions += self.n
        self.target_interactions += self.n
        self.log.record(step, self.interactions)
        self._after_step(eps)
        return step.obs

    def self_play_round(self) -> None:
        """One game in each sub-env of the self-play env (see the module docstring), until all are over."""
        env, table, scale = self.play.env, self.play.table, SELF_PLAY_REWARD_SCALE
        obs = env.reset()
        start = env.snapshot()
        state = start_state = env.goal_of(start)
        initial = self.spec.dfa.initial
        nodes = np.full(self.n, initial, dtype=np.int64)
        start_goal = goal_encoding(start_state, nodes, self.num_nodes)
        games = _Games(self.n, start_state, self.goal_size, self.alice.buffer.obs_size, env.goal_reached)
        ones = np.ones((self.n, 1), dtype=np.float32)
        while (games.phase != OVER).any():
            eps = epsilon(self.config, self.interactions, False)
            seen = self._observe(obs, nodes)
            alice_x = np.concatenate([seen, start_goal], axis=1)
            bob_x = np.concatenate([seen, games.goal, ones], axis=1)
            a_alice = self.alice.act(alice_x, eps, self.rng)
            a_bob = self.bob.act(bob_x, eps, self.rng)
            alice_turn = games.phase == ALICE
            games.t_alice += alice_turn
            chose_stop = alice_turn & (a_alice == self.stop)
            stops = alice_turn & (chose_stop | (games.t_alice >= SELF_PLAY_STEPS))
            alice_moves, bob_moves = alice_turn & ~stops, games.phase == BOB
            games.last.flush(chose_stop, self.alice.buffer)  # her STOP, not the step before it, is her last
            games.last.hold(chose_stop, alice_x, a_alice, alice_x)
            games.set_goals(stops, state, nodes, self.num_nodes)
            moves = alice_moves | bob_moves
            if moves.any():
                out = env.step(np.where(alice_moves, a_alice, a_bob))  # a_bob: a placeholder elsewhere
                self.interactions += int(moves.sum())
                self.alice_interactions += int(alice_moves.sum())
                self.bob_interactions += int(bob_moves.sum())
                nodes = np.where(moves, table[nodes, out.event.astype(np.int64) + 1], nodes)
                obs, state = out.obs, env.goal_of(env.snapshot())
                seen = self._observe(obs, nodes)
                games.last.flush(alice_moves, self.alice.buffer)
                games.last.hold(alice_moves, alice_x, a_alice, np.concatenate([seen, start_goal], axis=1))
                games.t_bob += bob_moves
                reached = bob_moves & games.reached(state, nodes)
                self.bob.buffer.add(
                    bob_x[bob_moves],
                    a_bob[bob_moves],
                    np.full(int(bob_moves.sum()), -scale, dtype=np.float32),
                    np.concatenate([seen, games.goal, ones], axis=1)[bob_moves],
                    reached[bob_moves],
                )
                self._end_games(games, bob_moves & (reached | games.out_of_time()), reached)
            if stops.any():  # Bob starts where Alice started
                obs = env.restore_where(stops, start)
                state = env.goal_of(env.snapshot())
                nodes[stops] = initial
                games.phase[stops] = BOB
                reached = stops & games.reached(state, nodes)
                self._end_games(games, stops & (reached | games.out_of_time()), reached)
            self._after_step(eps)
        self.rounds += 1

    def _end_games(self, games: _Games, over: np.ndarray, reached: np.ndarray) -> None:
        """Alice's last transition gets r_A and ends her episode; the games are over."""
        idx = np.flatnonzero(over)
        if not len(idx):
            return
        rewards = np.zeros(self.n, dtype=np.float32)
        for i in idx.tolist():
            rewards[i] = SELF_PLAY_REWARD_SCALE * alice_reward(int(games.t_alice[i]), int(games.t_bob[i]))
        games.last.flush(over, self.alice.buffer, rewards, terminal=True)
        games.phase[idx] = OVER
        self.self_play_episodes += len(idx)
        self.alice_turns += int(games.t_alice[idx].sum())
        self.bob_steps += int(games.t_bob[idx].sum())
        self.bob_reached += int(reached[idx].sum())

    def _observe(self, env_obs: np.ndarray, nodes: np.ndarray) -> np.ndarray:
        """What the product would show for these env observations and DFA nodes."""
        if not self.target.observe_dfa_state:
            return env_obs
        return np.concatenate([env_obs, _one_hot(nodes, self.num_nodes)], axis=1)

    def _after_step(self, eps: float) -> None:
        self.bob.schedule.run(self.interactions, self.rng)
        self.alice.schedule.run(self.interactions, self.rng)
        self.log.point(self.interactions, eps)

    # --- the report --------------------------------------------------------------------------------------

    def result(self) -> MethodResult:
        games = max(1, self.self_play_episodes)
        details: dict[str, Any] = {
            "interactions": self.interactions,
            "alice_interactions": self.alice_interactions,
            "bob_self_play_interactions": self.bob_interactions,
            "target_episodes": self.target_episodes,
            "self_play_episodes": self.self_play_episodes,
            "self_play_rounds": self.rounds,
            "self_play_share": self.self_play_episodes
            / max(1, self.self_play_episodes + self.target_episodes),
            "mean_alice_turns": self.alice_turns / games,
            "mean_bob_steps": self.bob_steps / games,
            "bob_reached_share": self.bob_reached / games,
            "alice_updates": self.alice.schedule.updates,
            "bob_updates": self.bob.schedule.updates,
            "match": f"{self.play.env.goal_rule} and DFA node",
        }
        return MethodResult.of(
            METHOD,
            self.settings,
            self.log.reached_at,
            self.interactions,
            self.alice_interactions + self.bob_interactions,
            self.target_interactions,
            self.log.success,
            ((p.interactions, p.success) for p in self.log.curve),
            details,
        )

    def networks(self) -> dict[str, Any]:
        return {"bob": network_state(self.bob.net), "alice": network_state(self.alice.net)}


class _Games:
    """A round's games, one per sub-env: phase, turn counts, Bob's goal, Alice's held-back transition.

    States are the env's goal encodings (`goal_of`); `same` is the env's `goal_reached`."""

    def __init__(self, n: int, state: np.ndarray, goal_size: int, alice_obs_size: int, same: GoalTest = None):
        self.phase = np.full(n, ALICE, dtype=np.int8)
        self.t_alice = np.zeros(n, dtype=np.int64)  # Alice's turns, STOP included
        self.t_bob = np.zeros(n, dtype=np.int64)  # Bob's steps
        self.goal_state = state.copy()
        self.goal_nodes = np.zeros(n, dtype=np.int64)
        self.goal = np.zeros((n, goal_size), dtype=np.float32)  # goal_encoding of Alice's final state
        self.last = _PendingTransitions(n, alice_obs_size)
        self.same = same

    def set_goals(self, mask: np.ndarray, state: np.ndarray, nodes: np.ndarray, num_nodes: int) -> None:
        self.goal_state[mask], self.goal_nodes[mask] = state[mask], nodes[mask]
        self.goal[mask] = goal_encoding(state[mask], nodes[mask], num_nodes)

    def reached(self, state: np.ndarray, nodes: np.ndarray) -> np.ndarray:
        return _matches(state, nodes, self.goal_state, self.goal_nodes, self.same)

    def out_of_time(self) -> np.ndarray:
        return self.t_alice + self.t_bob >= SELF_PLAY_STEPS


class _PendingTransitions:
    """Alice's latest transition in each game, held back until it is known whether it is her last."""

    def __init__(self, n: int, obs_size: int):
        self.obs = np.zeros((n, obs_size), dtype=np.float32)
        self.next_obs = np.zeros((n, obs_size), dtype=np.float32)
        self.action = np.zeros(n, dtype=np.int64)
        self.held = np.zeros(n, dtype=bool)

    def hold(self, mask: np.ndarray, obs: np.ndarray, action: np.ndarray, next_obs: np.ndarray) -> None:
        self.obs[mask], self.action[mask], self.next_obs[mask] = obs[mask], action[mask], next_obs[mask]
        self.held |= mask

    def flush(
        self,
        mask: np.ndarray,
        buffer: ReplayBuffer,
        rewards: np.ndarray | None = None,
        terminal: bool = False,
    ) -> None:
        """Stores the held transitions of the masked games (reward 0 unless given) and lets them go."""
        m = mask & self.held
        if not m.any():
            return
        reward = np.zeros(int(m.sum()), dtype=np.float32) if rewards is None else rewards[m]
        buffer.add(self.obs[m], self.action[m], reward, self.next_obs[m], np.full(int(m.sum()), terminal))
        self.held &= ~m


def _matches(
    state: np.ndarray,
    nodes: np.ndarray,
    goal_state: np.ndarray,
    goal_nodes: np.ndarray,
    same: GoalTest = None,
) -> np.ndarray:
    """Bob has reached Alice's final state: the env's test on the goal encodings (`same`, exact equality
    when none) and the same DFA node."""
    match = same(state, goal_state) if same is not None else (state == goal_state).all(axis=1)
    return match & (nodes == goal_nodes)


def run(
    plan: Plan, out_dir: Path, settings: RunSettings, config: DQNConfig, progress: Progress | None = None
) -> MethodResult:
    selfplay = SelfPlayRun(target_spec(plan), plan.training.threshold, settings, config, progress)
    selfplay.train()
    atomic_torch_save(selfplay.networks(), Path(out_dir) / NETWORKS_FILE)
    return selfplay.result()
