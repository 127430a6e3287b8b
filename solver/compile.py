"""`compile`: a checked model → its DFA → the search instance → the selected curriculum → a Plan.

The curriculum kind comes from the model: `sequence` is the argmin of the mean jump over all candidates of all
trace paths; `graph` is the sub-DAG of at most `max_tasks` source tasks (default `DEFAULT_MAX_TASKS` = 6)
chosen by `solver.search.graph`; with `minimise = total` both are the least predicted total of the cost model
(`solver.total`); `auto` compiles both and chooses among them and the target alone (`solver.auto`).
Every user-facing failure becomes an `AgclError` whose diagnostic names the
cause and points at the part of the file responsible (codes E101–E107, warning W101; E107: a work limit,
`solver.instance.LimitExceeded`, refused before the work).

Vertices: a source task's id is "n<DFA node>" ("n<node>_<k>" when one node has several slots), the target's is
"target". β of the edges into a vertex: ∝ 1/J; when some in-edges have J ≤ 0 (a zero or, with the signed paper
score, negative jump: the limit of 1/J is unbounded), those share β equally and the others get 0.
Stages: a vertex's stage is the length of the longest path to it from a vertex without in-edges; the target
alone forms the last stage.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path

from agcl_dsl.diagnostics import AgclError, Diagnostic
from agcl_dsl.ltlf.dfa import DFA
from agcl_dsl.model import Model
from agcl_dsl.plan import (
    PLAN_VERSION,
    Plan,
    PlanCurriculum,
    PlanEdge,
    PlanEnvironment,
    PlanProposition,
    PlanThreshold,
    PlanTraining,
    SolverInfo,
    Vertex,
    plan_classes,
)
from solver import search
from solver.buildability import CUT_LIMIT
from solver.instance import VALUE_LIMIT, Config, Instance, IntRange, LimitExceeded, Pattern
from solver.milp import DEFAULT_BACKEND, TIME_LIMIT
from solver.milp import time_limit as solver_time_limit
from solver.repair import with_repairs
from solver.similarity import Scorer
from solver.tasks import TaskSpaceError, build_instance
from solver.total_cost import CostModel, Prediction, Shape, shipped_model, with_predictions

DEFAULT_MAX_TASKS = 6
PRECHECK_LIMIT = 50_000  # configurations of one slot asked of the environment before the search
DIGITS = 12  # derived floats in the plan are rounded to this many decimals
OBSERVE_DFA_STATE = True  # the paper's product: the Q-network sees a one-hot of the DFA node (not a setting)


@dataclass(frozen=True, slots=True)
class Compiled:
    plan: Plan
    model: Model
    dfa: DFA
    instance: Instance
    scorer: Scorer
    chosen: dict[str, tuple[int | None, Config]]  # vertex id → (slot, configuration); target: (None, ())
    kept_paths: tuple[int, ...]
    tie: bool  # sequence: another candidate reaches the same least mean jump
    candidates_before_fraction: int | None  # None: continuous parameters (uncountably many candidates)
    warnings: tuple[Diagnostic, ...]
    cut: tuple[Config, ...] = ()  # source tasks the environment cannot build, excluded (forbid) and re-solved
    slot_ids: dict[int, str] = dataclasses.field(default_factory=dict)  # chosen slot → its vertex id
    prediction: Prediction | None = None  # the total-cost model's (solver.total_cost); None: no model applies
    cost_model: CostModel | None = None  # the model that made it


def _error(model: Model, code: str, message: str, key: str, *hints: str) -> AgclError:
    """A diagnostic at the part of the file `key` names; a setting of a section the file leaves out (a
    default: no `curriculum` section) is reported at the task's header, with a hint to declare it."""
    span = model.span(key)
    if span is None:
        section, _, setting = key.partition(".")
        span = model.span("task")
        head = f"curriculum {model.curriculum.kind}" if section == "curriculum" else section
        declare = f"{head} {{ {setting} = ...; }}" if setting else f"{head} {{ ... }}"
        hints += (f"the file has no `{section}` section, so its defaults apply; add `{declare}`",)
    return AgclError([Diagnostic(code, "error", message, span, tuple(hints))])


