"""Exact values of a wide integer parameter (an `IntRange`) without listing it: L♮-convex steepest descent.

With the kept trace paths S fixed, the objective Σ_{ζ∈S} mean_ζ is a sum over parameters (`solver.subdag`), so
one parameter j can be re-optimised alone, the others held. Its part is
    Φ(x) = Σ_{ζ∈S} (1/n_ζ) Σ_{steps a → b of ζ} J_j(a, b),  x = (x_s) over the used slots s,
J_j(a, b) = ½/n [c((f(x_b) − f(x_a))/R) + c((f^g(x_b) − f^g(x_a))/R^g)] (`solver.similarity`), c convex
piecewise-linear, the origin and the target fixed. When f_j is affine on every used slot's box with one slope
(a target ≠ 0: f = v/t; a zero target: every box on one side of 0, and so for the goal scores, shifted by
each slot's net effect), f(x_b) − f(x_a) = σ (x_b − x_a) (+ a constant, for the goal score), so each step is a
convex function of x_b − x_a, of x_b or of x_a alone (an endpoint fixed, or a goal set by `=`), and the boxes
are integer intervals. Such a Φ is L♮-convex on Z^V (a sum of univariate convex functions of single
variables and of differences: K. Murota, Discrete Convex Analysis, SIAM 2003, ch. 7), which gives the two
facts used here (ibid.):
  1. (optimality) x is a global minimiser of Φ over the boxes iff no x ± χ_X, X ⊆ V, in the
     boxes has a smaller value. So steepest descent with moves ±2^k χ_X, k from the range's bit length down to
     0, ends at a global minimum, however far it started (the MILP's values, rounded): the last round, k = 0,
     checks exactly the criterion. Each accepted move lowers Φ, so it terminates.
  2. (lattice) Φ is submodular, so its minimisers are closed under componentwise min: there is a least
     minimiser, which is the lexicographically smallest and the one of least Σ rank (both tie-breaks of
     `solver.search`). From any minimiser, moves −2^k χ_X that keep Φ at its minimum reach it: the minimisers
     form an L♮-convex set, and for y its least element and x ≠ y, x − χ_X with X = argmax_i (x_i − y_i) is
     again a minimiser (discrete midpoint convexity).
Values differ from the optimum only by floating-point ties (`TOL`). The candidates one round evaluates, all
2·(2^|V| − 1) moves, are one numpy pass; `MAX_VARIABLES` bounds |V|. Where the conditions fail (a box with
holes from `!=`, a zero target's V inside the boxes) the search is the MILP's, and `refine` re-optimises each
slot within the hole-free, one-signed piece the MILP's value lies in (exact within those pieces, never worse
than the MILP); with more than `MAX_VARIABLES` slots the MILP's values stand, exact up to its tolerances.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from solver.instance import Config, Instance, IntRange
from solver.similarity import Scorer, param_score

MAX_VARIABLES = 10  # used slots of one parameter re-optimised together (2^10 moves per round)
TOL = 1e-15  # improvements smaller than this are floating-point ties
MAX_ROUNDS = 20_000  # accepted moves in all; far above what a descent needs (each lowers Φ)


def _box(domain: Sequence[float]) -> tuple[int, int] | None:
    """The domain as an integer interval without holes, else None."""
    if isinstance(domain, IntRange):
        return None if domain.excluded else (domain.lo, domain.hi)
    if not domain or any(not float(v).is_integer() for v in (domain[0], domain[-1])):
        return None
    lo, hi = int(domain[0]), int(domain[-1])
    return (lo, hi) if hi - lo + 1 == len(domain) else None


class _Objective:
    """Φ for parameter j over the used slots of `kept`, vectorised over candidate value vectors."""

    def __init__(self, inst: Instance, scorer: Scorer, kept: Sequence[int], j: int, fixed: dict[int, float]):
        self.inst, self.scorer, self.j = inst, scorer, j
        self.p = inst.params[j]
        self.fixed = fixed  # slot → value for the slots that are not variables
        self.steps: list[tuple[float, object, object]] = []  # (weight, a, b): a slot, "origin" or "target"
        for i in kept:
            slots = inst.paths[i].slots
            w = 1.0 / inst.paths[i].num_tasks
            seq: list[object] = [*slots, "target"]
            if scorer.origin(i) is not None:
                seq.insert(0, ("origin", i))
            self.steps += [(w, a, b) for a, b in zip(seq, seq[1:], strict=False)]

        # each step's endpoints: a fixed score pair, or a variable's column; the fixed ones once, here
        self.origins = {i: scorer.origin(i) for i in kept}
        self.weights = np.array([w for w, _, _ in self.steps])

    def _fixed_scores(self, who) -> tuple[float, float] | None:
        p, j = self.p, self.j
        if who == "target":
            t, g = self.inst.target_initial[j], self.inst.target_goal[j]
            return float(param_score(np.array([t]), p)[0]), float(param_score(np.array([g]), p, True)[0])
        if isinstance(who, tuple):  # a path's origin
            start = self.origins[who[1]]
            assert start is not None
            return start[0][j], start[1][j]
        return None

    def __call__(self, variables: list[int], x: np.ndarray) -> np.ndarray:
        """Φ of each row of x (columns: `variables`), all steps in one vectorised jump evaluation."""
        p, j, n = self.p, self.j, len(x)
        if not self.steps:
            return np.zeros(n)
        column = {s: k for k, s in enumerate(variables)}
        xf = x.astype(float)

        def scores(who) -> tuple[np.ndarray, np.ndarray]:
            fixed = self._fixed_scores(who)
            if fixed is not None:
                return np.full(n, fixed[0]), np.full(n, fixed[1])
            v = xf[:, column[who]] if who in column else np.full(n, self.fixed[who])
            op = self.inst.slots[who].goal[j]
            goal = np.full(n, op.value) if op.is_set else v + op.value
            return param_score(v, p), param_score(goal, p, True)

        memo: dict[object, tuple[np.ndarray, np.ndarray]] = {}
        for _, a, b in self.steps:
            for who in (a, b):
                if who not in memo:
                    memo[who] = scores(who)
        at = np.stack([memo[a][0] for _, a, _ in self.steps])
        ag = np.stack([memo[a][1] for _, a, _ in self.steps])
        bt = np.stack([memo[b][0] for _, _, b in self.steps])
        bg = np.stack([memo[b][1] for _, _, b in self.steps])
        return self.weights @ self.scorer.param_jump(j, at, ag, bt, bg)


def _affine_everywhere(inst: Instance, j: int, boxes: dict[int, tuple[int, int]]) -> bool:
    """Whether f_j and f^g_j have one slope over all boxes (a zero target: all on one side of 0; never on
    the log scale, where f_j is concave)."""
    p = inst.params[j]
    if p.scale != "linear":
        return False
    if p.target == 0 and not (
        all(lo >= 0 for lo, _ in boxes.values()) or all(hi <= 0 for _, hi in boxes.values())
    ):
        return False
    if p.goal_target == 0:
        shifted = [
            (lo + inst.slots[s].goal[j].value, hi + inst.slots[s].goal[j].value)
            for s, (lo, hi) in boxes.items()
            if not inst.slots[s].goal[j].is_set
        ]
        if shifted and not (all(lo >= 0 for lo, _ in shifted) or all(hi <= 0 for _, hi in shifted)):
            return False
    return True


def _descend(phi, variables: list[int], lo: np.ndarray, hi: np.ndarray, x: np.ndarray) -> np.ndarray:
    m = len(variables)
    masks = ((np.arange(1, 2**m)[:, None] >> np.arange(m)[None, :]) & 1).astype(np.int64)
    moves = np.concatenate([masks, -masks])
    rounds = 0
    here = float(phi(variables, x[None, :])[0])
    for k in range(int(max(hi - lo)).bit_length(), -1, -1):
        step = 1 << k
        while rounds < MAX_ROUNDS:
            cand = x[None, :] + step * moves
            ok = np.all((cand >= lo) & (cand <= hi), axis=1)
            if not ok.any():
                break
            cand = cand[ok]
            vals = phi(variables, cand)
            best = int(np.argmin(vals))
            if vals[best] >= here - TOL:
                break
            x, here = cand[best], float(vals[best])
            rounds += 1
    return x


def _extreme(
    phi, variables: list[int], bound: np.ndarray, x: np.ndarray, best: float, sign: int
) -> np.ndarray:
    """From a minimiser, the least (sign −1) or greatest (+1) one: moves ±2^k χ_X that keep Φ within TOL of
    its minimum, toward `bound`."""
    m = len(variables)
    masks = sign * ((np.arange(1, 2**m)[:, None] >> np.arange(m)[None, :]) & 1).astype(np.int64)
    rounds = 0
    for k in range(int(max(abs(x - bound))).bit_length(), -1, -1):
        step = 1 << k
        while rounds < MAX_ROUNDS:
            cand = x[None, :] + step * masks
            cand = cand[np.all(cand <= bound, axis=1) if sign > 0 else np.all(cand >= bound, axis=1)]
            if not len(cand):
                break
            okay = np.flatnonzero(phi(variables, cand) <= best + TOL)
            if not len(okay):
                break
            x = cand[okay[0]]
            rounds += 1
    return x


@dataclass(frozen=True, slots=True)
class ParamOptimum:
    values: dict[int, float]  # slot → the least minimiser's value
    phi: float  # the minimum of Φ: this parameter's part of Σ_{ζ∈S} mean_ζ
    unique: bool  # the least minimiser is also the greatest (no other optimum)


def optimise_param(
    inst: Instance,
    scorer: Scorer,
    kept: Sequence[int],
    j: int,
    start: dict[int, float] | None = None,
    unique: bool = False,
    within: dict[int, tuple[int, int]] | None = None,
) -> ParamOptimum | None:
    """Parameter j's exact least minimiser of its part of Σ_{ζ∈kept} mean_ζ over the used slots (module
    docstring), from `start` (default: each box's lower end); None where the conditions fail. `unique`: also
    find the greatest minimiser, to tell whether the optimum is unique (else `unique` is False). `within`:
    slot → a hole-free part of its domain to optimise over instead of the whole domain."""
    used = sorted({s for i in kept for s in inst.paths[i].slots})
    boxes = {}
    for s in used:
        box = within[s] if within is not None else _box(inst.slots[s].domains[j])
        if box is None:
            return None
        boxes[s] = box
    variables = [s for s in used if boxes[s][0] < boxes[s][1]]
    if len(variables) > MAX_VARIABLES or not _affine_everywhere(inst, j, boxes):
        return None
    fixed = {s: float(boxes[s][0]) for s in used if s not in variables}
    phi = _Objective(inst, scorer, kept, j, fixed)
    if not variables:
        return ParamOptimum(fixed, float(phi([], np.zeros((1, 0), dtype=np.int64))[0]), True)
    lo = np.array([boxes[s][0] for s in variables], dtype=np.int64)
    hi = np.array([boxes[s][1] for s in variables], dtype=np.int64)
    x0 = [boxes[s][0] if start is None else round(start[s]) for s in variables]
    x = _descend(phi, variables, lo, hi, np.clip(np.array(x0, dtype=np.int64), lo, hi))
    best = float(phi(variables, x[None, :])[0])
    low = _extreme(phi, variables, lo, x, best, -1)
    same = False
    if unique:
        same = bool(np.array_equal(low, _extreme(phi, variables, hi, x, best, 1)))
    values = {**fixed, **{s: float(v) for s, v in zip(variables, low, strict=True)}}
    return ParamOptimum(values, float(phi(variables, low[None, :])[0]), same)


def _pieces_at(inst: Instance, j: int, values: dict[int, float]) -> dict[int, tuple[int, int]]:
    """Per slot, the largest run of its domain around `values[s]` without a hole and on one side of 0."""
    out = {}
    for s, v in values.items():
        d, x = inst.slots[s].domains[j], int(round(v))
        lo, hi = (d.lo, d.hi) if isinstance(d, IntRange) else (int(d[0]), int(d[-1]))
        gaps = d.excluded if isinstance(d, IntRange) else [u for u in range(lo, hi + 1) if float(u) not in d]
        for e in gaps:
            if e < x:
                lo = max(lo, e + 1)
            elif e > x:
                hi = min(hi, e - 1)
        if inst.params[j].target == 0:  # a zero target's score turns at 0: the side x lies on
            lo, hi = (max(lo, 0), hi) if x >= 0 else (lo, min(hi, 0))
        out[s] = (lo, hi)
    return out


def refine(
    inst: Instance, scorer: Scorer, kept: Sequence[int], configs: dict[int, Config]
) -> dict[int, Config]:
    """`configs` (slot → configuration of the used slots of the kept paths) with each parameter that has an
    `IntRange` on a used slot set to its exact least minimiser (`optimise_param`, from the given values), the
    other parameters unchanged. A parameter whose conditions fail keeps its values."""
    out = {s: list(c) for s, c in configs.items()}
    for j in range(len(inst.params)):
        if not any(isinstance(inst.slots[s].domains[j], IntRange) for s in configs):
            continue
        start = {s: c[j] for s, c in configs.items()}
        got = optimise_param(inst, scorer, kept, j, start)
        if got is None:  # holes or a zero target's V: the best values within the pieces the MILP chose
            got = optimise_param(inst, scorer, kept, j, start, within=_pieces_at(inst, j, start))
        if got is not None:
            for s, v in got.values.items():
                out[s][j] = v
    return {s: tuple(c) for s, c in out.items()}


def argmin_sequence(inst: Instance, jump: str, max_tasks: int | None = None):
    """The sequence curriculum of an instance without task patterns, every parameter by `optimise_param`
    (a jump is a sum over parameters, so a path's least mean jump is Σ_j of their minima and its
    lexicographically smallest optimum is each parameter's least minimiser): a `solver.dag.DpChoice`, or
    None when some parameter fails the conditions (a sampled real, a hole) or no path fits max_tasks."""
    from solver.candidates import Lowest
    from solver.dag import DpChoice

    scorer = Scorer.of(inst, jump)
    lowest: Lowest[tuple[int, list[ParamOptimum]]] = Lowest()
    for i, path in enumerate(inst.paths):
        if max_tasks is not None and len(path.slots) > max_tasks:
            continue
        got = [optimise_param(inst, scorer, (i,), j, unique=True) for j in range(len(inst.params))]
        if any(g is None for g in got):
            return None
        opt = [g for g in got if g is not None]
        lowest.offer(sum(g.phi for g in opt), (i, opt))
    if lowest.item is None:
        return None
    (i, opt), tie = lowest.item, lowest.tie
    slots = inst.paths[i].slots
    configs = tuple(tuple(g.values[s] for g in opt) for s in slots)
    tie = tie or not all(g.unique for g in opt)
    return DpChoice(i, configs, scorer.mean_jump(i, configs), tie)
