"""The curriculum search as mixed-integer linear programs over one task vector per slot.

Encoding of a slot's task (one per slot, shared by every path through it): a parameter with a single allowed
value is a constant; a continuous one (exact optimisation of a real parameter) is a real variable; one whose
values are consecutive integers on which both of its scores are affine is one integer variable; any other
(and any parameter a task pattern mentions) is a one-hot choice among its values. Every per-parameter score
(initial and goal) is then affine in these variables, and so is each listed parameter's *rank* (the index of
its value in the sorted domain, used for the lexicographic tie-break). The jump of an edge is
½ mean_p (e_t,p + e_g,p) with each e ≥ every affine piece of the registered jump score
(`solver.similarity.JUMPS`) on that parameter's score change; exact at the optimum because the objective
pushes e down (a change that is a constant contributes a constant).
Problems: `sequence_problem` (one path: least mean jump) and `graph_problem` (the max_tasks sub-DAG: kept-path
binaries y, slot-use binaries u with y ≤ u ≤ Σ y, Σu ≤ K, each kept path's mean ≤ η by big-M; objective: most
kept paths first, then the least total mean jump of the kept paths). Task patterns (`require` / `forbid`) are
rows on one-hot indicators (`add_patterns`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from solver.cost import term
from solver.instance import Instance, IntRange, LimitExceeded, condition_holds
from solver.milp import INF, LinearModel
from solver.similarity import Scorer, Scores, param_score

Affine = tuple[dict[int, float], float]


@dataclass
class TaskEncoding:
    slot: int | None  # None: a fixed task (the target or a path's origin)
    t: list[Affine]  # per parameter: its score on the initial state
    g: list[Affine]  # per parameter: its score on the goal state
    ranks: list[tuple[dict[int, float], int]] = field(default_factory=list)  # (rank expression, domain size)
    decode: list[tuple[tuple[float, ...], dict[int, float], str]] = field(default_factory=list)
    cost: Affine = ({}, 0.0)  # predicted interactions (solver.cost), when the encoding was asked for it

    def values(self, x: np.ndarray) -> tuple[float, ...]:
        """The configuration chosen by solution x."""
        out = []
        for domain, expr, how in self.decode:
            if how == "const":
                out.append(domain[0])
            elif how == "int":
                ((v, _),) = expr.items()
                out.append(float(round(x[v])))
            elif how == "sum":
                out.append(float(round(sum(x[v] for v in expr))))
            elif how == "real":
                ((v, _),) = expr.items()
                out.append(float(min(max(x[v], domain[0]), domain[-1])))
            else:
                chosen = max(expr, key=lambda v: x[v])
                out.append(domain[int(expr[chosen])])
        return tuple(out)


def _add(acc: dict[int, float], coeffs: dict[int, float], scale: float = 1.0) -> None:
    for v, a in coeffs.items():
        acc[v] = acc.get(v, 0.0) + scale * a


def encode_slot(m: LinearModel, inst: Instance, slot: int, costed: bool = False) -> TaskEncoding:
    """The slot's task; `costed`: also its predicted cost (parameters with a cost term become one-hot)."""
    s = inst.slots[slot]
    enc = TaskEncoding(slot, [], [])
    in_patterns = {j for pattern in (*inst.require, *inst.forbid) for j, _, _ in pattern}
    if costed:
        in_patterns |= {j for j, p in enumerate(inst.params) if p.cost[0]}
    cost: dict[int, float] = {}
    cost_const = 0.0
    for j, (p, dom, op) in enumerate(zip(inst.params, s.domains, s.goal, strict=True)):
        if isinstance(dom, IntRange):
            if j in in_patterns:
                raise LimitExceeded(
                    f"{p.ref}: task patterns and predicted costs choose among listed values, and its range"
                    f" has {len(dom):,} values, over the value limit",
                    "curriculum",
                    "narrow the range, or raise the limit with `agclc compile --value-limit N`",
                )
            _encode_range(m, enc, p, dom, op)
            continue
        ft = [param_score(v, p) for v in dom]
        fg = [param_score(op.apply(v), p, True) for v in dom]
        if costed and p.cost[0] and len(dom) == 1:
            cost_const += term(p, dom[0])
        if s.continuous and s.continuous[j]:
            if costed and p.cost[0]:
                raise ValueError(f"{p.ref}: a predicted cost needs sampled values, not a continuous variable")
            v = m.var(dom[0], dom[-1])
            a, b = _score_line(dom[0], dom[-1], p.target, p)
            enc.t.append(({v: a}, b))
            enc.g.append(_goal_score(v, dom, p, op))
            enc.decode.append((dom, {v: 1.0}, "real"))
            continue
        if len(dom) == 1:
            enc.t.append(({}, ft[0]))
            enc.g.append(({}, fg[0]))
            enc.decode.append((dom, {}, "const"))
            continue
        contiguous = p.kind == "int" and bool(np.all(np.diff(dom) == 1)) and j not in in_patterns
        st, sg = ft[1] - ft[0], fg[1] - fg[0]
        affine = (
            contiguous
            and np.allclose(np.diff(ft), st, rtol=0, atol=1e-13)
            and np.allclose(np.diff(fg), sg, rtol=0, atol=1e-13)
        )
        if affine:
            v = m.var(dom[0], dom[-1], True)
            enc.t.append(({v: st}, ft[0] - st * dom[0]))
            enc.g.append(({v: sg}, fg[0] - sg * dom[0]))
            enc.ranks.append(({v: 1.0}, len(dom)))
            enc.decode.append((dom, {v: 1.0}, "int"))
            continue
        zs = [m.binary() for _ in dom]
        m.add({z: 1.0 for z in zs}, 1.0, 1.0)
        enc.t.append((dict(zip(zs, ft, strict=True)), 0.0))
        enc.g.append((dict(zip(zs, fg, strict=True)), 0.0))
        enc.ranks.append(({z: float(i) for i, z in enumerate(zs)}, len(dom)))
        enc.decode.append((dom, {z: float(i) for i, z in enumerate(zs)}, "onehot"))
        if costed and p.cost[0]:
            _add(cost, {z: term(p, v) for z, v in zip(zs, dom, strict=True)})
    enc.cost = (cost, cost_const)
    return enc


