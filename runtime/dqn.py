"""DQN: the Q-network, the replay buffer, the ε schedule, the hyperparameters and ONE update rule.

The update (`TDLearner.update`) is the whole learning rule: Double-DQN targets
y = r + γ·(1 − terminated)·Q_target(s', argmax_a Q_online(s', a)), bootstrapping masked by `terminated` only
(a time-limit truncation still bootstraps); with `n_step` > 1 a transition's r is the discounted return of
k ≤ n_step steps, s' the state k steps on and γ becomes γ^k (`runtime.nstep` makes those transitions), the
mean Huber loss of Q_online(s, a) − y, gradient-norm clipping
at `max_grad_norm`, one Adam step. It runs on flat buffers: the online network's parameters, their gradient
and Adam's moments are each one tensor (the `nn.Sequential` Q-network's parameters are views into the first),
and the backward pass of Linear/ReLU/Huber is written out with torch ops, so an update is a few dozen tensor
operations and no autograd graph. tests/runtime/test_dqn.py checks it against the plain autograd +
`torch.optim.Adam` update (the Adam step is `runtime.adam`'s). Everything random is drawn from generators
seeded by the caller; `configure_torch` pins the numeric kernels (`runtime.kernels`), as every process that
trains must.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from torch import nn

from agcl_dsl.diagnostics import UserError
from agcl_dsl.learners import LEARNERS, OptionValueError
from runtime import kernels
from runtime.adam import adam_step

CLIP_EPS = 1e-6  # as in torch.nn.utils.clip_grad_norm_: scale = max_norm / (norm + CLIP_EPS), at most 1
_DEFAULTS: dict[str, Any] = LEARNERS["dqn"].defaults  # the one copy of the defaults


def configure_torch(seed: int) -> None:
    """The pinned kernels (`runtime.kernels.configure`: one torch thread, as small MLPs run fastest on shared
    cores, and deterministic algorithms), seeded global generator."""
    kernels.configure()
    torch.manual_seed(seed)


class TrainingOptionError(UserError, ValueError):
    """A plan's training option that `DQNConfig` does not have, or a value of the wrong form."""

    default_code = "E213"
    default_path = "$.training.options"


@dataclass(frozen=True, slots=True)
class DQNConfig:
    """Hyperparameters: the options of the `dqn` learner in `agcl_dsl.learners` (their defaults, tuned on the
    crafting gridworld, and meanings are there; docs/runtime.md); see `from_options`."""

    hidden: tuple[int, ...] = _DEFAULTS["hidden"]
    lr: float = _DEFAULTS["lr"]
    gamma: float = _DEFAULTS["gamma"]
    n_step: int = _DEFAULTS["n_step"]
    hindsight: bool = _DEFAULTS["hindsight"]
    batch_size: int = _DEFAULTS["batch_size"]
    buffer_size: int = _DEFAULTS["buffer_size"]
    learning_starts: int = _DEFAULTS["learning_starts"]
    interactions_per_update: int = _DEFAULTS["interactions_per_update"]
    target_update: int = _DEFAULTS["target_update"]
    double_dqn: bool = _DEFAULTS["double_dqn"]
    huber_delta: float = _DEFAULTS["huber_delta"]
    max_grad_norm: float = _DEFAULTS["max_grad_norm"]
    eps_start: float = _DEFAULTS["eps_start"]
    eps_start_transfer: float = _DEFAULTS["eps_start_transfer"]
    eps_end: float = _DEFAULTS["eps_end"]
    eps_decay: int = _DEFAULTS["eps_decay"]
    eps_decay_horizons: float = _DEFAULTS["eps_decay_horizons"]
    eps_by_node: bool = _DEFAULTS["eps_by_node"]
    num_envs: int = _DEFAULTS["num_envs"]
    reward_scale: float = _DEFAULTS["reward_scale"]
    distill_before_training: bool = _DEFAULTS["distill_before_training"]
    distill_width_factor: float = _DEFAULTS["distill_width_factor"]
    distill_steps: int = _DEFAULTS["distill_steps"]
    distill_batch: int = _DEFAULTS["distill_batch"]
    distill_states: int = _DEFAULTS["distill_states"]
    log_every: int = _DEFAULTS["log_every"]
    plateau_stop: bool = _DEFAULTS["plateau_stop"]
    plateau_window: int = _DEFAULTS["plateau_window"]
    plateau_min_delta: float = _DEFAULTS["plateau_min_delta"]
    plateau_min_interactions: int = _DEFAULTS["plateau_min_interactions"]
    plateau_min_success: float = _DEFAULTS["plateau_min_success"]
    drop_failed_sources: bool = _DEFAULTS["drop_failed_sources"]
    failed_source_floor: float = _DEFAULTS["failed_source_floor"]
    repair_failed_sources: bool = _DEFAULTS["repair_failed_sources"]
    repairs_per_source: int = _DEFAULTS["repairs_per_source"]
    budget_by_prediction: bool = _DEFAULTS["budget_by_prediction"]
    plateau_min_predicted: float = _DEFAULTS["plateau_min_predicted"]

    def __post_init__(self) -> None:
        """Every value of its option's type and within its bounds, as `agcl_dsl.learners.Option.check` says
        (the check `agclc check` makes of `training { }`): an int is not a bool or 2.7, a float is finite,
        sizes and counts are at least 1 and at most what memory allows, rates lie in [0, 1]."""
        for option in _LEARNER.options:
            value = getattr(self, option.name)
            try:
                option.check(value)
            except OptionValueError as exc:
                raise option_error(exc) from None

    @classmethod
    def from_options(cls, options: Mapping[str, Any]) -> DQNConfig:
        """The defaults overridden by `plan.training.options` (unknown names are a clear error). Text, as
        --set and TOML give it, is read as the option's kind ("16", "1e-3", "false", "64x64"), and so is 0 or
        1 for a bool option; every other value is taken as it is and checked by `Option.check` (no
        truncation: 2.5 is no integer)."""
        unknown = sorted(set(options) - set(_LEARNER.option_names))
        if unknown:
            raise TrainingOptionError(
                f"unknown training option(s) {unknown}; known: {sorted(_LEARNER.option_names)}"
            )
        values: dict[str, Any] = {}
        for key, value in options.items():
            option = _LEARNER.option(key)
            assert option is not None
            try:
                if option.kind == "bool" and type(value) is int and value in (0, 1):
                    value = bool(value)
                elif isinstance(value, str):
                    value = option.parse(value)
                values[key] = option.check(value)
            except OptionValueError as exc:
                raise option_error(exc) from None
        return cls(**values)