def build_dfa(model: Model) -> DFA:
    from agcl_dsl.ltlf.construct import StateLimitExceeded, to_dfa

    try:
        return model.dfa or to_dfa(model.objective, tuple(p.name for p in model.propositions))
    except StateLimitExceeded as e:
        raise _error(model, "E101", str(e), "objective") from None


def max_tasks_of(model: Model) -> int | None:
    """The bound on a curriculum's source tasks: `max_tasks`, for a graph `DEFAULT_MAX_TASKS` when unset."""
    cur = model.curriculum
    if cur.max_tasks is None and cur.kind == "graph":
        return DEFAULT_MAX_TASKS
    return cur.max_tasks


def _instance(
    model: Model, dfa: DFA, seed: int, continuous: str, value_limit: int = VALUE_LIMIT
) -> tuple[Instance, int | None]:
    """The instance and |Ψ| before `candidates = fraction` (None: continuous parameters, infinitely many)."""
    from agcl_dsl.ltlf.paths import PathLimitExceeded

    bound = max_tasks_of(model)
    try:
        inst = build_instance(model, dfa, seed, True, continuous, value_limit, max_tasks=bound)
        full = (
            inst
            if model.curriculum.candidates_fraction is None
            else build_instance(model, dfa, seed, False, continuous, value_limit, max_tasks=bound)
        )
    except PathLimitExceeded as e:
        raise _error(model, "E101", str(e), "objective") from None
    except TaskSpaceError as e:
        if e.reason == "limit":
            raise _error(model, "E101", str(e), "objective") from None
        if e.reason == "chains":
            raise _error(
                model,
                "E101",
                str(e),
                "curriculum.tasks_per_node",
                "lower `tasks_per_node`, or set `max_tasks` (chains longer than it are not searched)",
            ) from None
        if e.reason == "target":
            raise _error(
                model,
                "E103",
                f"infeasible target: {e}",
                "target",
                "the target's initial state must allow the events of some trace path",
            ) from None
        if e.reason == "no_path":
            raise _error(
                model,
                "E102",
                "the objective has no accepting trace path the environment can produce",
                "objective",
                "with one event per step, no sequence of events satisfies it",
            ) from None
        raise _error(
            model,
            "E103",
            f"infeasible task space: {e}",
            "oomdp",
            "widen the parameter ranges or relax the propositions' `requires`",
        ) from None
    if inst.is_continuous():
        mentioned = {c.param for p in (*model.curriculum.require, *model.curriculum.forbid) for c in p}
        real = sorted(r for r in mentioned if model.param(r).kind == "real")
        if real:
            raise _error(
                model,
                "E105",
                f"task patterns on {', '.join(real)} need sampled values, not exact optimisation",
                "curriculum",
                "drop --continuous exact, or the patterns on real parameters",
            )
        return inst, None
    return inst, full.num_candidates()


def _vertex_ids(inst: Instance) -> dict[int, str]:
    by_node: dict[int, list[int]] = {}
    for i, s in enumerate(inst.slots):
        if s.copy == 0:
            by_node.setdefault(s.node, []).append(i)
    ids = {}
    for node, slots in by_node.items():
        for k, s in enumerate(slots):
            ids[s] = f"n{node}" if len(slots) == 1 else f"n{node}_{k}"
    for p in inst.paths:  # copy c of a chain (tasks_per_node): its first task's id and "c<c>"
        first = -1
        for s in p.slots:
            if inst.slots[s].copy == 0:
                first = s
            else:
                ids[s] = f"{ids[first]}c{inst.slots[s].copy}"
    return ids


def _betas(jumps: list[float]) -> list[float]:
    zero = [j <= 0.0 for j in jumps]
    if any(zero):
        share = 1.0 / sum(zero)
        return [share if z else 0.0 for z in zero]
    inv = [1.0 / j for j in jumps]
    total = sum(inv)
    return [x / total for x in inv]


