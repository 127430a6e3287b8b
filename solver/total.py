"""`minimise = total`: the curriculum of least predicted total interactions, exactly, by branch and bound.

The objective of a selection (kept trace paths S, one configuration per used slot) is the expected total of
the cost model (`solver.total_cost`): Σ over the plan's source vertices of E[I_source] + E[I_target after
transfer | its in-edges], each E[I] = exp(μ + sd²/2) of its log-normal. The expectation is what is summed,
since it is additive and it is the mean of the model's Fenton–Wilkinson total, so the selected plan's
`Prediction.total.mean` is exactly the objective (the test checks both). The plan's shape follows
`solver.selection` and `solver.assemble`: a vertex per used slot (a chain copy equal to the previous copy is
that task, as the plan merges them), an edge per consecutive step of a kept path, β ∝ 1/J over a vertex's
in-edges. Each kept path's mean jump is ≤ η (+ TIE_TOL, as elsewhere); the task counts (max_tasks,
min_tasks, max_paths) and the require / forbid patterns hold as for the other objectives.

Search. Every qualifying set S (at most max_tasks used slots, at least min_tasks, at most max_paths paths) is
bounded below by Σ over its slots of the least predicted cost any configuration has there (over both values of
`inherits`; a chain copy: 0, it can merge) plus a lower bound of the target's term; the sets are solved in
order of that bound (then of their index tuples) and the search stops when the bound reaches the incumbent.
One set is a depth-first branch and bound over its slots in path order: each slot's configurations are arrays
(`SlotTable`), tried in order of their predicted cost (then index); a configuration is cut when the cost so
far plus the least cost of the slots left reaches the incumbent, or when some kept path through it cannot meet
η even with the least jump of every step not yet fixed (the jump is a sum over parameters and a slot's
configurations a product of per-parameter values, so "least over the other end" is a per-parameter minimum).
With one in-edge into the target (one last slot), the target's term depends on that slot's configuration only
and is folded into its cost; with several, its exact value is taken at the leaves and its lower bound is the
least of the convex exponent over the box of the possible (β share from non-accepting sources, Σβ·J). Both
cuts are valid lower bounds, so the result is the optimum; ties (relative `TIE_TOL`) go to the first found in
this order. `solver.exhaustive`-style brute force (`brute_force`) is the oracle of the tests.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import combinations, product

import numpy as np

from solver.assemble import betas
from solver.candidates import TIE_TOL
from solver.instance import WORK_LIMIT, Config, Instance, IntRange, LimitExceeded, matches
from solver.similarity import Scorer, param_score
from solver.total_cost import (
    CRAFTING_ID,
    REF_SIDE,
    CostModel,
    Shape,
    ShapeEdge,
    ShapeVertex,
)

MAX_SETS = 100_000  # qualifying sets of kept paths enumerated; more: E107 (LimitExceeded)


class NoModel(ValueError):
    """The cost model cannot predict this instance's tasks (another environment, no world size, a part
    missing)."""


@dataclass(frozen=True, slots=True)
class TotalQuery:
    """One `minimise = total` selection: the instance and its scorer, the cost model and the environment it
    must be for, η (None: no bound) and the task counts (module docstring)."""

    inst: Instance
    scorer: Scorer
    cm: CostModel
    env: str
    eta: float | None
    max_tasks: int
    min_tasks: int | None = None
    max_paths: int | None = None

    @property
    def limit(self) -> float:
        """The bound on each kept path's mean jump (inf: none)."""
        return math.inf if self.eta is None else float(self.eta)


@dataclass(frozen=True, slots=True)
class TotalChoice:
    kept: tuple[int, ...]
    configs: dict[int, Config]  # slot → configuration, for the used slots
    means: dict[int, float]  # kept path → mean jump (Scorer)
    total: float  # the expected total interactions of the model