def _pieces(p, dom: IntRange, op) -> list[tuple[int, int]]:
    """dom's maximal runs of consecutive integers on which both scores of p are affine: split at the
    exclusions, and where a zero target's score 1 − |v|/R turns (v = 0 for the initial state, v + c = 0 for
    the goal state of a shift c)."""
    starts = {0} if p.target == 0 else set()
    if not op.is_set and p.goal_target == 0:
        starts.add(math.ceil(-op.value))
    runs, a = [], dom.lo
    for e in (*dom.excluded, dom.hi + 1):
        if a <= e - 1:
            runs.append((a, e - 1))
        a = e + 1
    out = []
    for a, b in runs:
        for c in sorted(x for x in starts if a < x <= b):
            out.append((a, c - 1))
            a = c
        out.append((a, b))
    return out


def _encode_range(m: LinearModel, enc: TaskEncoding, p, dom: IntRange, op) -> None:
    """An integer range, never listed: one integer variable on each affine piece (`_pieces`); with several
    pieces, a one-hot z over them and v = Σ v_i with a_i z_i ≤ v_i ≤ b_i z_i, so each score is Σ (slope_i v_i
    + intercept_i z_i), exact."""
    pieces = _pieces(p, dom, op)
    lines = []
    for a, b in pieces:
        st, bt = _score_line(a, b, p.target, p)
        if op.is_set:
            sg, bg = 0.0, param_score(op.value, p, True)
        else:
            sg, bg = _score_line(a + op.value, b + op.value, p.goal_target, p)
            bg += sg * op.value
        lines.append((st, bt, sg, bg))
    if len(pieces) == 1:
        ((a, b),) = pieces
        ((st, bt, sg, bg),) = lines
        v = m.var(a, b, True)
        enc.t.append(({v: st}, bt))
        enc.g.append(({v: sg}, bg))
        enc.ranks.append(({v: 1.0}, len(dom)))
        enc.decode.append((dom, {v: 1.0}, "int"))
        return
    zs = [m.binary() for _ in pieces]
    m.add({z: 1.0 for z in zs}, 1.0, 1.0)
    vs = []
    t: dict[int, float] = {}
    g: dict[int, float] = {}
    for z, (a, b), (st, bt, sg, bg) in zip(zs, pieces, lines, strict=True):
        v = m.var(min(a, 0), max(b, 0), True)
        m.add({v: 1.0, z: -float(a)}, lo=0.0)
        m.add({v: 1.0, z: -float(b)}, hi=0.0)
        vs.append(v)
        _add(t, {v: st, z: bt})
        _add(g, {v: sg, z: bg})
    enc.t.append((t, 0.0))
    enc.g.append((g, 0.0))
    enc.ranks.append(({v: 1.0 for v in vs}, len(dom)))
    enc.decode.append((dom, {v: 1.0 for v in vs}, "sum"))