def _stages(ids: list[str], edges: list[tuple[str, str]]) -> tuple[tuple[str, ...], ...]:
    preds: dict[str, list[str]] = {v: [] for v in ids}
    for a, b in edges:
        preds[b].append(a)
    level: dict[str, int] = {}

    def depth(v: str) -> int:
        if v not in level:
            level[v] = 1 + max((depth(p) for p in preds[v]), default=-1)
        return level[v]

    for v in ids:
        depth(v)
    sources = [v for v in ids if v != "target"]
    layers = sorted({level[v] for v in sources})
    return (*(tuple(sorted(v for v in sources if level[v] == k)) for k in layers), ("target",))


def _r(x: float) -> float:
    return round(float(x), DIGITS) + 0.0


def _tie_warning(model: Model) -> Diagnostic:
    msg = "several curricula tie for the least mean jump; the lexicographically smallest was chosen"
    hints = (
        "the published jump score telescopes: all intermediate tasks of a path score the same",
        "use `jump = smooth` for a score that tells them apart",
    )
    return Diagnostic("W101", "warning", msg, model.span("curriculum.jump"), hints)


@dataclass(frozen=True, slots=True)
class Selection:
    """What the search chose, in vertex ids: tasks, edges, kept paths, and the solver's account."""

    chosen: dict[str, tuple[int | None, Config]]  # vertex id → (slot, configuration); the target: (None, ())
    edges: tuple[tuple[str, str], ...]
    kept: tuple[int, ...]
    objective: float
    status: str
    backend: str
    tie: bool
    slot_ids: dict[int, str] = dataclasses.field(default_factory=dict)  # chosen slot → its vertex id


def _chain_ids(inst: Instance, ids: dict[int, str], configs: dict[int, Config]) -> dict[int, str]:
    """The vertex id of every chosen slot: a chain copy (`tasks_per_node`) whose configuration equals the
    previous copy's is the same task, so it is that task's vertex (equal tasks are one vertex, as the paper
    merges them). A copy's only predecessor is the previous copy, so this never closes a cycle; without
    chains every slot keeps its own id."""
    out = {s: ids[s] for s in configs}
    for p in inst.paths:
        for a, b in zip(p.slots, p.slots[1:], strict=False):
            if b in configs and inst.slots[b].copy and configs[b] == configs[a]:
                out[b] = out[a]
    return out


def _path_edges(slot_ids: dict[int, str], slots: tuple[int, ...]) -> list[tuple[str, str]]:
    seq = [slot_ids[s] for s in slots] + ["target"]
    return [(a, b) for a, b in zip(seq, seq[1:], strict=False) if a != b]


def _select_sequence(inst: Instance, model: Model, ids: dict[int, str], backend: str) -> Selection:
    cur = model.curriculum
    res = search.sequence(inst, cur.jump, backend, cur.max_tasks, objective=cur.minimise, eta=cur.eta)
    slots = inst.paths[res.path].slots
    slot_ids = _chain_ids(inst, ids, dict(zip(slots, res.configs, strict=True)))
    chosen: dict[str, tuple[int | None, Config]] = {}
    for s, c in zip(slots, res.configs, strict=True):
        chosen.setdefault(slot_ids[s], (s, c))
    chosen["target"] = (None, ())
    edges = tuple(_path_edges(slot_ids, slots))
    return Selection(chosen, edges, (res.path,), res.score, res.status, res.backend, res.tie, slot_ids)