# ---- the plan a selection makes, as the cost model sees it ---------------------------------------------
def vertex_ids(inst: Instance, kept: Sequence[int], configs: dict[int, Config]) -> dict[int, int]:
    """Each used slot → the slot whose vertex it is (itself, or the previous chain copy it equals)."""
    out = {s: s for s in configs}
    for i in kept:
        slots = inst.paths[i].slots
        for a, b in zip(slots, slots[1:], strict=False):
            if inst.slots[b].copy and configs[b] == configs[a]:
                out[b] = out[a]
    return out


def shape_of(
    inst: Instance, scorer: Scorer, env: str, kept: Sequence[int], configs: dict[int, Config]
) -> Shape:
    """The plan's curriculum (vertices, edges with J and β) for kept paths and configurations."""
    refs = [p.ref for p in inst.params]
    vid = vertex_ids(inst, kept, configs)
    scores = {s: scorer.scores(s, configs[s]) for s in set(vid.values())}
    target = scorer.scores(None, ())
    into: dict[int, set[int]] = {}  # vertex (−1: the target) → its predecessors
    for i in kept:
        seq = [vid[s] for s in inst.paths[i].slots] + [-1]
        for a, b in zip(seq, seq[1:], strict=False):
            if a != b:
                into.setdefault(b, set()).add(a)
    edges = []
    for b in sorted(into):
        srcs = sorted(into[b])
        js = [scorer.jump_between(scores[a], target if b == -1 else scores[b]) for a in srcs]
        for a, j, beta in zip(srcs, js, betas(js), strict=True):
            edges.append(ShapeEdge(str(a), "target" if b == -1 else str(b), j, beta))
    vertices = [
        ShapeVertex(str(s), dict(zip(refs, configs[s], strict=True)), inst.slots[s].node, False)
        for s in sorted(set(vid.values()))
    ]
    vertices.append(ShapeVertex("target", dict(zip(refs, inst.target_initial, strict=True)), -1, True))
    return Shape(env, tuple(vertices), tuple(edges), frozenset(inst.accepting), inst.node_steps())


def expected_total(cm: CostModel, shape: Shape) -> float:
    """Σ E[I] of the plan's tasks: the mean of `CostModel.predict(shape).total`."""
    p = cm.predict(shape)
    if p is None:
        raise NoModel("the cost model cannot predict these tasks")
    return sum(q.mean for _, q in p.tasks) + p.target.mean


# ---- the arrays -----------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class SlotTable:
    """A slot's configurations (lexicographic order) as per-parameter value indices, with their scores."""

    domains: tuple[tuple[float, ...], ...]
    idx: np.ndarray  # N × P value indices
    t: tuple[np.ndarray, ...]  # per parameter: the initial-state score of each of its values
    g: tuple[np.ndarray, ...]  # ... and the goal-state score
    allowed: np.ndarray  # N bools: no forbid pattern matches


def slot_table(inst: Instance, s: int) -> SlotTable:
    slot = inst.slots[s]
    if slot.is_continuous() or slot.is_wide():
        raise LimitExceeded(
            "`minimise = total` lists every configuration; this slot has an unlisted range",
            "curriculum.minimise",
            "narrow the ranges (or sample them) so every value is listed",
        )
    n = slot.size()
    if n > WORK_LIMIT:
        raise LimitExceeded(
            f"`minimise = total` lists every configuration; a slot has {n:,}, over the work limit of"
            f" {WORK_LIMIT:,}",
            "curriculum.minimise",
            "narrow the ranges, or sample them (`samples_per_node`)",
        )
    domains = tuple(tuple(d) for d in slot.domains)
    grids = np.meshgrid(*(np.arange(len(d)) for d in domains), indexing="ij")
    idx = np.stack([g.reshape(-1) for g in grids], axis=1) if domains else np.zeros((1, 0), dtype=int)
    t, g = [], []
    for p, d, op in zip(inst.params, domains, slot.goal, strict=True):
        t.append(np.array([param_score(v, p) for v in d], dtype=float))
        g.append(np.array([param_score(op.apply(v), p, True) for v in d], dtype=float))
    allowed = np.ones(len(idx), dtype=bool)
    for pattern in inst.forbid:
        hit = np.ones(len(idx), dtype=bool)
        for j, op, value in pattern:
            ok = np.array([matches(((0, op, value),), (v,)) for v in domains[j]])
            hit &= ok[idx[:, j]]
        allowed &= ~hit
    return SlotTable(domains, idx, tuple(t), tuple(g), allowed)