_LEARNER = LEARNERS["dqn"]
_LEARNER_OPTION_HI = {o.name: o.hi for o in _LEARNER.options}
_EXPECTS = {"int": "an int", "float": "a float", "bool": "true or false", "widths": "integers like 64,64"}


def option_error(exc: OptionValueError) -> TrainingOptionError:
    """The runtime's words for a value `Option.check` refused, at the option's JSON path in plan.json."""
    option, value = exc.option, exc.value
    if exc.code == "E027":
        message = f"training option {option.name} must lie in {option.interval}, not {value!r}"
    else:
        message = f"{option.name} = {value!r} is not {_EXPECTS[option.kind]} (default {option.default!r})"
    return TrainingOptionError(message, path=f"$.training.options.{option.name}")


def mlp(inputs: int, hidden: Sequence[int], outputs: int) -> nn.Sequential:
    """Linear/ReLU layers ending in a linear layer: the Q-network shape `transfer` knows how to stack."""
    layers: list[nn.Module] = []
    width = inputs
    for h in hidden:
        layers += [nn.Linear(width, h), nn.ReLU()]
        width = h
    layers.append(nn.Linear(width, outputs))
    return nn.Sequential(*layers)


def linear_layers(net: nn.Sequential) -> list[nn.Linear]:
    return [m for m in net if isinstance(m, nn.Linear)]


def hidden_widths(net: nn.Sequential) -> tuple[int, ...]:
    return tuple(layer.out_features for layer in linear_layers(net)[:-1])


def sized_to_task(config: DQNConfig, horizon: int) -> DQNConfig:
    """`config` with its ε schedule sized to a task whose episodes last at most `horizon` interactions per
    sub-env (its `max_steps`): with eps_decay_horizons = h > 0, eps_decay becomes round(h · horizon ·
    num_envs) interactions (h full-length episodes in every sub-env; at most eps_decay's upper bound);
    with h = 0, `config` itself."""
    if config.eps_decay_horizons <= 0:
        return config
    cap = int(_LEARNER_OPTION_HI["eps_decay"])
    decay = min(cap, round(config.eps_decay_horizons * horizon * config.num_envs))
    return dataclasses.replace(config, eps_decay=decay)


def epsilon(config: DQNConfig, interactions: int, transferred: bool) -> float:
    """Linear decay from the start value to eps_end over eps_decay interactions of the task, then constant."""
    return float(epsilons(config, np.asarray(interactions, dtype=np.float64), transferred))


