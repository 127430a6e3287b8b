"""Similarity to the target (paper eq. 2–3) and the jump scores (eq. 1 and its non-degenerate variant).

Per parameter p with target value t_p and search range [lo, hi], a value v scores
    f_p(v) = v / t_p                      when t_p ≠ 0 (the paper's ratio),
    f_p(v) = 1 − |v − t_p| / (hi − lo)     when t_p = 0 (the ratio is undefined; 1 at the target, falling
                                           linearly to 0 one full range away), and 1 when hi = lo,
on the parameter's scale (`ParamSpec.scale`, the curriculum's `scale` setting): `linear` as written, `log`
with v, t_p, lo and hi each replaced by log(1 + v), so equal steps of f_p are equal ratios of 1 + v (a world
side 6 → 9 → 13 → 20 rather than 6 → 11 → 15 → 20). The log scale is for sizes and counts: it needs every
value it scores to be ≥ 0 (`param_score` raises otherwise; `agclc compile` refuses such a model first, E105).
sim_t(x) = mean_p f_p(x_p) over every parameter (distractors included) on initial states, sim_g the same on
goal states with the target's goal values. The target scores sim_t = sim_g = 1.

A jump score applies a convex piecewise-linear c (the maximum of a few affine pieces, so it is exact as linear
constraints in a MILP) to each parameter's change of score along an edge, and averages like eq. 2–3 do:
    J(a → b) = ½ (mean_p c(Δf_p / R_p) + mean_p c(Δf^g_p / R^g_p))
with Δf_p the change of parameter p's score on initial states and Δf^g_p on goal states. `JUMPS` is the
registry shared by this module's evaluator, by `solver.dag` and by `solver.formulate`:
    paper   c(δ) = δ, R = 1: then J = ½(Δsim_t + Δsim_g), eq. 1 as published. Signed; along a path the sum
            telescopes, so every choice of intermediate tasks ties.
    smooth  c(δ) = max(−δ, the secants of δ² between a and a + 1/8 for a = 0, 1/8, …, 7/8), R_p the
            range of f_p over the search range: a parameter moving backwards costs |δ|, forwards about δ²
            (never less, equal at multiples of 1/8); so J stays in [0, 1], does not telescope, penalises any
            parameter going backwards and, being convex, prefers even steps. It also charges the step from
            the path's *origin* (the minimal configuration of its first node, the easiest task reaching it:
            where the paper's appendix starts each node's tasks) to the first task; otherwise the least jump
            would be a curriculum that starts next to the target. A candidate with k tasks then has k jumps;
            mean = Σ J / k.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TypeVar

import numpy as np

from agcl_dsl.model import SCALES  # the values of `ParamSpec.scale` (module docstring)
from solver.instance import Config, Instance, ParamSpec

Value = TypeVar("Value", float, np.ndarray)


def _log(x: Value, p: ParamSpec) -> Value:
    """log(1 + x), for a value or an array; a negative value is refused (module docstring). An array is
    taken value by value with `math.log1p`, so every search scores a value to the same bits (numpy's
    vectorised log1p may differ in the last place)."""
    if isinstance(x, np.ndarray):
        if x.size and x.min() < 0:
            raise ValueError(f"{p.ref}: the log scale needs values ≥ 0, not {float(x.min()):g}")
        return np.fromiter(map(math.log1p, x.ravel().tolist()), float, x.size).reshape(x.shape)
    if x < 0:
        raise ValueError(f"{p.ref}: the log scale needs values ≥ 0, not {x:g}")
    return math.log1p(x)


def param_score(v: Value, p: ParamSpec, goal: bool = False) -> Value:
    """f_p(v): the similarity of value v (a float, or elementwise a numpy array) to the target's initial
    value (goal False) or goal value (goal True), on p's scale (rule in the module docstring)."""
    target, lo, hi = (p.goal_target if goal else p.target), p.lo, p.hi
    if p.scale == "log":
        v, target, lo, hi = _log(v, p), _log(target, p), _log(lo, p), _log(hi, p)
    elif p.scale != "linear":
        raise ValueError(f"{p.ref}: unknown scale {p.scale!r}; known: {', '.join(SCALES)}")
    if target != 0:
        return v / target
    if hi == lo:
        return np.ones_like(v, dtype=float) if isinstance(v, np.ndarray) else 1.0
    return 1.0 - abs(v - target) / (hi - lo)


def sim(config: Sequence[float], params: Sequence[ParamSpec], goal: bool) -> float:
    """sim_t (goal=False: against the target's initial values) or sim_g (goal=True: its goal values)."""
    if not params:  # nothing to tell tasks apart: every task is the target's twin
        return 1.0
    total = 0.0
    for v, p in zip(config, params, strict=True):
        total += param_score(v, p, goal)
    return total / len(params)


def score_extent(p: ParamSpec, goal: bool) -> float:
    """R_p: how far f_p can move over the search range and the target (a noisy range may exclude the
    target); 1 when it cannot move, so Δ/R stays 0. f_p is monotone or V-shaped on either scale (log(1 + v)
    is increasing): its extremes are at these three points."""
    target = p.goal_target if goal else p.target
    points = [p.lo, p.hi, target]
    scores = [param_score(v, p, goal) for v in points]
    extent = max(scores) - min(scores)
    return extent if extent > 0 else 1.0