def _features(inst: Instance, tab: SlotTable) -> tuple[np.ndarray, np.ndarray]:
    """log(side / 12) and the object count of every configuration (`solver.total_cost._world`)."""
    refs = [p.ref for p in inst.params]
    try:
        jw, jh = refs.index("world_size.width"), refs.index("world_size.height")
    except ValueError:
        raise NoModel("the tasks have no world_size.width / world_size.height") from None
    vals = [np.array(d, dtype=float)[tab.idx[:, j]] for j, d in enumerate(tab.domains)]
    log_side = 0.5 * np.log(vals[jw] * vals[jh]) - math.log(REF_SIDE)
    objects = np.zeros(len(tab.idx))
    for j, r in enumerate(refs):
        if r.endswith(".env"):
            objects = objects + np.maximum(0.0, np.round(vals[j]))
    return log_side, objects


def _quad_mean(part, xs: dict[str, np.ndarray | float], extra_var: float = 0.0, offset: float = 0.0):
    """E[I] = exp(μ + sd²/2) of a part at feature arrays `xs` (sd² = σ² + xᵀΣx + extra_var)."""
    f = part.features
    x = [np.asarray(xs[name], dtype=float) for name in f]
    mu = offset + sum(c * xi for c, xi in zip(part.coef, x, strict=True))
    var = part.sd**2 + extra_var
    quad = 0.0
    for a in range(len(f)):
        for b in range(len(f)):
            quad = quad + x[a] * part.cov[a][b] * x[b]
    return np.exp(mu + 0.5 * (var + np.maximum(0.0, quad)))