def _total_result(inst: Instance, model: Model, cm: CostModel) -> search.GraphResult:
    """`minimise = total` (solver.total): a sequence is the one-path case of the same search."""
    from solver.total import NoModel, TotalQuery, best_total

    cur = model.curriculum
    k = max_tasks_of(model)
    seq = cur.kind == "sequence"
    bound = k if k is not None else max(1, len(inst.slots))
    try:
        got = best_total(
            TotalQuery(
                inst,
                Scorer.of(inst, cur.jump),
                cm,
                model.environment.id,
                cur.eta,
                bound,
                None if seq else cur.min_tasks,
                1 if seq else None,
            )
        )
    except NoModel as e:
        raise _error(
            model,
            "E105",
            f"`minimise = total` needs a cost model that predicts these tasks: {e}",
            "curriculum.minimise",
            "use `minimise = jump`, or a model for this environment (`--cost-model FILE`)",
        ) from None
    if got is None:
        raise search.SearchError(
            "eta", f"no candidate has a mean jump ≤ η = {cur.eta} within the task limits"
        )
    total = sum(got.means.values())
    return search.GraphResult(got.kept, got.configs, got.means, total, "branch-and-bound", "optimal")


def _select_graph(
    inst: Instance, model: Model, ids: dict[int, str], backend: str, cm: CostModel | None = None
) -> Selection:
    cur = model.curriculum
    k = max_tasks_of(model)
    if cur.minimise == "total":
        assert cm is not None
        res = _total_result(inst, model, cm)
    else:
        assert k is not None
        res = search.graph(inst, cur.jump, cur.eta, k, cur.min_tasks, backend, objective=cur.minimise)
    slot_ids = _chain_ids(inst, ids, res.configs)
    edges: set[tuple[str, str]] = set()
    for i in res.kept:
        edges.update(_path_edges(slot_ids, inst.paths[i].slots))
    chosen: dict[str, tuple[int | None, Config]] = {
        ids[s]: (s, res.configs[s])
        for s in sorted(res.configs, key=lambda s: ids[s])
        if slot_ids[s] == ids[s]
    }
    chosen["target"] = (None, ())
    # the paper score telescopes: a kept path's mean depends on its first task only, the others are free
    free = [inst.slots[s] for i in res.kept for s in inst.paths[i].slots[1:]]
    tie = (
        cur.jump == "paper"
        and cur.minimise != "total"
        and any(s.is_continuous() or s.size() > 1 for s in free)
    )
    return Selection(
        chosen, tuple(sorted(edges)), res.kept, res.objective, res.status, res.backend, tie, slot_ids
    )


def _search_error(model: Model, inst: Instance, e: search.SearchError) -> AgclError:
    if e.reason == "eta":
        hint = "raise `eta`"
        if not (inst.is_continuous() or inst.is_wide()):
            from solver.dag import best_score

            least = best_score(inst, model.curriculum.jump)
            hint = f"the least mean jump of any candidate is {least:.6f}; η must be at least that"
        return _error(model, "E104", f"η admits nothing: {e}", "curriculum.eta", hint)
    if e.reason == "infeasible":
        return _error(model, "E103", f"infeasible task space: {e}", "oomdp")
    return _error(model, "E105", f"contradictory curriculum constraints: {e}", e.setting)


def _exact(config: Config) -> Pattern:
    return tuple((j, "==", v) for j, v in enumerate(config))


def _buildable_paths(inst: Instance, model: Model) -> Instance:
    """The instance less the trace paths through a slot none of whose tasks the environment can build
    (exact: the lazy cuts would forbid every one of them). Only slots of at most `PRECHECK_LIMIT`
    configurations are asked, each until one buildable task is found; E103 when no path is left."""
    from solver.buildability import has_build_rule, unrealisable

    if not has_build_rule(model):  # the catalogue states which tasks it builds, or it builds every one
        return inst
    refs = [p.ref for p in inst.params]
    dead: dict[int, str] = {}
    for i, s in enumerate(inst.slots):
        if s.is_continuous() or s.size() > PRECHECK_LIMIT:
            continue
        why = None
        for c in s.configs():
            why = unrealisable(model, dict(zip(refs, c, strict=True)))
            if why is None:
                break
        if why is not None:
            dead[i] = why
    if not dead:
        return inst
    paths = tuple(p for p in inst.paths if not dead.keys() & set(p.slots))
    if not paths:
        slot = min(dead)
        raise _error(
            model,
            "E103",
            f"infeasible task space: the environment can build no task at DFA node {inst.slots[slot].node}"
            f" (all {inst.slots[slot].size():,} of its configurations are refused, e.g. {dead[slot]}),"
            " and every trace path passes such a node",
            "oomdp",
            "widen the ranges (e.g. larger worlds) so the tasks' objects fit",
        )
    return dataclasses.replace(inst, paths=paths)