def _score_line(lo: float, hi: float, target: float, p) -> tuple[float, float]:
    """(slope, intercept) of f_p on [lo, hi]; it must not straddle a zero target (|v| is not affine there),
    and p must be on the linear scale (log(1 + v) is affine on no interval)."""
    if p.scale != "linear":
        raise ValueError(
            f"{p.ref}: on the {p.scale} scale its score is not affine on an interval, so an integer range or"
            " a real parameter needs listed values: sample it, or keep its range within the value limit"
        )
    if target != 0:
        return 1.0 / target, 0.0
    if p.hi == p.lo:
        return 0.0, 1.0
    if lo >= 0:
        return -1.0 / (p.hi - p.lo), 1.0
    if hi <= 0:
        return 1.0 / (p.hi - p.lo), 1.0
    raise ValueError(
        f"{p.ref}: an interval around a zero target cannot be optimised exactly; sample it instead"
    )


def _goal_score(v: int, dom, p, op) -> Affine:
    """The goal-state score of continuous variable v: f_p(v + c), or f_p(constant) after `=`."""
    if op.is_set:
        return {}, param_score(op.value, p, True)
    a, b = _score_line(dom[0] + op.value, dom[-1] + op.value, p.goal_target, p)
    return {v: a}, b + a * op.value


def violation(enc: TaskEncoding, j: int, op: str, value: float) -> Affine:
    """1 when `param_j op value` fails on the chosen task, else 0 (parameters in patterns are one-hot)."""
    dom, expr, how = enc.decode[j]
    if how == "real":
        raise ValueError("task patterns on a continuous parameter need sampled values")
    if how == "const":
        return {}, 0.0 if condition_holds(op, value, dom[0]) else 1.0
    return {z: 1.0 for z, i in expr.items() if not condition_holds(op, value, dom[int(i)])}, 0.0


def add_patterns(m: LinearModel, inst: Instance, tasks, slots, used: dict[int, int] | None) -> None:
    """forbid: every used slot breaks some condition of each forbidden pattern; require: some used slot meets
    every condition of each required pattern. `used` maps slot → its use binary (None: every slot is used)."""
    for pattern in inst.forbid:
        for s in slots:
            row: dict[int, float] = {}
            const = 0.0
            for j, op, value in pattern:
                expr, c = violation(tasks[s], j, op, value)
                _add(row, expr)
                const += c
            if used is None:
                m.add(row, lo=1.0 - const)
            else:
                _add(row, {used[s]: -1.0})
                m.add(row, lo=-const)
    for pattern in inst.require:
        met = []
        for s in slots:
            b = m.binary()
            if used is not None:
                m.add({b: 1.0, used[s]: -1.0}, hi=0.0)
            for j, op, value in pattern:
                expr, c = violation(tasks[s], j, op, value)
                row = {b: 1.0}
                _add(row, expr)
                m.add(row, hi=1.0 - c)
            met.append(b)
        m.add({b: 1.0 for b in met}, lo=1.0)


def constant_encoding(scores: Scores) -> TaskEncoding:
    """A fixed task (the target, a path's origin) from its per-parameter scores."""
    return TaskEncoding(None, [({}, v) for v in scores[0]], [({}, v) for v in scores[1]])


def jump_bounds(scorer: Scorer) -> tuple[float, float]:
    """Bounds of one edge's jump over any two tasks of the instance (with a margin): each score change is at
    most the spread of that score over every value a task can give it, divided by the score's normaliser.
    Initial values lie in [lo, hi]; a goal value is a slot's set value or its initial value plus an
    increment, so it can leave the range (`wood += 1` at the top of wood's range). f_p is monotone or
    V-shaped, so its extremes over each interval are at the ends or at the target."""
    c = scorer.jump.component
    inst = scorer.instance
    params = inst.params
    n = max(1, len(params))
    spreads = []
    for goal in (False, True):
        for i, p in enumerate(params):
            target = p.goal_target if goal else p.target
            points = {p.lo, p.hi, target}
            if goal:
                for slot in inst.slots:
                    op = slot.goal[i]
                    points.update((op.value,) if op.is_set else (p.lo + op.value, p.hi + op.value))
            if p.scale == "log":  # it scores values ≥ 0 only (`solver.checks`): 0 bounds a shift below 0
                points = {max(v, 0.0) for v in points}
            scores = [param_score(v, p, goal) for v in points]
            spreads.append(max(scores) - min(scores))
    lo = hi = 0.0
    for spread, r in zip(spreads, (*scorer.r_t, *scorer.r_g), strict=True):
        d = spread / r
        lo += min(c(-d), c(0.0), c(d))
        hi += max(c(-d), c(0.0), c(d))
    return 0.5 * lo / n - 1e-3, 0.5 * hi / n + 1e-3  # margins keep big-M rows well scaled


