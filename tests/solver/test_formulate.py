"""The MILP formulation's big-M bounds hold for goal values outside a parameter's range."""

from __future__ import annotations

import pytest

from solver import exhaustive, search
from solver.formulate import jump_bounds
from solver.instance import GoalOp, Instance, ParamSpec, PathSpec, Slot
from solver.similarity import Scorer


def _instance() -> Instance:
    """p in [2, 3]; the task of node 2 adds 1 to p on the way to its goal (`p += 1` at the top of the range:
    a goal value of 4, outside [2, 3])."""
    p = ParamSpec(ref="c0.p", kind="int", lo=2.0, hi=3.0, target=2.0, goal_target=2.0, cost=(0.0, 1.0))

    def slot(node: int, value: float, increment: float) -> Slot:
        return Slot(node, (0, node), (), ((value,),), (GoalOp(False, increment),), ())

    return Instance(
        params=(p,),
        slots=(slot(1, 2.0, 0.0), slot(2, 3.0, 1.0), slot(3, 2.0, 0.0)),
        paths=(PathSpec((0, 1, 2, 4), ("e", "e", "e"), (0, 1)), PathSpec((0, 3, 4), ("e", "e"), (2,))),
        target_initial=(2.0,),
        target_goal=(2.0,),
        accepting=(4,),
        require=(),
        forbid=(),
    )


@pytest.mark.parametrize("jump", ["smooth", "paper"])
def test_the_milp_keeps_the_paths_brute_force_keeps_when_a_goal_leaves_its_range(jump):
    inst = _instance()
    brute = exhaustive.best_subdag(inst, jump, None, 3)
    got = search.graph(inst, jump, None, 3, method="milp")
    assert got.kept == brute.kept == (0, 1)
    assert got.objective == pytest.approx(brute.objective)


def test_jump_bounds_cover_every_edge_of_the_instance():
    inst = _instance()
    scorer = Scorer.of(inst, "smooth")
    lo, hi = jump_bounds(scorer)
    tasks = [scorer.scores(None, ())] + [scorer.scores(s, (2.0,)) for s in range(3)]
    tasks += [scorer.scores(s, (3.0,)) for s in range(3)]
    jumps = [scorer.jump_between(a, b) for a in tasks for b in tasks]
    assert max(jumps) > 0  # the goal of p += 1 at 3 moves the goal score
    assert all(lo <= j <= hi for j in jumps)
