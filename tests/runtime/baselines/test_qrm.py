"""QRM: every live node's head learns from every transition, the counterfactual targets, the fast update
equals autograd + torch.optim.Adam, and a short run is a well-formed, seeded MethodResult."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest
import torch
from torch import nn

from runtime.adam import ADAM_BETAS, ADAM_EPS
from runtime.baselines import run_method
from runtime.baselines.qrm import QRMLearner
from runtime.dqn import Batch, DQNConfig, mlp
from runtime.executor import RunSettings
from runtime.schedule import task_specs
from runtime.train import make_product_env
from tests.runtime.compiled import compiled_plan

TINY = DQNConfig(learning_starts=200, batch_size=32, hidden=(16, 16), num_envs=8, target_update=50)


def _product(name: str):
    spec = dataclasses.replace(task_specs(compiled_plan(name))["target"], observe_dfa_state=False)
    return make_product_env(spec, 2, 0)


def _learner(name: str, config: DQNConfig = TINY, seed: int = 0) -> tuple[QRMLearner, nn.Sequential]:
    env = _product(name)
    torch.manual_seed(seed)
    net = mlp(env.observation_size, config.hidden, env.table.shape[0] * env.num_actions)
    reference = copy.deepcopy(net)
    return QRMLearner(net, env, config), reference


def _letter(env, event: str | None) -> int:
    return 0 if event is None else 1 + env.env.event_names.index(event)


def _transition(env, action: int, letter: int, reward: float = -0.01) -> Batch:
    obs = env.reset()
    next_obs = env.step(np.array([action, action])).next_obs
    return Batch(
        states=torch.from_numpy(np.concatenate([obs[:1], next_obs[:1]])),
        action=torch.tensor([action]),
        reward=torch.tensor([reward]),
        terminated=torch.tensor([float(letter)]),
    )


def test_one_update_trains_the_head_of_every_live_node():
    learner, _ = _learner("pogo_stick")
    env = _product("pogo_stick")
    batch = _transition(env, action=2, letter=_letter(env, "collect trees"))
    before = learner.heads(learner.online(batch.obs))[0, :, 2].clone()
    out_before = learner.online.weights[-1].clone()
    learner.update(batch)
    after = learner.heads(learner.online(batch.obs))[0, :, 2]
    live = learner.nodes.tolist()
    assert len(live) > 1 and env.dfa.initial in live
    assert torch.all(after[live] != before[live])
    rows_changed = (learner.online.weights[-1] != out_before).any(1).view(learner.num_nodes, -1)
    expected = torch.zeros_like(rows_changed)
    expected[live, 2] = True  # each live node's output unit of the taken action, and nothing else
    assert torch.equal(rows_changed, expected)


def test_counterfactual_targets_on_tree_and_rock():
    learner, _ = _learner("tree_and_rock", dataclasses.replace(TINY, gamma=0.9))
    env = _product("tree_and_rock")
    q0 = env.dfa.initial
    has_tree = int(env.table[q0, _letter(env, "collect trees")])
    has_rock = int(env.table[q0, _letter(env, "collect rocks")])
    goal = int(env.table[has_tree, _letter(env, "collect rocks")])
    assert goal in env.accepting and len({q0, has_tree, has_rock, goal}) == 4
    assert sorted(learner.nodes.tolist()) == sorted([q0, has_tree, has_rock])
    batch = _transition(env, action=1, letter=_letter(env, "collect rocks"), reward=-0.01)
    next_node, reward, terminated = learner.counterfactual(batch)
    y = learner.targets(batch)
    column = {int(u): k for k, u in enumerate(learner.nodes)}
    bonus = 1000.0 * TINY.reward_scale
    # the rock completes the task only from the node that has the tree: goal reward, no bootstrap
    assert next_node[0, column[has_tree]] == goal and bool(terminated[0, column[has_tree]])
    assert reward[0, column[has_tree]].item() == pytest.approx(-0.01 + bonus)
    assert y[0, column[has_tree]].item() == pytest.approx(-0.01 + bonus)
    s2 = batch.next_obs
    for u, u2 in ((q0, has_rock), (has_rock, has_rock)):  # elsewhere: env reward, bootstrap from head u′
        k = column[u]
        assert next_node[0, k] == u2 and not bool(terminated[0, k])
        assert reward[0, k].item() == pytest.approx(-0.01)
        online, target = learner.heads(learner.online(s2))[0, u2], learner.heads(learner.target(s2))[0, u2]
        expected = -0.01 + 0.9 * target[online.argmax()].item()
        assert y[0, k].item() == pytest.approx(expected, rel=1e-6)


def _reference_step(net: nn.Module, target: nn.Module, optimizer, learner: QRMLearner, batch: Batch) -> None:
    """QRM's loss with autograd: mean Huber over (transition, node) of Q(s, u, a) − y(u)."""
    next_node, reward, terminated = learner.counterfactual(batch)
    rows = torch.arange(len(batch.action)).unsqueeze(1)
    with torch.no_grad():
        next_q = learner.heads(target(batch.next_obs))[rows, next_node]
        chooser = learner.heads(net(batch.next_obs))[rows, next_node]
        bootstrap = next_q.gather(2, chooser.argmax(2, keepdim=True)).squeeze(2)
        y = reward + learner.config.gamma * (~terminated) * bootstrap
    q = learner.heads(net(batch.obs))[:, learner.nodes]
    index = batch.action.view(-1, 1, 1).expand(-1, len(learner.nodes), 1)
    loss = nn.functional.huber_loss(q.gather(2, index).squeeze(2), y, delta=learner.config.huber_delta)
    optimizer.zero_grad(set_to_none=True)
    loss.backward()
    nn.utils.clip_grad_norm_(net.parameters(), learner.config.max_grad_norm)
    optimizer.step()