def _select_buildable(
    inst: Instance,
    model: Model,
    ids: dict[int, str],
    backend: str,
    cut_limit: int = CUT_LIMIT,
    cm: CostModel | None = None,
) -> tuple[Instance, Selection, tuple[Config, ...]]:
    """Select, then ask the environment to build every chosen source task
    (`solver.buildability.unrealisable`); each one it cannot build becomes a forbid pattern matching exactly
    that configuration and the search runs again (lazy cuts: exact, since the optimum over the remaining
    tasks is what the last search returns)."""
    from solver.buildability import unrealisable

    if model.curriculum.minimise == "total":

        def select(inst: Instance, model: Model, ids: dict[int, str], backend: str) -> Selection:
            return _select_graph(inst, model, ids, backend, cm)

    else:
        select = _select_sequence if model.curriculum.kind == "sequence" else _select_graph
    refs = [p.ref for p in inst.params]
    inst = _buildable_paths(inst, model)
    cut: list[Config] = []
    while True:
        sel = select(inst, model, ids, backend)
        bad = sorted(
            {
                c
                for s, c in sel.chosen.values()
                if s is not None and unrealisable(model, dict(zip(refs, c, strict=True)))
            }
        )
        if not bad:
            return inst, sel, tuple(cut)
        cut += bad
        if len(cut) > cut_limit:  # counted before the next search
            why = unrealisable(model, dict(zip(refs, bad[0], strict=True)))
            raise _error(
                model,
                "E103",
                f"infeasible task space: more than {cut_limit} chosen source tasks cannot be built ({why})",
                "oomdp",
                "narrow the ranges (or the noise) so small worlds do not hold more objects than they fit",
                f"or raise the limit of {cut_limit} excluded tasks with `agclc compile --cut-limit N`"
                " (each costs a search)",
            )
        inst = dataclasses.replace(inst, forbid=inst.forbid + tuple(_exact(c) for c in bad))


def _check_cost(model: Model, inst: Instance) -> None:
    from solver.cost import has_cost

    if not has_cost(inst.params):
        raise _error(
            model,
            "E105",
            f"`minimise = cost` needs a cost model; {model.environment.id} has none (solver/cost.py)",
            "curriculum.minimise",
            "use `minimise = jump`",
        )
    if inst.is_continuous():
        raise _error(
            model,
            "E105",
            "`minimise = cost` needs sampled values, not exact optimisation of real parameters",
            "curriculum.minimise",
            "drop --continuous exact",
        )


def _lowest_scored(inst: Instance, j: int) -> tuple[float, str]:
    """The least value parameter j's score is taken at, and what takes it: its search range, the target's
    initial and goal values, and each source task's goal values (a slot's set value or its least initial
    value plus its shift, which an effect such as `-= 1` can take below the range)."""
    p = inst.params[j]
    found = [
        (p.lo, f"the low end of its range [{p.lo:g}, {p.hi:g}]"),
        (p.target, "the target's initial value"),
        (p.goal_target, "the target's goal value"),
    ]
    for slot in inst.slots:
        op = slot.goal[j]
        low = op.value if op.is_set else slot.domains[j][0] + op.value
        found.append((low, f"the goal state of a source task at DFA node {slot.node}"))
    return min(found, key=lambda f: f[0])


