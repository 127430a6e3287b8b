"""ProductVecEnv on the pogo-stick objective's DFA: goal reward and termination exactly at the craft, dead
ends, source-task goals, truncation, the DFA one-hot, and agreement with a step-by-step DFA run."""

from __future__ import annotations

from functools import reduce
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from agcl_dsl.frontend import load_model
from agcl_dsl.ltlf.construct import to_dfa
from agcl_dsl.ltlf.dfa import DFA
from agcl_dsl.ltlf.formula import Always, And, Atom, Eventually, Formula, Implies, Next, Not, Until
from agcl_dsl.plan import PlanClass, PlanProposition, plan_classes
from runtime.envs.crafting import CraftingEnv, CraftingLayout, CraftingVecEnv
from runtime.envs.planner import pogo_stick_actions
from runtime.envs.world import LEFT
from runtime.product import ProductError, ProductVecEnv

CLASSES = (
    PlanClass("world_size", False, ("width", "height")),
    PlanClass("trees", False, ("env", "inv")),
    PlanClass("rocks", False, ("env", "inv")),
    PlanClass("crafting_table", False, ("env",)),
)
TARGET = {
    "world_size.width": 12.0,
    "world_size.height": 12.0,
    "trees.env": 4.0,
    "rocks.env": 2.0,
    "crafting_table.env": 1.0,
}
PROPOSITIONS = (
    PlanProposition("tree", "collect trees"),
    PlanProposition("rock", "collect rocks"),
    PlanProposition("pogo", "craft"),
)
GOAL = 1000.0
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _pogo_objective() -> Formula:
    """G((t→¬r∧¬p)∧(r→¬t∧¬p)∧(p→¬r∧¬t)) ∧ (¬p U (t ∧ X(¬p U t))) ∧ (¬p U r) ∧ F p"""
    t, r, p = Atom("tree"), Atom("rock"), Atom("pogo")

    def conj(*fs: Formula) -> Formula:
        return reduce(And, fs)

    exclusive = conj(
        Implies(t, conj(Not(r), Not(p))), Implies(r, conj(Not(t), Not(p))), Implies(p, conj(Not(r), Not(t)))
    )
    return conj(
        Always(exclusive), Until(Not(p), And(t, Next(Until(Not(p), t)))), Until(Not(p), r), Eventually(p)
    )


DFA_POGO: DFA = to_dfa(_pogo_objective(), ("tree", "rock", "pogo"))


def _product(layout: CraftingLayout, seed: int, accepting=None, max_steps=150, observe=True, num_envs=1):
    env = CraftingVecEnv(layout, TARGET, num_envs, seed, max_steps=max_steps)
    goal = DFA_POGO.accepting if accepting is None else accepting
    return ProductVecEnv(env, DFA_POGO, goal, PROPOSITIONS, GOAL, observe)


def _shadow(layout: CraftingLayout, seed: int) -> list[int]:
    env = CraftingEnv(layout, TARGET, max_steps=10_000, seed=seed, stream=0)
    env.reset()
    return pogo_stick_actions(env)


def _run(product: ProductVecEnv, actions: list[int]):
    first = product.reset()
    steps, nodes = [], [int(first[0, -DFA_POGO.num_states :].argmax())]
    for a in actions:
        steps.append(product.step(np.array([a])))
        nodes.append(int(steps[-1].next_obs[0, -DFA_POGO.num_states :].argmax()))
    return steps, nodes


def test_pogo_objective_compiles_to_the_eight_state_dfa():
    assert DFA_POGO.num_states == 8 and len(DFA_POGO.accepting) == 1