@pytest.mark.parametrize("max_grad_norm", [10.0, 0.05])
def test_update_matches_autograd_and_torch_adam(max_grad_norm):
    config = dataclasses.replace(TINY, lr=1e-2, max_grad_norm=max_grad_norm, reward_scale=1.0)
    learner, net = _learner("pogo_stick", config)
    target = copy.deepcopy(net)
    optimizer = torch.optim.Adam(net.parameters(), lr=config.lr, betas=ADAM_BETAS, eps=ADAM_EPS)
    g = torch.Generator().manual_seed(1)
    n, obs = 32, net[0].in_features
    for step in range(8):
        batch = Batch(
            states=torch.rand(2 * n, obs, generator=g),
            action=torch.randint(0, learner.num_actions, (n,), generator=g),
            reward=torch.randn(n, generator=g) * 20,
            terminated=torch.randint(0, learner.table.shape[1], (n,), generator=g).float(),  # letters
        )
        _reference_step(net, target, optimizer, learner, batch)
        learner.update(batch)
        if step == 4:
            target.load_state_dict(net.state_dict())
            learner.sync_target()
    x = torch.rand(10, obs)
    torch.testing.assert_close(learner.online(x), net(x).detach(), rtol=1e-5, atol=1e-5)


def test_the_agent_acts_with_its_own_nodes_head():
    learner, _ = _learner("pogo_stick")
    x = torch.rand(3, learner.online.shapes[0][1])
    nodes = np.array([0, 3, 6])
    values = learner.act_values(nodes)(x)
    torch.testing.assert_close(
        values, learner.heads(learner.online(x))[torch.arange(3), torch.from_numpy(nodes)]
    )


def test_short_run_is_a_well_formed_result_and_deterministic_in_the_seed(tmp_path):
    plan = compiled_plan("tree_and_rock")
    settings = RunSettings(budget=3_000, seed=2, workers=1)
    a = run_method("qrm", plan, tmp_path / "a", settings, TINY)
    b = run_method("qrm", plan, tmp_path / "b", settings, TINY)
    assert a.untimed() == b.untimed()
    assert a.method == "qrm" and a.seed == 2 and a.budget == 3_000 and a.source_interactions == 0
    assert a.target_interactions == 3_000 - 3_000 % -TINY.num_envs  # rounded up to a whole vectorised step
    assert a.reached or a.time_to_threshold == a.target_interactions
    assert a.details["updates"] == (a.target_interactions - TINY.learning_starts) // 2
    assert a.details["episodes"] > 0 and 0.0 <= a.final_success <= 1.0
    xs = [x for x, _ in a.curve]
    assert xs == sorted(xs) and xs[-1] == a.target_interactions
    c = run_method("qrm", plan, tmp_path / "c", dataclasses.replace(settings, seed=3), TINY)
    assert c.details != a.details or c.curve != a.curve


def _tiny_panda():
    """The Panda plan, its target in a 10 cm box with one cube: picks and releases come by chance."""
    plan = compiled_plan("panda")
    tiny = {f"world_size.{side}": 10.0 for side in ("length", "width", "height")} | {"objects.count": 1.0}
    vertices = tuple(
        dataclasses.replace(v, initial=tuple(sorted(tiny.items()))) if v.id == "target" else v
        for v in plan.curriculum.vertices
    )
    return dataclasses.replace(plan, curriculum=dataclasses.replace(plan.curriculum, vertices=vertices))


def test_with_hindsight_it_also_stores_relabelled_episodes_and_stays_deterministic(tmp_path):
    plan, settings = _tiny_panda(), RunSettings(budget=2_000, seed=1, workers=1)
    config = dataclasses.replace(TINY, hindsight=True)
    a = run_method("qrm", plan, tmp_path / "a", settings, config)
    b = run_method("qrm", plan, tmp_path / "b", settings, config)
    plain = run_method("qrm", plan, tmp_path / "c", settings, TINY)
    assert a.untimed() == b.untimed() and a.details["relabelled_episodes"] > 0
    assert plain.details["relabelled_episodes"] == 0


def test_with_eps_by_node_it_explores_by_its_nodes_and_stays_deterministic(tmp_path):
    plan, settings = compiled_plan("tree_and_rock"), RunSettings(budget=3_000, seed=2, workers=1)
    config = dataclasses.replace(TINY, eps_by_node=True, eps_decay=1_200)
    a = run_method("qrm", plan, tmp_path / "a", settings, config)
    b = run_method("qrm", plan, tmp_path / "b", settings, config)
    plain = run_method("qrm", plan, tmp_path / "c", settings, dataclasses.replace(config, eps_by_node=False))
    assert a.untimed() == b.untimed()
    assert a.untimed() != plain.untimed()