def _check_scale(model: Model, inst: Instance) -> None:
    """`scale = log` scores log(1 + v): every value it scores must be ≥ 0 (a ratio of two sizes or counts;
    a quantity that can be negative has none), and it is affine on no interval, so every value is listed."""
    for j, p in enumerate(inst.params):
        low, what = _lowest_scored(inst, j)
        if low < 0:
            raise _error(
                model,
                "E105",
                f"`scale = log` needs values ≥ 0 (it scores log(1 + v)); {p.ref} takes {low:g} ({what})",
                "curriculum.scale",
                "use `scale = linear` (the default) for a model whose parameters can be negative",
            )
    if inst.is_continuous():
        raise _error(
            model,
            "E105",
            "`scale = log` needs sampled values, not exact optimisation of real parameters",
            "curriculum.scale",
            "drop --continuous exact",
        )
    if inst.is_wide():
        wide = next(
            (p.ref, len(d))
            for s in inst.slots
            for p, d in zip(inst.params, s.domains, strict=True)
            if isinstance(d, IntRange)
        )
        raise _error(
            model,
            "E107",
            f"`scale = log` lists every value, and {wide[0]}'s integer range of {wide[1]:,} values is over"
            " the value limit",
            "curriculum.scale",
            "narrow the range, or raise the limit with `agclc compile --value-limit N`",
        )


def _noise_warning(
    model: Model,
    plan: Plan,
    seed: int,
    backend: str,
    continuous: str,
    value_limit: int,
    cut_limit: int,
    cost_model: CostModel | None = None,
) -> Diagnostic | None:
    """W102 when the noisy description selects the same tasks and edges as the declared ranges."""
    try:
        plain = compile_model(
            dataclasses.replace(model, noise=None),
            seed,
            backend,
            False,
            continuous,
            value_limit,
            cut_limit,
            cost_model=cost_model,
            predict=False,
        )
    except AgclError:
        return None

    def shape(p: Plan) -> tuple:
        cur = p.curriculum
        return tuple((v.id, v.initial) for v in cur.vertices), tuple((e.src, e.dst) for e in cur.edges)

    if shape(plain.plan) != shape(plan):
        return None
    n = model.noise
    assert n is not None
    sigma = f"range / {1 / n.sigma:g}" if n.relative and n.sigma > 0 else f"{n.sigma:g}"
    return Diagnostic(
        "W102",
        "warning",
        f"the noise (sigma = {sigma}, seed = {n.seed}) leaves the plan unchanged: the noisy ranges select the"
        " same tasks as the declared ones",
        model.span("noise"),
        ("raise sigma or change the noise seed for a description that differs", "or drop the noise"),
    )


def compile_model(
    model: Model,
    seed: int = 0,
    backend: str = DEFAULT_BACKEND,
    timed: bool = False,
    continuous: str = "sample",
    value_limit: int = VALUE_LIMIT,
    cut_limit: int = CUT_LIMIT,
    time_limit: float = TIME_LIMIT,
    *,
    cost_model: CostModel | None = None,
    predict: bool = True,
) -> Compiled:
    """Compile a checked model; raises AgclError for a user's mistake (nothing is written here). A limit
    (`value_limit`, `cut_limit`, the work limits of `solver.instance`) is E107 or E103, before the work;
    the solver's time over all of the search's solves is held to `time_limit` seconds (E107 past it).
    With `predict`, the total-cost model (`cost_model`, else the shipped one) predicts the curriculum's cost
    (`Compiled.prediction`) and W103 warns when it is not below the target alone's; the plan is the same
    bytes either way."""
    if model.curriculum.kind == "auto":  # the cheapest predicted strategy (solver.auto)
        from solver.auto import compile_auto

        cm = cost_model if cost_model is not None else shipped_model()

        def compile_kind(m: Model) -> Compiled:
            args = (seed, backend, timed, continuous, value_limit, cut_limit, time_limit)
            return compile_model(m, *args, cost_model=cm, predict=True)

        return compile_auto(model, cm, compile_kind)
    try:
        with solver_time_limit(time_limit):
            c = _compile(model, seed, backend, timed, continuous, value_limit, cut_limit, cost_model)
    except LimitExceeded as e:
        hints = (e.hint,) if e.hint else ()
        raise _error(model, "E107", f"over a limit: {e}", e.setting, *hints) from None
    if not predict:
        return c
    cm = cost_model if cost_model is not None else shipped_model()
    prediction = cm.predict(Shape.of_plan(c.plan))
    verdict = _cost_warning(model, prediction, cm)
    warnings = c.warnings + ((verdict,) if verdict is not None else ())
    plan = with_predictions(c.plan, prediction)  # when the training options use them
    return dataclasses.replace(c, plan=plan, prediction=prediction, cost_model=cm, warnings=warnings)