def epsilons(config: DQNConfig, interactions: np.ndarray, transferred: bool) -> np.ndarray:
    """`epsilon` of each entry of `interactions` (float64: the same arithmetic, element by element)."""
    start = config.eps_start_transfer if transferred else config.eps_start
    frac = np.minimum(1.0, interactions / max(1, config.eps_decay))
    return start + frac * (config.eps_end - start)


class Exploration:
    """The ε of each step of one training loop: the task's schedule (`epsilon`, from the loop's
    interactions), or with the option `eps_by_node` each sub-env's, read (`epsilons`) from the interactions
    the task has spent so far in that sub-env's DFA node, summed over its sub-envs (`spent`), so a node first
    reached late starts from the start value. Counting draws no random number."""

    def __init__(self, config: DQNConfig, num_nodes: int, transferred: bool):
        self.config, self.transferred = config, transferred
        self.spent = np.zeros(num_nodes, dtype=np.float64) if config.eps_by_node else None

    def epsilon(self, interactions: int, nodes: np.ndarray) -> float | np.ndarray:
        """This step's ε: the task's, or by each sub-env's DFA node in `nodes` (its count before the step)."""
        if self.spent is None:
            return epsilon(self.config, interactions, self.transferred)
        return epsilons(self.config, self.spent[nodes], self.transferred)

    def count(self, nodes: np.ndarray, env_steps: int) -> None:
        """With `eps_by_node`: one step taken in `nodes` (the nodes the actions were chosen in), `env_steps`
        interactions in all, each sub-env counted as env_steps / num_envs (its share under action repeat)."""
        if self.spent is not None:
            np.add.at(self.spent, nodes, env_steps / len(nodes))


def refuse_options(config: DQNConfig, method: str, names: tuple[str, ...], reason: str) -> None:
    """A ValueError when any of the bool options `names` is set: `method` does not run with them."""
    on = [name for name in names if getattr(config, name)]
    if on:
        options = " or ".join(on)
        raise ValueError(
            f"{method} {reason}, so it does not run with the training option {options}; leave it false"
        )


def gamma_powers(gamma: float, n_step: int) -> torch.Tensor:
    """γ^0, …, γ^n_step as float32 (each the float64 power, rounded once): the discounts of k-step targets."""
    return torch.tensor([gamma**k for k in range(n_step + 1)], dtype=torch.float32)


def bootstrap_discount(
    terminated: torch.Tensor, steps: torch.Tensor | None, gamma: float, powers: torch.Tensor
) -> torch.Tensor:
    """γ^k·(1 − terminated) per transition, k its `steps` (`powers` = `gamma_powers`); with `steps` None
    (every k = 1) it is (1 − terminated)·γ."""
    discount = 1.0 - terminated
    return discount.mul_(gamma) if steps is None else discount.mul_(powers[steps])


@dataclass(frozen=True, slots=True)
class Batch:
    """Sampled transitions; `states` is obs stacked over next_obs (2 × batch rows, one forward for both).
    `steps` (int64) is how many steps each transition's return spans, None when every one spans one."""

    states: torch.Tensor
    action: torch.Tensor  # int64
    reward: torch.Tensor
    terminated: torch.Tensor
    steps: torch.Tensor | None = None

    @property
    def obs(self) -> torch.Tensor:
        return self.states[: len(self.action)]

    @property
    def next_obs(self) -> torch.Tensor:
        return self.states[len(self.action) :]