def add_jump(m: LinearModel, scorer: Scorer, a: TaskEncoding, b: TaskEncoding) -> Affine:
    """The jump a → b as an affine expression, with e ≥ every piece for each score change that varies."""
    n = len(scorer.r_t)
    expr: dict[int, float] = {}
    const = 0.0
    pairs = [(a.t[j], b.t[j], scorer.r_t[j]) for j in range(n)]
    pairs += [(a.g[j], b.g[j], scorer.r_g[j]) for j in range(n)]
    for (ea, ca), (eb, cb), r in pairs:
        delta: dict[int, float] = {}
        _add(delta, eb, 1.0 / r)
        _add(delta, ea, -1.0 / r)
        dc = (cb - ca) / r
        if not any(delta.values()):
            const += 0.5 * scorer.jump.component(dc) / n
            continue
        e = m.var(-INF, INF)
        for slope, icpt in scorer.jump.pieces:
            row = {e: 1.0}
            _add(row, delta, -slope)
            m.add(row, lo=slope * dc + icpt)
        _add(expr, {e: 0.5 / n})
    return expr, const


@dataclass
class Formulation:
    model: LinearModel
    tasks: dict[int | None, TaskEncoding]
    path_jump_sums: dict[int, Affine]  # path index → Σ J along it
    kept: dict[int, int] = field(default_factory=dict)  # path index → y variable
    used: dict[int, int] = field(default_factory=dict)  # slot → u variable
    means: dict[int, int] = field(default_factory=dict)  # path → w variable (its mean jump when kept, else 0)
    costs: dict[int, int] = field(default_factory=dict)  # slot → k variable (its cost when used, else 0)
    cost_scale: float = 1.0  # the objective's cost terms are k / cost_scale
    jump_objective: dict[int, float] = field(default_factory=dict)  # most kept paths, then least Σ mean


def _path_sums(m: LinearModel, inst: Instance, scorer: Scorer, tasks, paths) -> dict[int, Affine]:
    edges: dict[tuple, Affine] = {}
    sums: dict[int, Affine] = {}
    for i in paths:
        seq: list = [*inst.paths[i].slots, None]
        start = scorer.origin(i)
        if start is not None:
            seq.insert(0, ("origin", seq[0]))
        total: dict[int, float] = {}
        const = 0.0
        for a, b in zip(seq, seq[1:], strict=False):
            if (a, b) not in edges:
                enc_a = constant_encoding(start) if isinstance(a, tuple) else tasks[a]
                edges[(a, b)] = add_jump(m, scorer, enc_a, tasks[b])
            _add(total, edges[(a, b)][0])
            const += edges[(a, b)][1]
        sums[i] = (total, const)
    return sums


def sequence_problem(inst: Instance, scorer: Scorer, path: int) -> Formulation:
    """Least mean jump over the candidates of one path."""
    m = LinearModel()
    tasks: dict[int | None, TaskEncoding] = {s: encode_slot(m, inst, s) for s in inst.paths[path].slots}
    tasks[None] = constant_encoding(scorer.scores(None, ()))
    sums = _path_sums(m, inst, scorer, tasks, [path])
    add_patterns(m, inst, tasks, sorted(set(inst.paths[path].slots)), None)
    n = inst.paths[path].num_tasks
    m.objective = {v: a / n for v, a in sums[path][0].items()}
    return Formulation(m, tasks, sums)