# what the target-only baselines of `agcl bench` are, for W103's hint
METHOD_WORDS = {
    "gsrs": "reward shaping",
    "qrm": "reward machines",
    "teacher-student": "a teacher over the plan's tasks",
    "self-play": "asymmetric self-play",
}


def _fitted_on(cm: CostModel) -> str:
    runs = cm.fit.get("runs") or {}
    tasks = sorted({k.split("/")[0] for k in runs})
    n = sum(runs.values())
    if not runs:
        return "a model whose fit data are not recorded"
    return f"{n} runs of {len(tasks)} task{'s' * (len(tasks) != 1)} ({', '.join(tasks)})"


def _cost_warning(model: Model, p: Prediction | None, cm: CostModel) -> Diagnostic | None:
    """W103 when the curriculum's predicted total (median) is not below the target alone's."""
    if p is None or not p.costs_more:
        return None
    assert p.sources is not None
    msg = (
        f"the curriculum is predicted to cost more than training the target alone: {p.total.median:,.0f}"
        f" interactions (sources {p.sources.median:,.0f}, target after transfer {p.target.median:,.0f})"
        f" against {p.alone.median:,.0f} from scratch (medians of the cost model)"
    )
    cheaper = [
        f"{m}{f' ({METHOD_WORDS[m]})' if m in METHOD_WORDS else ''} {q.median:,.0f}"
        for m, q in p.methods
        if q.median < p.total.median
    ]
    hints = ["training the target alone (`agcl run plan.json --scratch`) is predicted cheaper"]
    if cheaper:
        hints.append(f"so are these target-only methods (`agcl bench`): {', '.join(cheaper)}")
    hints.append(
        f"the cost model was fitted on {_fitted_on(cm)}; `--explain` prints each prediction with its"
        " uncertainty, `agclc calibrate RUN_DIR... -o FILE` refits it and `--cost-model FILE` uses that"
    )
    span = model.span("curriculum") or model.span("task")
    return Diagnostic("W103", "warning", msg, span, tuple(hints))


def _compile(
    model: Model,
    seed: int,
    backend: str,
    timed: bool,
    continuous: str,
    value_limit: int,
    cut_limit: int,
    cost_model: CostModel | None = None,
) -> Compiled:
    start = time.perf_counter()
    dfa = build_dfa(model)
    inst, before = _instance(model, dfa, seed, continuous, value_limit)
    if model.curriculum.scale == "log":
        _check_scale(model, inst)
    scorer = Scorer.of(inst, model.curriculum.jump)
    ids = _vertex_ids(inst)
    if model.curriculum.minimise == "cost":
        _check_cost(model, inst)
    try:
        cm = None
        if model.curriculum.minimise == "total":
            cm = cost_model if cost_model is not None else shipped_model()
        inst, sel, cut = _select_buildable(inst, model, ids, backend, cut_limit, cm)
    except search.SearchError as e:
        raise _search_error(model, inst, e) from None
    warnings: tuple[Diagnostic, ...] = ()
    if sel.tie and model.curriculum.jump == "paper":
        warnings = (_tie_warning(model),)
    elapsed = time.perf_counter() - start
    plan = _plan(model, dfa, inst, scorer, sel, seed, before, elapsed if timed else None)
    if model.noise is not None:
        unchanged = _noise_warning(model, plan, seed, backend, continuous, value_limit, cut_limit, cost_model)
        warnings += (unchanged,) if unchanged is not None else ()
    return Compiled(
        plan, model, dfa, inst, scorer, sel.chosen, sel.kept, sel.tie, before, warnings, cut, sel.slot_ids
    )