def test_the_example_task_matches_these_inputs():
    """examples/pogo_stick.agcl is what users run: same objective DFA, propositions, classes and target."""
    model = load_model(EXAMPLES / "pogo_stick.agcl")
    assert to_dfa(model.objective, DFA_POGO.atoms) == DFA_POGO
    assert tuple(PlanProposition(p.name, p.event) for p in model.propositions) == PROPOSITIONS
    assert plan_classes(model) == CLASSES
    assert {k: v for k, v in model.target.initial if v} == {k: v for k, v in TARGET.items() if v}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_expert_gets_the_goal_reward_and_terminates_exactly_at_the_craft(seed):
    layout = CraftingLayout.from_classes(CLASSES)
    actions = _shadow(layout, seed)
    steps, nodes = _run(_product(layout, seed), actions)
    last = steps[-1]
    assert last.success[0] and last.terminated[0] and last.done[0] and not last.truncated[0]
    assert last.reward[0] == pytest.approx(GOAL - 1.0)
    assert last.episode_length[0] == len(actions)
    assert last.episode_return[0] == pytest.approx(GOAL - len(actions))
    for s in steps[:-1]:
        assert not s.done[0] and not s.success[0] and s.reward[0] == -1.0
        np.testing.assert_array_equal(s.obs, s.next_obs)
    # the DFA visits ω0 → (tree) → (tree) → (rock) → (pogo) in order, and only changes on those events
    visited = [n for i, n in enumerate(nodes) if i == 0 or n != nodes[i - 1]]
    expected = [DFA_POGO.initial]
    for letter in ({"tree"}, {"tree"}, {"rock"}, {"pogo"}):
        expected.append(DFA_POGO.step(expected[-1], letter))
    assert visited == expected and expected[-1] in DFA_POGO.accepting
    assert last.obs[0, -DFA_POGO.num_states + DFA_POGO.initial] == 1.0  # reset back to the initial node


def test_crafting_too_early_is_a_dead_end():
    layout = CraftingLayout.from_classes(CLASSES, {"recipe.trees": 1, "recipe.rocks": 1})
    actions = _shadow(layout, 4)  # one tree, one rock, craft: the objective wanted two trees first
    steps, nodes = _run(_product(layout, 4), actions)
    last = steps[-1]
    assert last.terminated[0] and not last.success[0] and last.reward[0] == -1.0
    assert not any(s.done[0] for s in steps[:-1])
    dead = nodes[-1]
    assert nodes[0] == DFA_POGO.initial and dead not in DFA_POGO.accepting
    assert all(DFA_POGO.step(dead, letter) == dead for letter in ({"tree"}, {"rock"}, {"pogo"}, set()))


def test_a_source_task_succeeds_at_its_own_dfa_node():
    layout = CraftingLayout.from_classes(CLASSES)
    one_tree = DFA_POGO.step(DFA_POGO.initial, {"tree"})
    actions = _shadow(layout, 6)
    first_tree = next(i for i, a in enumerate(actions) if a == 3) + 1  # the first break collects a tree
    steps, _ = _run(_product(layout, 6, accepting=frozenset({one_tree})), actions[:first_tree])
    assert steps[-1].success[0] and steps[-1].reward[0] == pytest.approx(GOAL - 1.0)
    assert not any(s.done[0] for s in steps[:-1])


def test_time_limit_truncates_and_success_on_the_last_step_terminates():
    layout = CraftingLayout.from_classes(CLASSES)
    steps, _ = _run(_product(layout, 0, max_steps=5), [LEFT] * 5)
    assert [bool(s.truncated[0]) for s in steps] == [False] * 4 + [True]
    assert not steps[-1].terminated[0] and steps[-1].episode_return[0] == -5.0
    actions = _shadow(layout, 0)
    steps, _ = _run(_product(layout, 0, max_steps=len(actions)), actions)
    assert steps[-1].terminated[0] and steps[-1].success[0] and not steps[-1].truncated[0]


def test_dfa_one_hot_is_optional():
    layout = CraftingLayout.from_classes(CLASSES)
    with_state, without = _product(layout, 0), _product(layout, 0, observe=False)
    assert with_state.observation_size == layout.observation_size + DFA_POGO.num_states
    assert without.observation_size == layout.observation_size
    obs = with_state.reset()
    assert obs.shape == (1, with_state.observation_size)
    np.testing.assert_array_equal(without.reset(), obs[:, : layout.observation_size])
    np.testing.assert_array_equal(
        obs[0, layout.observation_size :], np.eye(DFA_POGO.num_states)[DFA_POGO.initial]
    )