def graph_problem(
    inst: Instance,
    scorer: Scorer,
    eta: float,
    max_tasks: int,
    min_tasks: int | None,
    objective: str = "jump",
    max_paths: int | None = None,
) -> Formulation:
    """The max_tasks sub-DAG, each kept path's mean jump ≤ η. objective "jump": most kept paths, then least
    total mean jump. "cost": least predicted cost of the used slots (k_s ≥ cost_s − M_s(1 − u_s), k_s ≥ 0),
    at least one path kept; `solver.search` then breaks its ties with the "jump" objective. `max_paths`
    bounds Σ y (1: a sequence)."""
    m = LinearModel()
    costed = objective == "cost"
    tasks: dict[int | None, TaskEncoding] = {
        s: encode_slot(m, inst, s, costed) for s in range(len(inst.slots))
    }
    tasks[None] = constant_encoding(scorer.scores(None, ()))
    paths = list(range(len(inst.paths)))
    sums = _path_sums(m, inst, scorer, tasks, paths)
    f = Formulation(m, tasks, sums)
    j_lo, j_hi = jump_bounds(scorer)
    w_lo = min(j_lo, 0.0)
    for s in range(len(inst.slots)):
        f.used[s] = m.binary()
    objective_row: dict[int, float] = {}
    big = len(paths) * (j_hi - w_lo) + 1.0
    for i in paths:
        y = f.kept[i] = m.binary()
        n = inst.paths[i].num_tasks
        for s in set(inst.paths[i].slots):
            m.add({y: 1.0, f.used[s]: -1.0}, hi=0.0)
        expr, const = sums[i]
        if np.isfinite(eta):  # Σ J ≤ η·n when kept; Σ J ≤ n·j_hi always
            slack = n * (j_hi - eta) if j_hi > eta else 0.0
            row = dict(expr)
            _add(row, {y: slack})
            m.add(row, hi=eta * n + slack - const)
        w = m.var(w_lo, j_hi)  # w ≥ mean − M(1 − y), w ≥ w_lo·y: w = mean when kept, 0 otherwise
        mm = j_hi - w_lo
        row = {w: 1.0}
        _add(row, expr, -1.0 / n)
        _add(row, {y: -mm})
        m.add(row, lo=-mm + const / n)
        m.add({w: 1.0, y: -w_lo}, lo=0.0)
        objective_row[w] = 1.0
        objective_row[y] = -big
        f.means[i] = w
    if max_paths is not None:
        m.add({f.kept[i]: 1.0 for i in paths}, hi=float(max_paths))
    f.jump_objective = dict(objective_row)
    if costed:
        m.add({f.kept[i]: 1.0 for i in paths}, lo=1.0)
        objective_row = {}
        highest = {
            s: f.tasks[s].cost[1] + sum(max(0.0, *col) for col in _onehot_costs(f.tasks[s]))
            for s in range(len(inst.slots))
        }
        f.cost_scale = max(1.0, max(highest.values(), default=1.0))
        for s, top in highest.items():
            k = f.costs[s] = m.var(0.0, top)
            cexpr, cconst = f.tasks[s].cost
            row = {k: 1.0, f.used[s]: -top}
            _add(row, cexpr, -1.0)
            m.add(row, lo=cconst - top)
            objective_row[k] = 1.0 / f.cost_scale
    for s, u in f.used.items():
        row = {u: 1.0}
        _add(row, {f.kept[i]: -1.0 for i in paths if s in inst.paths[i].slots})
        m.add(row, hi=0.0)
    add_patterns(m, inst, tasks, list(range(len(inst.slots))), f.used)
    m.add({u: 1.0 for u in f.used.values()}, hi=float(max_tasks))
    if min_tasks is not None:
        m.add({u: 1.0 for u in f.used.values()}, lo=float(min_tasks))
    m.objective = objective_row
    return f


def _onehot_costs(enc: TaskEncoding) -> list[list[float]]:
    """Per one-hot costed parameter, the cost of each of its values (for the big-M of k_s)."""
    expr, _ = enc.cost
    out = []
    for _, choice, how in enc.decode:
        if how == "onehot" and any(z in expr for z in choice):
            out.append([expr.get(z, 0.0) for z in choice])
    return out


def lexicographic_objective(enc: list[TaskEncoding]) -> dict[int, float] | None:
    """Weights making Σ w·rank the lexicographic order of the configurations (tasks in order, parameters in
    order); None when the weights would exceed 2^40 (then the caller falls back to the sum of ranks)."""
    ranks = [r for e in enc for r in e.ranks]
    weight = 1
    weights = []
    for _, size in reversed(ranks):
        weights.append(weight)
        weight *= size
    if weight > 2**40:
        return None
    out: dict[int, float] = {}
    for (expr, _), w in zip(ranks, reversed(weights), strict=True):
        _add(out, expr, float(w))
    return out
