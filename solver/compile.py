"""`compile`: a checked model → its DFA → the search instance → the selected curriculum → a Plan.

The curriculum kind comes from the model: `sequence` is the argmin of the mean jump over all candidates of all
trace paths; `graph` is the sub-DAG of at most `max_tasks` source tasks (default `DEFAULT_MAX_TASKS` = 6)
chosen by `solver.search.graph`; with `minimise = total` both are the least predicted total of the cost model
(`solver.total`); `auto` compiles both and chooses among them and the target alone (`solver.auto`).
Every user-facing failure becomes an `AgclError` whose diagnostic names the
cause and points at the part of the file responsible (codes E101–E107, warning W101; E107: a work limit,
`solver.instance.LimitExceeded`, refused before the work).

The steps are modules of their own: the checks before the search (`solver.checks`), the selection in vertex
ids (`solver.selection`), held to what the environment can build (`solver.cuts`), and the plan it makes
(`solver.assemble`); here they are run in order, with the warnings (`solver.compile_warnings`) and the
predictions.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path

from agcl_dsl.diagnostics import AgclError, Diagnostic
from agcl_dsl.ltlf.dfa import DFA
from agcl_dsl.model import Model
from agcl_dsl.plan import Plan
from solver import search
from solver.assemble import assemble_plan, selection_shape
from solver.buildability import CUT_LIMIT
from solver.checks import check_cost, check_patterns, check_scale
from solver.compile_warnings import cost_warning, noise_warning, tie_warning
from solver.cuts import select_buildable
from solver.errors import error_at
from solver.instance import VALUE_LIMIT, Config, Instance, LimitExceeded
from solver.milp import DEFAULT_BACKEND, TIME_LIMIT
from solver.milp import time_limit as solver_time_limit
from solver.selection import DEFAULT_MAX_TASKS, Selection, max_tasks_of, vertex_ids
from solver.similarity import Scorer
from solver.tasks import TaskSpaceError, build_instance
from solver.total_cost import CostModel, Prediction, Shape, shipped_model, with_predictions

__all__ = ["DEFAULT_MAX_TASKS", "Compiled", "build_dfa", "compile_model", "compile_path", "max_tasks_of"]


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


def build_dfa(model: Model) -> DFA:
    from agcl_dsl.ltlf.construct import StateLimitExceeded, to_dfa

    try:
        return model.dfa or to_dfa(model.objective, tuple(p.name for p in model.propositions))
    except StateLimitExceeded as e:
        raise error_at(model, "E101", str(e), "objective") from None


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
        raise error_at(model, "E101", str(e), "objective") from None
    except TaskSpaceError as e:
        if e.reason == "limit":
            raise error_at(model, "E101", str(e), "objective") from None
        if e.reason == "chains":
            raise error_at(
                model,
                "E101",
                str(e),
                "curriculum.tasks_per_node",
                "lower `tasks_per_node`, or set `max_tasks` (chains longer than it are not searched)",
            ) from None
        if e.reason == "target":
            raise error_at(
                model,
                "E103",
                f"infeasible target: {e}",
                "target",
                "the target's initial state must allow the events of some trace path",
            ) from None
        if e.reason == "no_path":
            raise error_at(
                model,
                "E102",
                "the objective has no accepting trace path the environment can produce",
                "objective",
                "with one event per step, no sequence of events satisfies it",
            ) from None
        raise error_at(
            model,
            "E103",
            f"infeasible task space: {e}",
            "oomdp",
            "widen the parameter ranges or relax the propositions' `requires`",
        ) from None
    check_patterns(model, inst)
    if inst.is_continuous():
        return inst, None
    return inst, full.num_candidates()


def _search_error(model: Model, inst: Instance, e: search.SearchError) -> AgclError:
    if e.reason == "eta":
        hint = "raise `eta`"
        if not (inst.is_continuous() or inst.is_wide()):
            from solver.dag import best_score

            least = best_score(inst, model.curriculum.jump)
            hint = f"the least mean jump of any candidate is {least:.6f}; η must be at least that"
        return error_at(model, "E104", f"η admits nothing: {e}", "curriculum.eta", hint)
    if e.reason == "infeasible":
        return error_at(model, "E103", f"infeasible task space: {e}", "oomdp")
    return error_at(model, "E105", f"contradictory curriculum constraints: {e}", e.setting)


@dataclass(frozen=True, slots=True)
class Searched:
    """A model's search: its DFA, the instance searched (less the tasks cut), |Ψ| before `candidates =
    fraction` (None: continuous), the scorer, the selection and the tasks cut."""

    dfa: DFA
    inst: Instance
    before: int | None
    scorer: Scorer
    sel: Selection
    cut: tuple[Config, ...]


@dataclass(frozen=True, slots=True)
class SearchOptions:
    """How a model is searched (`compile_model`'s arguments of the same names); `cost_model` None: the
    shipped one, where `minimise = total` needs one."""

    seed: int
    backend: str
    continuous: str
    value_limit: int
    cut_limit: int
    cost_model: CostModel | None = None


def _search(model: Model, opts: SearchOptions) -> Searched:
    """The DFA, the instance, the checks before the search and the buildable selection; AgclError for a
    user's mistake (LimitExceeded is the caller's)."""
    dfa = build_dfa(model)
    inst, before = _instance(model, dfa, opts.seed, opts.continuous, opts.value_limit)
    if model.curriculum.scale == "log":
        check_scale(model, inst)
    scorer = Scorer.of(inst, model.curriculum.jump)
    ids = vertex_ids(inst)
    if model.curriculum.minimise == "cost":
        check_cost(model, inst)
    try:
        cm = None
        if model.curriculum.minimise == "total":
            cm = opts.cost_model if opts.cost_model is not None else shipped_model()
        inst, sel, cut = select_buildable(inst, model, ids, opts.backend, opts.cut_limit, cm)
    except search.SearchError as e:
        raise _search_error(model, inst, e) from None
    return Searched(dfa, inst, before, scorer, sel, cut)


def _noise_changes_nothing(model: Model, noisy: Searched, opts: SearchOptions) -> bool:
    """Whether the noisy description selects the same tasks and edges as the declared ranges (W102): the
    noise-free search alone (under a time limit of its own, `TIME_LIMIT`), compared with the noisy one by
    the vertices' ids and initial states and the edges the plan would list."""
    try:
        with solver_time_limit(TIME_LIMIT):
            plain = _search(dataclasses.replace(model, noise=None), opts)
    except (LimitExceeded, AgclError):  # no noise-free selection (a mistake or a limit): no verdict
        return False
    return selection_shape(plain.inst, plain.sel) == selection_shape(noisy.inst, noisy.sel)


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
            opts = SearchOptions(seed, backend, continuous, value_limit, cut_limit, cost_model)
            c = _compile(model, opts, timed)
    except LimitExceeded as e:
        hints = (e.hint,) if e.hint else ()
        raise error_at(model, "E107", f"over a limit: {e}", e.setting, *hints) from None
    if not predict:
        return c
    cm = cost_model if cost_model is not None else shipped_model()
    prediction = cm.predict(Shape.of_plan(c.plan))
    verdict = cost_warning(model, prediction, cm)
    warnings = c.warnings + ((verdict,) if verdict is not None else ())
    plan = with_predictions(c.plan, prediction)  # when the training options use them
    return dataclasses.replace(c, plan=plan, prediction=prediction, cost_model=cm, warnings=warnings)


def _compile(model: Model, opts: SearchOptions, timed: bool) -> Compiled:
    start = time.perf_counter()
    found = _search(model, opts)
    dfa, inst, before, scorer, sel = found.dfa, found.inst, found.before, found.scorer, found.sel
    warnings: tuple[Diagnostic, ...] = ()
    if sel.tie and model.curriculum.jump == "paper":
        warnings = (tie_warning(model),)
    elapsed = time.perf_counter() - start
    plan = assemble_plan(model, dfa, inst, scorer, sel, opts.seed, before, elapsed if timed else None)
    if model.noise is not None and _noise_changes_nothing(model, found, opts):
        warnings += (noise_warning(model),)
    return Compiled(
        plan,
        model,
        dfa,
        inst,
        scorer,
        sel.chosen,
        sel.kept,
        sel.tie,
        before,
        warnings,
        found.cut,
        sel.slot_ids,
    )


def compile_path(path: str | Path, seed: int = 0, backend: str = DEFAULT_BACKEND) -> Plan:
    """Load, check and compile a `.agcl` file; raises AgclError on a user's mistake."""
    from agcl_dsl.frontend import load_model

    return compile_model(load_model(path), seed, backend).plan