def _plan(
    model: Model,
    dfa: DFA,
    inst: Instance,
    scorer: Scorer,
    sel: Selection,
    seed: int,
    before: int | None,
    time_s: float | None,
) -> Plan:
    chosen, kept = sel.chosen, sel.kept
    refs = [p.ref for p in inst.params]
    first_path = inst.paths[kept[0]].nodes
    vertices = []
    scores = {}
    for vid, (slot, config) in chosen.items():
        scores[vid] = scorer.scores(slot, config)
        sim_t, sim_g = scorer.point(slot, config)
        if slot is None:
            initial, goal = inst.target_initial, inst.target_goal
            node, accepting, path = first_path[-1], tuple(sorted(dfa.accepting)), first_path
        else:
            s = inst.slots[slot]
            initial, goal = config, s.goal_of(config)
            node, accepting, path = s.node, (s.node,), s.prefix
        vertices.append(
            Vertex(
                id=vid,
                initial=tuple((r, _r(v)) for r, v in zip(refs, initial, strict=True)),
                goal=tuple((r, _r(v)) for r, v in zip(refs, goal, strict=True)),
                dfa_node=node,
                accepting=accepting,
                path=tuple(path),
                sim_t=_r(sim_t),
                sim_g=_r(sim_g),
                is_target=slot is None,
            )
        )
    into: dict[str, list[tuple[str, float]]] = {}
    for a, b in sel.edges:
        into.setdefault(b, []).append((a, scorer.jump_between(scores[a], scores[b])))
    edges = []
    for b in sorted(into):
        srcs = sorted(into[b])
        for (a, j), beta in zip(srcs, _betas([j for _, j in srcs]), strict=True):
            edges.append(PlanEdge(a, b, _r(j), _r(beta)))
    # renormalise rounded β so they still sum to 1 exactly enough
    vertices = with_repairs(model, inst, chosen, edges, vertices, DIGITS)  # when the options ask for them
    stages = _stages([v.id for v in vertices], [(e.src, e.dst) for e in edges])
    order = {vid: k for k, stage in enumerate(stages) for vid in stage}
    vertices.sort(key=lambda v: (order[v.id], v.id))
    edges.sort(key=lambda e: (order[e.dst], e.dst, e.src))
    cur = model.curriculum
    return Plan(
        version=PLAN_VERSION,
        task_name=model.name,
        description=model.description,
        source_file=model.source_file,
        source_sha256=model.source_sha256,
        seed=seed,
        objective=_objective_text(model),
        classes=plan_classes(model),
        propositions=tuple(PlanProposition(p.name, p.event) for p in model.propositions),
        dfa=dfa,
        environment=PlanEnvironment(
            model.environment.id, model.environment.settings, model.environment.events_per_step
        ),
        observe_dfa_state=OBSERVE_DFA_STATE,
        curriculum=PlanCurriculum(
            cur.kind,
            cur.jump,
            cur.eta,
            tuple(vertices),
            tuple(edges),
            stages,
            cur.scale,  # type: ignore[arg-type]
        ),
        training=_training(model),
        solver=SolverInfo(
            sel.backend,
            sel.status,
            _r(sel.objective),
            "inf" if before is None else str(inst.num_candidates()),
            "0" if before is None else str(before - inst.num_candidates()),
            None if time_s is None else round(time_s, 6),
        ),
    )


def _objective_text(model: Model) -> str:
    from agcl_dsl.printer import format_formula

    return format_formula(model.objective)


def _training(model: Model) -> PlanTraining:
    t = model.training

    def th(x) -> PlanThreshold:
        return PlanThreshold(x.metric, float(x.value), int(x.window))

    return PlanTraining(
        t.algorithm,
        th(t.threshold),
        th(t.source_threshold),
        t.budget,
        t.source_budget,
        t.seeds,
        t.options,
        t.shaping,  # type: ignore[arg-type]
    )


def compile_path(path: str | Path, seed: int = 0, backend: str = DEFAULT_BACKEND) -> Plan:
    """Load, check and compile a `.agcl` file; raises AgclError on a user's mistake."""
    from agcl_dsl.frontend import load_model

    return compile_model(load_model(path), seed, backend).plan