class ReplayBuffer:
    """A ring buffer of transitions, one float32 row each: obs | next_obs | action | reward | terminated,
    and | steps (the steps its return spans) when `multi_step` (a learner with `n_step` > 1)."""

    def __init__(self, capacity: int, obs_size: int, multi_step: bool = False):
        self.capacity = capacity
        self.obs_size = obs_size
        self.multi_step = multi_step
        self.rows = torch.zeros(capacity, 2 * obs_size + 3 + multi_step, dtype=torch.float32)
        self._rows = self.rows.numpy()  # the same memory, for numpy writes
        self.size = 0
        self.pos = 0

    def add(
        self,
        obs: np.ndarray,
        action: np.ndarray,
        reward: np.ndarray,
        next_obs: np.ndarray,
        terminated: np.ndarray,
        steps: np.ndarray | None = None,
    ) -> None:
        """Adds a batch of transitions (one per sub-env, or what `runtime.nstep` hands on), wrapping around
        at capacity; `steps` (default: 1 each) is stored only by a `multi_step` buffer."""
        n = len(action)
        idx = (self.pos + np.arange(n)) % self.capacity
        columns = [obs, next_obs, action, reward, terminated]
        if self.multi_step:
            columns.append(np.ones(n) if steps is None else steps)
        self._rows[idx] = np.column_stack(columns)
        self.pos = int((self.pos + n) % self.capacity)
        self.size = min(self.capacity, self.size + n)

    def sample(self, rng: np.random.Generator, batch_size: int, count: int = 1) -> list[Batch]:
        """`count` batches of `batch_size` transitions drawn uniformly with replacement, in one gather."""
        idx = torch.from_numpy(rng.integers(0, self.size, size=count * batch_size))
        rows = self.rows.index_select(0, idx).view(count, batch_size, -1)
        o = self.obs_size
        states = rows[..., : 2 * o].reshape(count, batch_size, 2, o).transpose(1, 2).reshape(count, -1, o)
        action = rows[..., 2 * o].long()
        steps = rows[..., 2 * o + 3].long() if self.multi_step else None
        return [
            Batch(
                states[i],
                action[i],
                rows[i, :, 2 * o + 1],
                rows[i, :, 2 * o + 2],
                None if steps is None else steps[i],
            )
            for i in range(count)
        ]

    def states(self) -> np.ndarray:
        """The stored observations (for distillation)."""
        return self._rows[: self.size, : self.obs_size]


class FlatMLP:
    """An `mlp`'s parameters as views into one flat tensor; the module's own parameters become those views.

    The module stays the stored model (state_dict, transfer, distillation see every update), while the
    learner reads and writes `flat` and calls `__call__`, a forward pass without module-call overhead.
    """

    def __init__(self, net: nn.Sequential):
        self.layers = linear_layers(net)
        self.shapes = [tuple(layer.weight.shape) for layer in self.layers]
        tensors = [t for layer in self.layers for t in (layer.weight, layer.bias)]
        self._bind(torch.cat([t.detach().reshape(-1) for t in tensors]))

    def _bind(self, flat: torch.Tensor) -> None:
        """`flat` becomes the parameters' storage: the weight and bias views, the module's parameters."""
        self.flat = flat
        self.weights, self.biases = self.views(flat)
        for layer, w, b in zip(self.layers, self.weights, self.biases, strict=True):
            layer.weight.data = w
            layer.bias.data = b
        self.weights_t = [w.t() for w in self.weights]

    def move_to(self, flat: torch.Tensor) -> None:
        """Moves the parameters into `flat` (contiguous, laid out as `self.flat`; e.g. a row of a stack of
        learners, `runtime.batched`): it takes their values and becomes their storage."""
        flat.copy_(self.flat)
        self._bind(flat)

    def views(self, flat: torch.Tensor) -> tuple[list[torch.Tensor], list[torch.Tensor]]:
        """Weight and bias views, in layer order, into a tensor laid out like `flat`."""
        weights, biases, offset = [], [], 0
        for out_features, in_features in self.shapes:
            weights.append(flat[offset : offset + out_features * in_features].view(out_features, in_features))
            offset += out_features * in_features
            biases.append(flat[offset : offset + out_features])
            offset += out_features
        return weights, biases

    def activations(self, x: torch.Tensor) -> list[torch.Tensor]:
        """The input, each hidden layer's ReLU output and the Q-values (no autograd)."""
        out = [x]
        last = len(self.biases) - 1
        for i, (wt, b) in enumerate(zip(self.weights_t, self.biases, strict=True)):
            h = torch.addmm(b, out[-1], wt)
            out.append(h.relu_() if i < last else h)
        return out

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        return self.activations(x)[-1]