class _Model:
    """The cost model's parts as array functions over an instance."""

    def __init__(self, cm: CostModel, inst: Instance, env: str):
        if env != cm.environment or env != CRAFTING_ID:
            raise NoModel(f"the cost model is for {cm.environment}, not {env}")
        for name in ("source", "scratch", "transfer"):
            if name not in cm.parts:
                raise NoModel(f"the cost model has no {name!r} part")
        self.cm = cm
        self.src = cm.parts["source"]
        self.tr = cm.parts["transfer"]
        sc = cm.parts["scratch"]
        refs = [p.ref for p in inst.params]
        self.steps = inst.node_steps()
        shape = Shape(
            env,
            (ShapeVertex("target", dict(zip(refs, inst.target_initial, strict=True)), -1, True),),
            (),
            frozenset(inst.accepting),
            self.steps,
        )
        from solver.total_cost import scratch_x, task_steps

        self.target_steps = task_steps(shape, "target")

        x0 = scratch_x(shape)
        self.scratch_mu = sc.mean(x0)
        self.scratch_var = sc.param_var(x0)
        alone = cm.alone(shape)
        assert alone is not None
        self.alone = alone.mean

    def source(self, log_side: np.ndarray, objects: np.ndarray, node: int, inherits: float) -> np.ndarray:
        """A slot's configurations' cost: `node` its DFA node (the goal whose steps the task fires)."""
        steps = float(self.steps.get(node, 0))
        xs = {
            "intercept": 1.0,
            "log_side": log_side,
            "objects": objects,
            "inherits": inherits,
            "steps": steps,
        }
        return _quad_mean(self.src, xs)

    def _target_fixed(self) -> dict[str, float]:
        """The target-after-transfer features that do not depend on the curriculum."""
        return {"intercept": 1.0, "steps": self.target_steps}

    def target(self, not_accepting, jump) -> np.ndarray:
        xs = {**self._target_fixed(), "not_accepting": not_accepting, "jump": jump}
        return _quad_mean(self.tr, xs, self.scratch_var, self.scratch_mu)

    def target_lower(self, na: tuple[float, float], jump: tuple[float, float]) -> float:
        """The least target term over the box na × jump (its exponent is a convex quadratic)."""
        p = self.tr
        c = dict(zip(p.features, p.coef, strict=True))
        k = {f: i for i, f in enumerate(p.features)}
        S = np.array(p.cov)
        held = self._target_fixed()
        i1, i2 = k["not_accepting"], k["jump"]
        rest = [(k[f], x) for f, x in held.items()]  # the features held fixed, and their values
        H = 0.5 * np.array([[S[i1][i1], S[i1][i2]], [S[i2][i1], S[i2][i2]]]) * 2.0  # Hessian of ½zᵀΣz
        b = np.array(
            [c[f] + sum(S[i][j] * x for j, x in rest) for f, i in (("not_accepting", i1), ("jump", i2))]
        )

        def q(z: np.ndarray) -> float:
            return float(b @ z + 0.5 * z @ H @ z)

        lo = np.array([na[0], jump[0]])
        hi = np.array([na[1], jump[1]])
        cands = [lo.copy(), hi.copy(), np.array([lo[0], hi[1]]), np.array([hi[0], lo[1]])]
        for a in range(2):  # each edge: coordinate a free, the other at an end
            o = 1 - a
            for fixed in (lo[o], hi[o]):
                h = H[a][a]
                lin = b[a] + H[a][o] * fixed
                za = -lin / h if h > 1e-300 else (lo[a] if lin > 0 else hi[a])
                z = np.zeros(2)
                z[a] = min(max(za, lo[a]), hi[a])
                z[o] = fixed
                cands.append(z)
        try:
            z = np.linalg.solve(H, -b)
            if np.all(z >= lo) and np.all(z <= hi):
                cands.append(z)
        except np.linalg.LinAlgError:
            pass
        best = min(q(z) for z in cands)
        fixed_mu = sum(c[f] * x for f, x in held.items())
        fixed_var = sum(S[i][j] * x * y for i, x in rest for j, y in rest)
        const = fixed_mu + 0.5 * (fixed_var + p.sd**2 + self.scratch_var) + self.scratch_mu
        return math.exp(best + const) * (1.0 - 1e-9)


