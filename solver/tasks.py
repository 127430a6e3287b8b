"""P(ω): the source tasks of every DFA node along every trace path, as a search `Instance`.

For a trace path ω0 → … → ω_f and one letter per edge, walk the events in order (several in one letter: by
proposition name). Every node after ω0 gets a slot, the accepting node ω_f included (Algorithm 1 takes a task
from P(ω) for each node of the path): its tasks are the whole objective in an easier world, and the candidate
then ends at the target. Each parameter's value after a prefix is x_p + c (after += / -=) or a constant (after
=), so every `requires` condition and every "effects keep the value in range" check is a bound on one x_p (or
a constant that holds or fails). The configurations from which the prefix to ω is executable are therefore a
product of per-parameter sets: integers in [lower, upper] minus `!=` exclusions, or for a real parameter an
interval (strict bounds on reals are taken as closed: a measure-zero difference). Real intervals are replaced
by `samples_per_node` seeded values per parameter, always including the interval's lower end, so the minimal
feasible configuration is always a candidate. The goal state of x is x with the prefix's net effects applied.
Prefixes that reach the same node with the same net effects and the same sets share one slot (their tasks are
the same tasks, so no candidate is lost). A path none of whose configurations can execute all its events is
dropped, and so is one the target itself cannot execute (every candidate ends at the target, which must lie in
P(ω_f) of its path).

`tasks_per_node = K` (default 1): each trace path becomes one path per choice of chain lengths r_i ∈ [1, K],
node i then taking r_i consecutive slots — copies 0 … r_i − 1 of its slot (`Slot.copy`: the same node,
prefix, domains and goal map; each copy's configuration is chosen on its own, and a copy is shared by every
path that chains that slot that far). The trace paths themselves (all r_i = 1) keep their indices and come
first; chains with more source tasks than the curriculum's bound on them are left out. Every algorithm then
works on an ordinary instance: the jump score compares tasks by their similarities alone, so two tasks of one
node are scored like any two tasks, and `max_tasks` still bounds the source tasks (a chain's copies count).

Model options realised here:
- `noise gaussian`: each range [a, b] becomes [a − N(0, σ), b + N(0, σ)] (seeded; integers rounded): it can
  widen as well as shrink, bounded only by what the parameter can physically be (`solver.buildability`); the
  search then works from it. Tasks the environment cannot build are kept out of the plan by
  `solver.cuts` (lazy cuts), not here: that rule couples parameters, a slot is a product.
- continuous="exact": a real parameter keeps its whole feasible interval and the search optimises it as a
  continuous variable (an LP when no integer choices remain); the candidate count is then uncountable.
- `candidates = fraction f seed s`: each slot keeps a seeded k of the n values of each of its parameters,
  k = q·n randomly rounded (E[k] = q·n, k ≥ 1), q = f^(1/D) with D the largest number of free (slot,
  parameter) choices on one path; so a path's candidate set shrinks by about f (in expectation) without
  listing Ψ, and the realised count stays an exact product.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
from dataclasses import dataclass, field
from itertools import product

import numpy as np

from agcl_dsl.ltlf.dfa import DFA
from agcl_dsl.ltlf.letters import possible_letters
from agcl_dsl.ltlf.paths import trace_paths
from agcl_dsl.model import Condition, Model, Param
from solver.instance import (
    VALUE_LIMIT,
    Domain,
    GoalOp,
    Instance,
    IntRange,
    LimitExceeded,
    ParamSpec,
    PathSpec,
    Pattern,
    Slot,
    int_domain,
)

LETTER_SEQUENCE_LIMIT = 20_000  # trace paths × letter choices
CHAIN_PATH_LIMIT = 5_000  # paths once every choice of chain lengths (`tasks_per_node`) is one


class TaskSpaceError(ValueError):
    """No task to search: `reason` is "limit" (too many letter sequences), "chains" (too many choices of
    chain lengths under `tasks_per_node`), "no_path" (no trace path reaches
    acceptance), "target" (the target executes no trace path) or "infeasible" (no configuration executes any
    trace path; the message names the first node that fails)."""

    def __init__(self, reason: str, message: str):
        super().__init__(message)
        self.reason = reason


def rng_for(*parts: object) -> np.random.Generator:
    """A generator seeded from a stable hash of `parts` (never Python's salted `hash`)."""
    digest = hashlib.sha256("|".join(map(str, parts)).encode()).digest()
    return np.random.default_rng(int.from_bytes(digest[:8], "little"))


def search_ranges(model: Model) -> dict[str, tuple[float, float]]:
    """The declared ranges; with `noise gaussian`, the paper's noisy description of them: [a − N(0, σ),
    b + N(0, σ)], which can widen a range as well as shrink it, bounded only by what the parameter can
    physically be (`solver.buildability.physical_bounds`) and rounded for integers. Draws: one generator
    seeded with the noise seed, two normals per parameter in sorted reference order. A range whose ends
    cross is the single value at their midpoint."""
    ranges = {ref: (p.lo, p.hi) for ref, p, _ in model.params()}
    if model.noise is None:
        return ranges
    from solver.buildability import physical_bounds

    bounds = physical_bounds(model)
    rng = np.random.default_rng(model.noise.seed)
    out = {}
    for ref in sorted(ranges):
        lo, hi = ranges[ref]
        floor, ceiling = bounds[ref]
        sigma = model.noise.sigma * (hi - lo) if model.noise.relative else model.noise.sigma
        a, b = lo - rng.normal(0.0, sigma), hi + rng.normal(0.0, sigma)
        is_int = model.param(ref).kind == "int"
        if is_int:
            a, b = float(round(a)), float(round(b))
        a, b = min(max(a, floor), ceiling), min(max(b, floor), ceiling)
        if a > b:
            a = b = float(round((a + b) / 2)) if is_int else (a + b) / 2
        out[ref] = (a, b)
    return out


@dataclass
class _Walk:
    """The state of one prefix walk: per parameter a bound on x and the shift / constant it now holds."""

    lower: dict[str, float]
    upper: dict[str, float]
    excluded: dict[str, set[float]] = field(default_factory=dict)
    ops: dict[str, GoalOp] = field(default_factory=dict)
    failed: str | None = None

    def bound(self, ref: str, op: str, value: float, kind: str) -> None:
        cur = self.ops[ref]
        if cur.is_set:
            if not Condition(ref, op, value).holds({ref: cur.value}):  # type: ignore[arg-type]
                self.failed = f"{ref} {op} {value:g} fails ({ref} was set to {cur.value:g})"
            return
        v = value - cur.value
        strict_step = 1.0 if kind == "int" else 0.0
        if op in (">=", ">"):
            lo = (math.floor(v) + 1 if kind == "int" else v) if op == ">" else v
            self.lower[ref] = max(self.lower[ref], math.ceil(lo) if kind == "int" else lo)
        elif op in ("<=", "<"):
            hi = (math.ceil(v) - strict_step if kind == "int" else v) if op == "<" else v
            self.upper[ref] = min(self.upper[ref], math.floor(hi) if kind == "int" else hi)
        elif op == "==":
            self.lower[ref] = max(self.lower[ref], v)
            self.upper[ref] = min(self.upper[ref], v)
        else:
            self.excluded.setdefault(ref, set()).add(v)

    def key(self) -> tuple:
        return tuple(
            (r, self.lower[r], self.upper[r], tuple(sorted(self.excluded.get(r, ()))), self.ops[r])
            for r in sorted(self.ops)
        )


def _apply_letter(model: Model, walk: _Walk, letter: frozenset[str], ranges, kinds) -> None:
    for name in sorted(letter):
        before = (dict(walk.lower), dict(walk.upper))
        prop = model.proposition(name)
        for c in prop.requires:
            walk.bound(c.param, c.op, c.value, kinds[c.param])
        for e in prop.effects:
            cur = walk.ops[e.param]
            if e.op == "=":
                walk.ops[e.param] = GoalOp(True, e.value)
            else:
                walk.ops[e.param] = GoalOp(cur.is_set, cur.value + (e.value if e.op == "+=" else -e.value))
            lo, hi = ranges[e.param]
            walk.bound(e.param, ">=", lo, kinds[e.param])
            walk.bound(e.param, "<=", hi, kinds[e.param])
        empty = [r for r in walk.lower if walk.lower[r] > walk.upper[r]]
        if empty and walk.failed is None:
            r = empty[0]
            walk.failed = (
                f"no initial {r} in [{before[0][r]:g}, {before[1][r]:g}] lets proposition {name!r}"
                f" happen here (it would need {walk.lower[r]:g} ≤ {r} ≤ {walk.upper[r]:g})"
            )
            return


def _domain(
    ref: str, param: Param, walk: _Walk, samples: int, seed_parts: tuple, exact: bool, limit: int
) -> Domain:
    lo, hi = walk.lower[ref], walk.upper[ref]
    if lo > hi:
        return ()
    if param.kind == "int":
        return int_domain(lo, hi, walk.excluded.get(ref, ()), limit)
    if lo == hi or (samples <= 1 and not exact):
        return (float(lo),)
    if exact:
        return (float(lo), float(hi))
    drawn = rng_for(*seed_parts, ref).uniform(lo, hi, size=samples - 1)
    return tuple(sorted({float(lo), *(float(v) for v in drawn)}))


def target_executes(model: Model, seq: tuple[frozenset[str], ...]) -> bool:
    """Whether the target's initial state executes the events (the model's own semantics, declared ranges): a
    candidate ends at the target, which must lie in P(ω_f) of its path."""
    return model.executes(model.target.initial_dict(), [name for letter in seq for name in sorted(letter)])


def _letter_sequences(model: Model, dfa: DFA) -> list[tuple[tuple[int, ...], tuple[frozenset[str], ...]]]:
    per_step = model.environment.events_per_step
    n = len(dfa.atoms)
    count = sum(math.comb(n, k) for k in range(min(n, n if per_step is None else per_step) + 1))
    if count > LETTER_SEQUENCE_LIMIT:  # counted before a letter is built
        raise LimitExceeded(
            f"{n} propositions with events_per_step = {'any' if per_step is None else per_step} make"
            f" {count:,} letters, over the limit of {LETTER_SEQUENCE_LIMIT:,} (trace path, letter) sequences",
            "environment.events_per_step",
            "lower `events_per_step` in the environment block (1: one event per step), or declare fewer"
            " propositions",
        )
    letters = possible_letters(dfa.atoms, model.environment.events_per_step)
    out = []
    for tp in trace_paths(dfa, letters):
        for seq in product(*tp.letters):
            out.append((tp.nodes, seq))
            if len(out) > LETTER_SEQUENCE_LIMIT:
                limit = LETTER_SEQUENCE_LIMIT
                raise TaskSpaceError(
                    "limit", f"more than {limit} (trace path, letter) sequences; simplify the objective"
                )
    return out


def _subset(domain: tuple[float, ...], q: float, rng: np.random.Generator) -> tuple[float, ...]:
    """A seeded choice of k of the n values, in order: k = q·n rounded up or down at random (so E[k] = q·n),
    at least 1."""
    want = q * len(domain)
    k = max(1, int(want) + (1 if rng.random() < want - int(want) else 0))
    picked = rng.choice(len(domain), size=k, replace=False)
    return tuple(domain[i] for i in sorted(picked))


def build_instance(
    model: Model,
    dfa: DFA,
    seed: int = 0,
    fraction: bool = True,
    continuous: str = "sample",
    value_limit: int = VALUE_LIMIT,
    max_tasks: int | None = None,
) -> Instance:
    """The search instance of a checked model and its DFA (see the module docstring). continuous="exact" keeps
    each real parameter's feasible interval whole (the search then optimises it directly) instead of
    sampling. `max_tasks`: with `tasks_per_node` > 1, chains that give a path more source tasks than this are
    left out (no search could keep them)."""
    if continuous not in ("sample", "exact"):
        raise ValueError(f"continuous must be 'sample' or 'exact', not {continuous!r}")
    exact = continuous == "exact"
    ranges = search_ranges(model)
    cur = model.curriculum
    reals = [ref for ref in ranges if model.param(ref).kind == "real"]
    if reals and not exact and cur.samples_per_node > value_limit:  # before a value is drawn
        raise LimitExceeded(
            f"samples_per_node = {cur.samples_per_node:,} lists more values of {reals[0]} per task than the"
            f" value limit of {value_limit:,}",
            "curriculum.samples_per_node",
            "lower `samples_per_node`, raise the limit with `agclc compile --value-limit N`, or optimise the"
            " real parameters exactly with `--continuous exact`",
        )
    refs = sorted(ranges)
    kinds = {ref: model.param(ref).kind for ref in refs}
    target = model.target.initial_dict()
    slots: list[Slot] = []
    slot_index: dict[tuple, int] = {}
    paths: list[PathSpec] = []
    first_failure: str | None = None
    derived_goal: dict[str, float] | None = None
    target_failures: list[str] = []
    sequences = _letter_sequences(model, dfa)
    for nodes, seq in sequences:
        walk = _Walk({r: ranges[r][0] for r in refs}, {r: ranges[r][1] for r in refs})
        walk.ops = {r: GoalOp(False, 0.0) for r in refs}
        path_slots: list[int] = []
        for k, letter in enumerate(seq):
            _apply_letter(model, walk, letter, ranges, kinds)
            if walk.failed is not None or any(walk.lower[r] > walk.upper[r] for r in refs):
                break
            key = (nodes[k + 1], walk.key())
            if key not in slot_index:
                parts = ("slot", cur.seed, seed, key)
                domains = tuple(
                    _domain(r, model.param(r), walk, cur.samples_per_node, parts, exact, value_limit)
                    for r in refs
                )
                whole = tuple(
                    exact and kinds[r] == "real" and len(d) == 2 for r, d in zip(refs, domains, strict=True)
                )
                if any(not d for d in domains):
                    walk.failed = "no value is left for " + ", ".join(
                        r for r, d in zip(refs, domains, strict=True) if not d
                    )
                    break
                events = tuple("+".join(sorted(x)) for x in seq[: k + 1])
                slot_index[key] = len(slots)
                ops = tuple(walk.ops[r] for r in refs)
                slots.append(
                    Slot(nodes[k + 1], nodes[: k + 2], events, domains, ops, whole if any(whole) else ())
                )
            path_slots.append(slot_index[key])
        ok = walk.failed is None and all(walk.lower[r] <= walk.upper[r] for r in refs)
        ok = ok and len(path_slots) == len(seq)
        if not ok:
            if first_failure is None:
                where = nodes[len(path_slots) + 1]
                first_failure = f"node {where} along {' → '.join(map(str, nodes))}" + (
                    f": {walk.failed}" if walk.failed else ""
                )
            continue
        if not target_executes(model, seq):
            target_failures.append(" ".join("+".join(sorted(x)) for x in seq))
            continue
        if derived_goal is None:
            derived_goal = {r: walk.ops[r].apply(target[r]) for r in refs}
        paths.append(PathSpec(nodes, tuple("+".join(sorted(x)) for x in seq), tuple(path_slots)))
    if not sequences:
        raise TaskSpaceError("no_path", "no trace path reaches acceptance")
    if not paths and target_failures:
        raise TaskSpaceError(
            "target",
            f"the target's initial state executes no trace path (e.g. {target_failures[0]}),"
            " so no candidate can end at it",
        )
    if not paths:
        raise TaskSpaceError(
            "infeasible", f"no configuration within the ranges executes any trace path ({first_failure})"
        )
    goal = dict(derived_goal or {})
    if model.target.goal is not None:
        goal.update(dict(model.target.goal))
    if cur.tasks_per_node > 1:
        slots, paths = _chains(slots, paths, cur.tasks_per_node, max_tasks)
    if fraction and cur.candidates_fraction is not None and cur.candidates_fraction < 1.0:
        slots = _fraction(slots, paths, cur.candidates_fraction, cur.candidates_seed)
    from solver.cost import cost_terms

    costs = cost_terms(model)
    params = tuple(
        ParamSpec(
            r, kinds[r], ranges[r][0], ranges[r][1], float(target[r]), float(goal[r]), costs[r], cur.scale
        )
        for r in refs
    )

    def pattern(conditions) -> Pattern:
        return tuple((refs.index(c.param), c.op, float(c.value)) for c in conditions)

    return Instance(
        params,
        tuple(slots),
        tuple(paths),
        tuple(float(target[r]) for r in refs),
        tuple(float(goal[r]) for r in refs),
        tuple(sorted(dfa.accepting)),
        tuple(pattern(p) for p in cur.require),
        tuple(pattern(p) for p in cur.forbid),
        _steps(dfa),
    )


def _steps(dfa) -> tuple[int, ...]:
    """Each DFA node's fewest transitions from the initial node (`solver.total_cost.dfa_steps`), −1 where
    it is not reached."""
    from solver.total_cost import dfa_steps

    reached = dfa_steps(dfa.initial, ((e.src, e.dst) for e in dfa.edges))
    return tuple(reached.get(n, -1) for n in range(dfa.num_states))


def _chains(
    slots: list[Slot], paths: list[PathSpec], k: int, max_tasks: int | None
) -> tuple[list[Slot], list[PathSpec]]:
    """`tasks_per_node = k`: every trace path once per choice of chain lengths r_1 … r_n ∈ [1, k] for its
    nodes, node i taking copies 0 … r_i − 1 of its slot (copy c of a slot is one new slot, shared by every
    path that chains it that far). The trace paths themselves (every r_i = 1) keep their indices and come
    first, so the lowest-path-index tie-break prefers them; then, per trace path in order, its chains in
    lexicographic order of (r_1 … r_n). Chains with more than `max_tasks` source tasks are left out."""
    out_slots = list(slots)
    copies: dict[tuple[int, int], int] = {}

    def copy(s: int, c: int) -> int:
        if c == 0:
            return s
        if (s, c) not in copies:
            copies[(s, c)] = len(out_slots)
            out_slots.append(dataclasses.replace(slots[s], copy=c))
        return copies[(s, c)]

    chained: list[PathSpec] = []
    for p in paths:
        for lengths in product(range(1, k + 1), repeat=len(p.slots)):
            if all(r == 1 for r in lengths) or (max_tasks is not None and sum(lengths) > max_tasks):
                continue
            seq = tuple(copy(s, c) for s, r in zip(p.slots, lengths, strict=True) for c in range(r))
            chained.append(PathSpec(p.nodes, p.events, seq))
            if len(paths) + len(chained) > CHAIN_PATH_LIMIT:
                raise TaskSpaceError(
                    "chains",
                    f"tasks_per_node = {k} gives more than {CHAIN_PATH_LIMIT} paths (chain lengths per node"
                    " along every trace path)",
                )
    return out_slots, [*paths, *chained]


def with_chains(inst: Instance, k: int, max_tasks: int | None = None) -> Instance:
    """`inst` with chains of up to k slots per node along its paths (`_chains`); k = 1: `inst` itself."""
    if k == 1:
        return inst
    slots, paths = _chains(list(inst.slots), list(inst.paths), k, max_tasks)
    return dataclasses.replace(inst, slots=tuple(slots), paths=tuple(paths))


def _fraction(slots: list[Slot], paths: list[PathSpec], f: float, seed: int) -> list[Slot]:
    def listed(s: Slot) -> list[tuple[float, ...]]:  # continuous domains are kept whole
        return [d for j, d in enumerate(s.domains) if not (s.continuous and s.continuous[j])]

    free = max(sum(sum(len(d) > 1 for d in listed(slots[s])) for s in p.slots) for p in paths)
    if free == 0:
        return slots
    q = f ** (1.0 / free)
    out = []
    wide = next((s for s in slots if s.is_wide()), None)
    if wide is not None:  # a seeded subset of an unlisted range would list it
        j = next(j for j, d in enumerate(wide.domains) if isinstance(d, IntRange))
        raise LimitExceeded(
            f"`candidates = fraction` picks values one by one, and a parameter's range at DFA node"
            f" {wide.node} has {len(wide.domains[j]):,} values, over the value limit",
            "curriculum.candidates",
            "use `candidates = all`, or raise the limit with `agclc compile --value-limit N`",
        )
    for i, s in enumerate(slots):
        rng = rng_for("fraction", seed, i)
        kept = tuple(
            d if (s.continuous and s.continuous[j]) else _subset(d, q, rng) for j, d in enumerate(s.domains)
        )
        out.append(dataclasses.replace(s, domains=kept))
    return out