@dataclass(frozen=True, slots=True)
class JumpScore:
    name: str
    pieces: tuple[
        tuple[float, float], ...
    ]  # (slope, intercept): c(δ) = max over pieces of slope·δ + intercept
    normalised: bool  # whether δ is Δ / R_p (the score's range) rather than Δ itself
    from_origin: bool  # whether the step from the path's origin to its first task is charged
    description: str

    def component(self, delta: float) -> float:
        return max(a * delta + b for a, b in self.pieces)

    def components(self, delta: np.ndarray) -> np.ndarray:
        return np.max([a * delta + b for a, b in self.pieces], axis=0)


_H = 1 / 8
_SECANTS = tuple((2 * a + _H, -a * (a + _H)) for a in (k * _H for k in range(8)))

JUMPS: dict[str, JumpScore] = {
    "paper": JumpScore(
        "paper", ((1.0, 0.0),), False, False, "eq. 1 as published: ½(Δsim_t + Δsim_g), signed"
    ),
    "smooth": JumpScore(
        "smooth",
        ((-1.0, 0.0), *_SECANTS),
        True,
        True,
        "½ mean_p (c(Δf_p/R_p) + c(Δf^g_p/R^g_p)), c = |δ| back, ≈ δ² forward, from the origin; in [0, 1]",
    ),
}


def jump_score(name: str) -> JumpScore:
    try:
        return JUMPS[name]
    except KeyError:
        raise KeyError(f"unknown jump score {name!r}; known: {', '.join(sorted(JUMPS))}") from None


Scores = tuple[tuple[float, ...], tuple[float, ...]]  # per-parameter scores on the initial and the goal state


@dataclass(frozen=True, slots=True)
class Scorer:
    """Exact scores of tasks and candidates of one instance under one jump score."""

    instance: Instance
    jump: JumpScore
    r_t: tuple[float, ...]  # per-parameter normalisers (1 for an unnormalised score)
    r_g: tuple[float, ...]

    @staticmethod
    def of(instance: Instance, jump: str) -> Scorer:
        js = jump_score(jump)
        ps = instance.params
        if js.normalised:
            return Scorer(
                instance,
                js,
                tuple(score_extent(p, False) for p in ps),
                tuple(score_extent(p, True) for p in ps),
            )
        return Scorer(instance, js, (1.0,) * len(ps), (1.0,) * len(ps))

    def scores(self, slot: int | None, config: Config) -> Scores:
        """Per-parameter scores of a task: `config` in slot `slot`, or the target when slot is None."""
        inst = self.instance
        if slot is None:
            initial, goal = inst.target_initial, inst.target_goal
        else:
            initial, goal = config, inst.slots[slot].goal_of(config)
        ps = inst.params
        return (
            tuple(param_score(v, p) for v, p in zip(initial, ps, strict=True)),
            tuple(param_score(v, p, True) for v, p in zip(goal, ps, strict=True)),
        )

    def point(self, slot: int | None, config: Config) -> tuple[float, float]:
        """(sim_t, sim_g) of a task."""
        t, g = self.scores(slot, config)
        if not t:
            return 1.0, 1.0
        return sum(t) / len(t), sum(g) / len(g)

    def param_jump(self, j: int, a_t, a_g, b_t, b_g):
        """Parameter j's share of the jump between scores a and b (floats or broadcasting arrays)."""
        n = len(self.r_t)
        dt = (np.asarray(b_t) - np.asarray(a_t)) / self.r_t[j]
        dg = (np.asarray(b_g) - np.asarray(a_g)) / self.r_g[j]
        return 0.5 * (self.jump.components(dt) + self.jump.components(dg)) / n

    def jump_between(self, a: Scores, b: Scores) -> float:
        c = self.jump.component
        n = max(1, len(self.r_t))
        total = 0.0
        for j in range(len(self.r_t)):
            total += c((b[0][j] - a[0][j]) / self.r_t[j]) + c((b[1][j] - a[1][j]) / self.r_g[j])
        return 0.5 * total / n

    def origin(self, path: int) -> Scores | None:
        """The scores the first jump starts from (None when the jump score charges no such step)."""
        slots = self.instance.paths[path].slots
        if not self.jump.from_origin or not slots:
            return None
        return self.scores(slots[0], self.instance.slots[slots[0]].minimal())

    def candidate_jumps(self, path: int, configs: Sequence[Config]) -> tuple[float, ...]:
        """The jumps along a candidate: [origin →] configs for the path's slots → the target."""
        slots = self.instance.paths[path].slots
        points = [self.scores(s, c) for s, c in zip(slots, configs, strict=True)] + [self.scores(None, ())]
        start = self.origin(path)
        if start is not None:
            points.insert(0, start)
        return tuple(self.jump_between(points[i], points[i + 1]) for i in range(len(points) - 1))

    def mean_jump(self, path: int, configs: Sequence[Config]) -> float:
        """Σ J / |ψ| (the paper's mean jump), |ψ| = number of tasks including the target."""
        return sum(self.candidate_jumps(path, configs)) / self.instance.paths[path].num_tasks