# ---- the search -----------------------------------------------------------------------------------------
class _Search:
    def __init__(self, q: TotalQuery):
        inst, scorer = q.inst, q.scorer
        self.q = q
        self.inst, self.scorer, self.env = inst, scorer, q.env
        self.model = _Model(q.cm, inst, q.env)
        self.limit = q.limit
        self.max_tasks, self.min_tasks, self.max_paths = q.max_tasks, q.min_tasks, q.max_paths
        used = sorted({s for p in inst.paths for s in p.slots})
        self.tab = {s: slot_table(inst, s) for s in used}
        self.feat = {s: _features(inst, self.tab[s]) for s in used}
        self.cost = {  # slot → (cost without, with in-edges)
            s: tuple(self.model.source(*self.feat[s], inst.slots[s].node, h) for h in (0.0, 1.0))
            for s in used
        }
        tscore = scorer.scores(None, ())
        self.to_target = {s: self._to_fixed(s, tscore) for s in used}
        self.origin: dict[int, np.ndarray] = {}
        by_first: dict[int, np.ndarray] = {}  # the origin is the first slot's least task: one array per slot
        for i in range(len(inst.paths)):
            o = scorer.origin(i)
            if o is not None:
                s = inst.paths[i].slots[0]
                if s not in by_first:
                    by_first[s] = self._from_fixed(o, s)
                self.origin[i] = by_first[s]
        self.pairs: dict[tuple[int, int], list[np.ndarray]] = {}
        self.free: dict[
            tuple[int, int, str], np.ndarray
        ] = {}  # least jump over the free end, per configuration
        self.mins: dict[tuple[int, int], tuple[list[np.ndarray], list[np.ndarray], float]] = {}
        self._unaries: dict[tuple[int, bool, bool], np.ndarray] = {}
        self._order: dict[tuple[int, bool, bool], np.ndarray] = {}
        self._least: dict[tuple[int, bool, bool], float] = {}
        self._slot_least = {
            s: float(
                min(
                    a[self.tab[s].allowed].min(initial=math.inf), b[self.tab[s].allowed].min(initial=math.inf)
                )
            )
            for s, (a, b) in self.cost.items()
        }
        self.best = math.inf
        self.found: TotalChoice | None = None

    # jumps as arrays
    def _to_fixed(self, s: int, b) -> np.ndarray:
        """The jump from each configuration of slot s to the fixed task of scores b."""
        tab = self.tab[s]
        cols = [
            np.broadcast_to(
                np.asarray(self.scorer.param_jump(j, tab.t[j], tab.g[j], b[0][j], b[1][j])), tab.t[j].shape
            )
            for j in range(len(self.inst.params))
        ]
        return self._gather(cols, tab.idx)

    def _from_fixed(self, a, s: int) -> np.ndarray:
        """The jump from the fixed task of scores a to each configuration of slot s."""
        tab = self.tab[s]
        cols = [
            np.broadcast_to(
                np.asarray(self.scorer.param_jump(j, a[0][j], a[1][j], tab.t[j], tab.g[j])), tab.t[j].shape
            )
            for j in range(len(self.inst.params))
        ]
        return self._gather(cols, tab.idx)

    def pair(self, a: int, b: int) -> list[np.ndarray]:
        """Per parameter, the jump a → b of each (value of a, value of b)."""
        if (a, b) not in self.pairs:
            ta, tb = self.tab[a], self.tab[b]
            self.pairs[(a, b)] = [
                np.asarray(
                    self.scorer.param_jump(
                        j, ta.t[j][:, None], ta.g[j][:, None], tb.t[j][None, :], tb.g[j][None, :]
                    ),
                    dtype=float,
                )
                for j in range(len(self.inst.params))
            ]
        return self.pairs[(a, b)]

    def step(self, a: int, b: int, ca: int | None, cb: int | None, vec: int | None) -> np.ndarray | float:
        """The jump a → b (or its least value) given what is fixed: ca / cb a configuration index or None
        (free); `vec` the slot whose configurations are the array's entries."""
        tabs = self.pair(a, b)
        if (a, b) not in self.mins:
            self.mins[(a, b)] = (
                [t.min(axis=1) for t in tabs],
                [t.min(axis=0) for t in tabs],
                float(sum(t.min() for t in tabs)),
            )
        rowmin, colmin, least = self.mins[(a, b)]
        ia = self.tab[a].idx
        ib = self.tab[b].idx
        if vec == b:
            if ca is None:
                if (a, b, "b") not in self.free:
                    self.free[(a, b, "b")] = self._gather(colmin, ib)
                return self.free[(a, b, "b")]
            return self._gather([t[ia[ca, j]] for j, t in enumerate(tabs)], ib)
        if vec == a:
            if cb is None:
                if (a, b, "a") not in self.free:
                    self.free[(a, b, "a")] = self._gather(rowmin, ia)
                return self.free[(a, b, "a")]
            return self._gather([t[:, ib[cb, j]] for j, t in enumerate(tabs)], ia)
        if ca is not None and cb is not None:
            return float(sum(t[ia[ca, j], ib[cb, j]] for j, t in enumerate(tabs)))
        if ca is not None:
            return float(sum(r[ia[ca, j]] for j, r in enumerate(rowmin)))
        if cb is not None:
            return float(sum(c[ib[cb, j]] for j, c in enumerate(colmin)))
        return least

    @staticmethod
    def _gather(cols: list[np.ndarray], idx: np.ndarray) -> np.ndarray:
        """Σ_j cols[j][idx[:, j]] over a slot's configurations: they are the product of its domains in
        lexicographic order, so this is the outer sum of the columns, flattened."""
        if not cols:
            return np.zeros(len(idx))
        out = np.asarray(cols[0], dtype=float)
        for col in cols[1:]:
            out = np.add.outer(out, col)
        return out.reshape(-1)

    def path_bound(self, i: int, fixed: dict[int, int], vec: int | None) -> np.ndarray | float:
        """Σ J along path i, exact where both ends are fixed and least elsewhere."""
        slots = self.inst.paths[i].slots
        total: np.ndarray | float = 0.0
        if i in self.origin:
            o = self.origin[i]
            s = slots[0]
            total = total + (o if vec == s else (o[fixed[s]] if s in fixed else float(o.min())))
        for a, b in zip(slots, slots[1:], strict=False):
            if a == b:
                continue
            if vec not in (a, b) and not (a in fixed or b in fixed):
                total = total + self.step(a, b, None, None, None)
            else:
                total = total + self.step(a, b, fixed.get(a), fixed.get(b), vec)
        last = slots[-1]
        tt = self.to_target[last]
        total = total + (tt if vec == last else (tt[fixed[last]] if last in fixed else float(tt.min())))
        return total

    def _eta_ok(self, i: int, total) -> np.ndarray | bool:
        n = self.inst.paths[i].num_tasks
        return total <= n * (self.limit + TIE_TOL)

    # the sets of kept paths
    def sets(self) -> list[tuple[int, ...]]:
        inst = self.inst
        alone_ok = []
        for i, p in enumerate(inst.paths):
            if not p.slots:
                alone_ok.append(i if self.limit >= -TIE_TOL else None)
                continue
            if len(set(p.slots)) > self.max_tasks:
                continue
            if bool(np.any(self._eta_ok(i, self.path_bound(i, {}, p.slots[-1])))):
                alone_ok.append(i)
        paths = [i for i in alone_ok if i is not None]
        top = len(paths) if self.max_paths is None else min(self.max_paths, len(paths))
        out: list[tuple[int, ...]] = []

        def grow(start: int, kept: tuple[int, ...], used: frozenset[int]) -> None:
            if kept and (self.min_tasks is None or len(used) >= self.min_tasks):
                out.append(kept)
                if len(out) > MAX_SETS:
                    raise LimitExceeded(
                        f"`minimise = total` would search more than {MAX_SETS:,} sets of kept paths",
                        "curriculum.max_tasks",
                        "lower `max_tasks` or `tasks_per_node`",
                    )
            if len(kept) >= top:
                return
            for k in range(start, len(paths)):
                u = used | set(inst.paths[paths[k]].slots)
                if len(u) <= self.max_tasks:
                    grow(k + 1, (*kept, paths[k]), u)

        grow(0, (), frozenset())
        return out

    def least(self, s: int) -> float:
        return self._slot_least[s]

    def target_box(self, lasts: Sequence[int]) -> float:
        acc = set(self.inst.accepting)
        flags = [0.0 if self.inst.slots[s].node in acc else 1.0 for s in lasts]
        js = [self.to_target[s] for s in lasts]
        box_j = (min(float(j.min()) for j in js), max(float(j.max()) for j in js))
        return self.model.target_lower((min(flags), max(flags)), box_j)

    def set_bound(self, kept: tuple[int, ...]) -> float:
        used = {s for i in kept for s in self.inst.paths[i].slots}
        lasts = sorted({self.inst.paths[i].slots[-1] for i in kept if self.inst.paths[i].slots})
        if not used:
            return self.model.alone
        return sum(self.least(s) for s in used) + self.target_box(lasts)

    def run(self) -> TotalChoice | None:
        sets = self.sets()
        bounds = sorted((self.set_bound(k), k) for k in sets)
        for lb, kept in bounds:
            if lb >= self.best * (1.0 - TIE_TOL):
                break
            self.solve_set(kept)
        return self.found

    # one set
    def solve_set(self, kept: tuple[int, ...]) -> None:
        inst = self.inst
        used = sorted({s for i in kept for s in inst.paths[i].slots})
        if not used:
            if inst.admissible([]):  # the target alone: a required pattern needs some source task
                self._leaf(kept, {})
            return
        pos = {s: min(inst.paths[i].slots.index(s) for i in kept if s in inst.paths[i].slots) for s in used}
        order = sorted(used, key=lambda s: (pos[s], s))
        inherits = {
            s: any(inst.paths[i].slots.index(s) > 0 for i in kept if s in inst.paths[i].slots) for s in used
        }
        lasts = sorted({inst.paths[i].slots[-1] for i in kept if inst.paths[i].slots})
        through = {s: [i for i in kept if s in inst.paths[i].slots] for s in used}
        prev_copy: dict[int, int] = {}
        for i in kept:
            sl = inst.paths[i].slots
            for a, b in zip(sl, sl[1:], strict=False):
                if inst.slots[b].copy:
                    prev_copy[b] = a
        acc = set(inst.accepting)
        unary = {s: self._unary(s, inherits[s], len(lasts) == 1 and s == lasts[0]) for s in used}
        tail_target = 0.0 if len(lasts) == 1 else self.target_box(lasts)
        key = {s: (s, inherits[s], len(lasts) == 1 and s == lasts[0]) for s in used}
        least = [self._least[key[s]] for s in order]
        rest = [sum(least[k + 1 :]) for k in range(len(order))]
        sorted_idx = {s: self._order[key[s]] for s in used}
        fixed: dict[int, int] = {}

        def target_vec(s: int, cand: np.ndarray) -> np.ndarray | float:
            """The target's term with every last slot fixed but s: an array over s's configurations `cand`,
            or one value when s is not a last slot."""
            if len(lasts) == 1:
                return 0.0
            flags = np.array([0.0 if inst.slots[t].node in acc else 1.0 for t in lasts])
            if s not in lasts:
                row = np.array([[float(self.to_target[t][fixed[t]]) for t in lasts]])
                return float(self._target_of(row, flags)[0])
            n = len(cand)
            cols = [
                self.to_target[t][cand] if t == s else np.full(n, float(self.to_target[t][fixed[t]]))
                for t in lasts
            ]
            return self._target_of(np.stack(cols, axis=1), flags)

        def visit(k: int, g: float) -> None:
            s = order[k]
            u = unary[s]
            mask = self.tab[s].allowed.copy()
            for i in through[s]:
                mask &= self._eta_ok(i, self.path_bound(i, fixed, s))
            if s in prev_copy:  # a copy equal to the previous one is the shorter chain's plan (docstring)
                mask[fixed[prev_copy[s]]] = False
            cand = sorted_idx[s][mask[sorted_idx[s]]]
            if k + 1 == len(order):  # the last slot: every configuration's exact total at once
                # the target's term only where its lower bound (tail_target) leaves the incumbent beatable
                cand = cand[g + u[cand] + tail_target < self.best * (1.0 - TIE_TOL)]
                tv = target_vec(s, cand)
                tot = g + u[cand] + tv
                for o in np.lexsort((cand, tot)):
                    if tot[o] >= self.best * (1.0 - TIE_TOL):
                        break
                    fixed[s] = int(cand[o])
                    configs = {t: self._config(t, fixed[t]) for t in used}
                    del fixed[s]
                    if inst.admissible(list(configs.values())):  # the first admissible is the branch's best
                        self._leaf(kept, configs)
                        break
                return
            bound = self.best * (1.0 - TIE_TOL) - g - rest[k] - tail_target
            for c in cand:
                c = int(c)
                cost = float(u[c])
                if cost >= bound:
                    break
                fixed[s] = c
                visit(k + 1, g + cost)
                del fixed[s]
                bound = self.best * (1.0 - TIE_TOL) - g - rest[k] - tail_target

        visit(0, 0.0)

    def _unary(self, s: int, inherits: bool, folded: bool) -> np.ndarray:
        """A slot's predicted cost per configuration (with the target's term when it is the only last
        slot), cached with its order and least allowed value."""
        key = (s, inherits, folded)
        if key not in self._unaries:
            u = self.cost[s][1 if inherits else 0]
            if folded:
                na = 0.0 if self.inst.slots[s].node in set(self.inst.accepting) else 1.0
                u = u + self.model.target(na, self.to_target[s])
            self._unaries[key] = u
            self._order[key] = np.lexsort((np.arange(len(u)), u))
            self._least[key] = float(u[self.tab[s].allowed].min(initial=math.inf))
        return self._unaries[key]

    def _target_of(self, J: np.ndarray, flags: np.ndarray) -> np.ndarray:
        """The target's term for rows of in-edge jumps J (β ∝ 1/J, or equal shares of the J ≤ 0 edges, as
        `solver.assemble` gives them; `flags`: 1 for an in-edge from a non-accepting node)."""
        zero = J <= 0.0
        nz = zero.sum(axis=1, keepdims=True)
        inv = np.where(zero, 0.0, 1.0 / np.where(zero, 1.0, J))
        share = inv / np.maximum(inv.sum(axis=1, keepdims=True), 1e-300)
        beta = np.where(nz > 0, zero / np.maximum(nz, 1), share)
        return self.model.target(beta @ flags, (beta * J).sum(axis=1))

    def _config(self, s: int, c: int) -> Config:
        tab = self.tab[s]
        return tuple(float(d[int(k)]) for d, k in zip(tab.domains, tab.idx[c], strict=True))

    def _leaf(self, kept: tuple[int, ...], configs: dict[int, Config]) -> None:
        got = _choice(self.q, kept, configs)
        if got is not None and got.total < self.best * (1.0 - TIE_TOL):
            self.best = got.total
            self.found = got