class TDLearner:
    """The DQN update on an online and a target network (see the module docstring for the rule)."""

    def __init__(self, online: nn.Sequential, target: nn.Sequential, config: DQNConfig):
        self.online = FlatMLP(online)
        self.target = FlatMLP(target)
        self.config = config
        self.grad = torch.zeros_like(self.online.flat)
        self.grad_weights, self.grad_biases = self.online.views(self.grad)
        self.exp_avg = torch.zeros_like(self.grad)
        self.exp_avg_sq = torch.zeros_like(self.grad)
        self.denom = torch.empty_like(self.grad)
        self.steps = 0
        self.gamma_powers = gamma_powers(config.gamma, config.n_step)

    def sync_target(self) -> None:
        self.target.flat.copy_(self.online.flat)

    def move_to(
        self, online: torch.Tensor, target: torch.Tensor, exp_avg: torch.Tensor, exp_avg_sq: torch.Tensor
    ) -> None:
        """Moves the learner's state (both networks' parameters, Adam's moments) into these flat tensors,
        which take its values and become its storage (the rows of `runtime.batched.StackedLearners`)."""
        self.online.move_to(online)
        self.target.move_to(target)
        exp_avg.copy_(self.exp_avg)
        exp_avg_sq.copy_(self.exp_avg_sq)
        self.exp_avg, self.exp_avg_sq = exp_avg, exp_avg_sq

    def targets(self, batch: Batch) -> torch.Tensor:
        """r + γ^k·(1 − terminated)·Q_target(s', a*), a* the online (Double DQN) or the target net's argmax,
        k the transition's steps (1 for all without `batch.steps`)."""
        return self._targets(batch, self.online(batch.next_obs))

    def _targets(self, batch: Batch, online_next: torch.Tensor) -> torch.Tensor:
        next_q = self.target(batch.next_obs)
        best = (online_next if self.config.double_dqn else next_q).argmax(1, keepdim=True)
        discount = bootstrap_discount(batch.terminated, batch.steps, self.config.gamma, self.gamma_powers)
        return torch.addcmul(batch.reward, discount, next_q.gather(1, best).squeeze_(1))

    def update(self, batch: Batch) -> None:
        """One gradient step on the mean Huber TD loss, clipped, then one Adam step."""
        n, config = len(batch.action), self.config
        acts = self.online.activations(batch.states)  # rows :n are s, rows n: are s'
        q = acts[-1]
        y = self._targets(batch, q[n:])
        action = batch.action.unsqueeze(1)
        # d(mean Huber)/dq(s, a) = clamp(q − y, ±δ) / n; zero for the other actions and for the s' rows
        dq = q[:n].gather(1, action).squeeze_(1).sub_(y).clamp_(-config.huber_delta, config.huber_delta)
        grad_out = torch.zeros(n, q.shape[1]).scatter_(1, action, dq.div_(n).unsqueeze_(1))
        self.apply_output_gradient(acts, grad_out)

    def apply_output_gradient(self, acts: list[torch.Tensor], grad_out: torch.Tensor) -> None:
        """Backpropagates `grad_out` (d loss / d Q_online, one row per transition: the first rows of
        `acts`) through the online network, clips the gradient's norm, and takes one Adam step."""
        n, config = len(grad_out), self.config
        for i in range(len(self.online.weights) - 1, -1, -1):
            inputs = acts[i][:n]
            torch.mm(grad_out.t(), inputs, out=self.grad_weights[i])
            torch.sum(grad_out, 0, out=self.grad_biases[i])
            if i > 0:  # through the layer, then through the ReLU that produced its input
                grad_out = torch.ops.aten.threshold_backward(grad_out @ self.online.weights[i], inputs, 0)
        norm = torch.linalg.vector_norm(self.grad)
        self.grad.mul_((config.max_grad_norm / (norm + CLIP_EPS)).clamp_(max=1.0))
        self.steps += 1
        adam_step(
            self.online.flat, self.grad, self.exp_avg, self.exp_avg_sq, self.steps, config.lr, self.denom
        )


def epsilon_greedy(
    net: FlatMLP, obs: np.ndarray, eps: float | np.ndarray, num_actions: int, rng: np.random.Generator
) -> np.ndarray:
    """Greedy actions, each replaced by a uniform one with probability eps (one draw per sub-env; eps a
    number, or one per sub-env)."""
    actions = net(torch.from_numpy(obs)).argmax(1).numpy()
    explore = rng.random(len(actions)) < eps
    random_actions = rng.integers(0, num_actions, size=len(actions))
    return np.where(explore, random_actions, actions)


def network_state(net: nn.Sequential) -> dict[str, Any]:
    """A picklable description of a Q-network: its shape and its weights (CPU tensors)."""
    layers = linear_layers(net)
    return {
        "inputs": layers[0].in_features,
        "hidden": list(hidden_widths(net)),
        "outputs": layers[-1].out_features,
        "weights": {k: v.detach().clone() for k, v in net.state_dict().items()},
    }


def network_from_state(state: Mapping[str, Any]) -> nn.Sequential:
    net = mlp(int(state["inputs"]), [int(h) for h in state["hidden"]], int(state["outputs"]))
    net.load_state_dict(state["weights"])
    return net