def test_vectorised_product_follows_the_dfa_run_of_every_env():
    layout = CraftingLayout.from_classes(CLASSES, {"recipe.trees": 1, "recipe.rocks": 0})
    env = CraftingVecEnv(layout, {**TARGET, "world_size.width": 6.0, "world_size.height": 6.0}, 16, 3, 60)
    product = ProductVecEnv(env, DFA_POGO, DFA_POGO.accepting, PROPOSITIONS, GOAL, True)
    product.reset()
    node = np.full(16, DFA_POGO.initial)
    rng = np.random.default_rng(3)
    ends = {"success": 0, "dead": 0, "truncated": 0}
    for _ in range(600):
        out = product.step(rng.integers(5, size=16))
        for i, name in enumerate(env.event_names[e] if e >= 0 else None for e in out.event):
            letter = {p.name for p in PROPOSITIONS if p.event == name}
            node[i] = DFA_POGO.step(int(node[i]), letter)
        np.testing.assert_array_equal(out.next_obs[:, -DFA_POGO.num_states :].argmax(1), node)
        np.testing.assert_array_equal(out.reward, -1.0 + GOAL * out.success)
        assert (out.done == (out.terminated | out.truncated)).all() and not (
            out.terminated & out.truncated
        ).any()
        np.testing.assert_array_equal(out.obs[~out.done], out.next_obs[~out.done])
        ends["success"] += int(out.success.sum())
        ends["dead"] += int((out.terminated & ~out.success).sum())
        ends["truncated"] += int(out.truncated.sum())
        node[out.done] = DFA_POGO.initial
    assert all(v > 0 for v in ends.values()), ends


def test_goal_distances_count_the_events_still_needed():
    product = _product(CraftingLayout.from_classes(CLASSES), 0)
    distance = product.goal_distance
    node = DFA_POGO.initial
    for remaining, letter in zip((4, 3, 2, 1), ({"tree"}, {"tree"}, {"rock"}, {"pogo"}), strict=True):
        assert distance[node] == remaining
        node = DFA_POGO.step(node, letter)
    assert distance[node] == 0
    dead = DFA_POGO.step(DFA_POGO.initial, {"pogo"})
    assert distance[dead] == -1
    assert ((distance >= 0).sum(), (distance == -1).sum()) == (7, 1)


def test_mismatched_propositions_and_goals_are_errors():
    layout = CraftingLayout.from_classes(CLASSES)
    env = CraftingVecEnv(layout, TARGET, 1, 0)
    with pytest.raises(ProductError, match="never reports"):
        ProductVecEnv(env, DFA_POGO, DFA_POGO.accepting, (PlanProposition("tree", "chop trees"),), GOAL, True)
    with pytest.raises(ProductError, match="can be reached"):
        ProductVecEnv(env, DFA_POGO, DFA_POGO.accepting, PROPOSITIONS[:2], GOAL, True)
    with pytest.raises(ProductError, match="not a non-empty set"):
        ProductVecEnv(env, DFA_POGO, frozenset({99}), PROPOSITIONS, GOAL, True)


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    size=st.integers(5, 8),
    actions=st.lists(st.integers(0, 4), min_size=1, max_size=120),
    observe=st.booleans(),
)
def test_product_step_agrees_with_a_plain_dfa_run(seed, size, actions, observe):
    """Any world and action sequence: node, reward, termination and episode sums follow the DFA run."""
    layout = CraftingLayout.from_classes(CLASSES, {"recipe.trees": 1, "recipe.rocks": 0})
    config = {**TARGET, "world_size.width": float(size), "world_size.height": float(size)}
    env = CraftingVecEnv(layout, config, 1, seed, max_steps=25)
    product = ProductVecEnv(env, DFA_POGO, DFA_POGO.accepting, PROPOSITIONS, GOAL, observe)
    product.reset()
    node, total, length = DFA_POGO.initial, 0.0, 0
    for a in actions:
        out = product.step(np.array([a]))
        name = env.event_names[out.event[0]] if out.event[0] >= 0 else None
        node = DFA_POGO.step(node, {p.name for p in PROPOSITIONS if p.event == name})
        success = node in DFA_POGO.accepting
        dead = product.goal_distance[node] < 0
        total, length = total + out.reward[0], length + 1
        assert out.success[0] == success and out.terminated[0] == (success or dead)
        assert out.reward[0] == pytest.approx(-1.0 + GOAL * success)
        assert out.truncated[0] == (length == 25 and not out.terminated[0])
        if observe:
            assert out.next_obs[0, -DFA_POGO.num_states + node] == 1.0
        if out.done[0]:
            assert (out.episode_return[0], out.episode_length[0]) == (pytest.approx(total), length)
            node, total, length = DFA_POGO.initial, 0.0, 0