def _choice(q: TotalQuery, kept: tuple[int, ...], configs: dict[int, Config]) -> TotalChoice | None:
    """A selection with its mean jumps and expected total; None when some kept path's mean jump is over η."""
    means = {i: q.scorer.mean_jump(i, tuple(configs[s] for s in q.inst.paths[i].slots)) for i in kept}
    if any(m > q.limit + TIE_TOL for m in means.values()):
        return None
    total = expected_total(q.cm, shape_of(q.inst, q.scorer, q.env, kept, configs))
    return TotalChoice(kept, dict(configs), means, total)


def best_total(q: TotalQuery) -> TotalChoice | None:
    """The selection of least expected total (module docstring); None when no set qualifies. NoModel when the
    cost model cannot predict the instance's tasks; LimitExceeded past the work limits."""
    return _Search(q).run()


def _repeats(inst: Instance, kept: Sequence[int], configs: dict[int, Config]) -> bool:
    """Whether a chain copy repeats the previous copy's configuration on some kept path (not searched)."""
    return any(
        inst.slots[b].copy and configs[a] == configs[b]
        for i in kept
        for a, b in zip(inst.paths[i].slots, inst.paths[i].slots[1:], strict=False)
    )


def brute_force(q: TotalQuery) -> TotalChoice | None:
    """The oracle: every set of kept paths, every configuration of its slots (small instances only)."""
    inst, max_tasks, min_tasks, max_paths = q.inst, q.max_tasks, q.min_tasks, q.max_paths
    best: TotalChoice | None = None
    n = len(inst.paths)
    top = n if max_paths is None else min(max_paths, n)
    for size in range(1, top + 1):
        for kept in combinations(range(n), size):
            used = sorted({s for i in kept for s in inst.paths[i].slots})
            if len(used) > max_tasks or (min_tasks is not None and len(used) < min_tasks):
                continue
            for choice in product(*(list(inst.slots[s].configs()) for s in used)):
                if not inst.admissible(choice):
                    continue
                configs = dict(zip(used, choice, strict=True))
                if _repeats(inst, kept, configs):
                    continue
                got = _choice(q, kept, configs)
                if got is not None and (best is None or got.total < best.total * (1.0 - TIE_TOL)):
                    best = got
    return best


__all__ = [
    "NoModel",
    "TotalChoice",
    "TotalQuery",
    "best_total",
    "brute_force",
    "expected_total",
    "shape_of",
    "IntRange",
]
