"""`curriculum auto`: the strategy of least predicted total interactions among none (the target alone),
sequence and graph, each with or without DFA shaping, by the cost model (`solver.total_cost`).

The candidates: the sequence and the graph curricula of the model's settings, selected with `minimise = total`
unless the block sets `minimise` (`solver.total`), and "none", the target alone. Each is predicted without
shaping (the model's total; the target alone: its scratch part) and with `shaping = dfa_distance`:
- the target alone with shaping is the fitted GSRS baseline (log I = log I₀ + δ_gsrs, `methods["gsrs"]`);
- a shaped curriculum is predicted as its sources unshaped plus the target alone with shaping: the case that
  has been measured (28×28, seeds 0–2: with every task given its own DFA potential, the target's count
  equalled GSRS's exactly on every seed, after 57–61k of sources). No run of a shaped curriculum is in the
  fit, and what shaping does to a source or to a target that inherits a learned source is not measured, so
  the model credits shaping to the target alone, as measured. Under it a shaped curriculum costs more than
  the target alone with shaping, by its sources, and is never chosen over it.
When the model has no GSRS part, or the training block sets `shaping`, only that shaping is weighed.
The choice is the least predicted *mean* (the expectation the selection minimises; the median and the
16th–84th percentile band are recorded too); exact ties go to the earlier of none, sequence, graph and of
unshaped, shaped. plan.json records every candidate (`Plan.auto`) and the chosen plan carries
`training.shaping`; "none" is a sequence whose only task is the target. W104 says when no curriculum is
predicted to beat the target alone, with both predictions. A strategy that cannot be compiled (η admits
nothing, ...) is recorded as unavailable; when neither curriculum compiles, the first error is raised.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

from agcl_dsl.diagnostics import AgclError, Diagnostic
from agcl_dsl.model import Model
from agcl_dsl.plan import PlanAuto, PlanCurriculum, PlanStrategy, SolverInfo
from solver.total_cost import SHAPING_METHOD, CostModel, LogNormal, Prediction, Shape, lognormal_sum

STRATEGIES = ("none", "sequence", "graph")
SHAPINGS = ("none", "dfa_distance")
DIGITS = 6  # interactions in plan.auto are rounded to this many decimals


@dataclasses.dataclass(frozen=True, slots=True)
class Candidate:
    strategy: str
    shaping: str
    sources: int
    total: LogNormal


def shaped(cm: CostModel, shape: Shape, sources: list[LogNormal]) -> LogNormal | None:
    """The shaped total of a curriculum whose sources are predicted `sources` unshaped: those plus the target
    alone with shaping (module docstring); None without a GSRS part."""
    gsrs = cm.method(SHAPING_METHOD, shape)
    return None if gsrs is None else lognormal_sum([*sources, gsrs])


def candidates_of(
    cm: CostModel, shape: Shape, curricula: dict[str, Prediction], shapings: tuple[str, ...]
) -> list[Candidate]:
    """Every strategy's predicted total, in the order of the tie-break."""
    alone = cm.alone(shape)
    gsrs = cm.method(SHAPING_METHOD, shape)
    out = []
    for strategy in STRATEGIES:
        for shaping in shapings:
            if strategy == "none":
                total = alone if shaping == "none" else gsrs
                n = 0
            elif strategy in curricula:
                p = curricula[strategy]
                total = p.total if shaping == "none" else shaped(cm, shape, [q for _, q in p.tasks])
                n = len(p.tasks)
            else:
                continue
            if total is not None:
                out.append(Candidate(strategy, shaping, n, total))
    return out


def _r(x: float) -> float:
    return round(float(x), DIGITS) + 0.0


def _band(q: LogNormal) -> str:
    return f"mean {q.mean:,.0f}, median {q.median:,.0f} [{q.low:,.0f} – {q.high:,.0f}]"


def _name(c: Candidate) -> str:
    s = "the target alone" if c.strategy == "none" else f"the {c.strategy} curriculum"
    return s + (" with DFA shaping" if c.shaping != "none" else "")


def record(chosen: Candidate, cands: list[Candidate], unavailable: dict[str, str]) -> PlanAuto:
    ranked = sorted(cands, key=lambda c: c.total.mean)
    others = [c for c in ranked if c is not chosen]
    reason = f"least predicted mean total interactions: {_name(chosen)}, {_band(chosen.total)}"
    if others:
        nxt = others[0]
        reason += f"; next {_name(nxt)}, {_band(nxt.total)}"
    return PlanAuto(
        chosen.strategy,  # type: ignore[arg-type]
        chosen.shaping,  # type: ignore[arg-type]
        reason,
        tuple(
            PlanStrategy(
                c.strategy,  # type: ignore[arg-type]
                c.shaping,  # type: ignore[arg-type]
                c.sources,
                _r(c.total.mean),
                _r(c.total.median),
                _r(c.total.low),
                _r(c.total.high),
            )
            for c in ranked
        ),
        tuple(sorted(unavailable.items())),
    )


def verdict(model: Model, cands: list[Candidate]) -> Diagnostic | None:
    """W104 when no curriculum (with or without shaping) is predicted below the target alone's best."""
    alone = [c for c in cands if c.strategy == "none"]
    cur = [c for c in cands if c.strategy != "none"]
    if not alone:
        return None
    best_alone = min(alone, key=lambda c: c.total.mean)
    if cur and min(c.total.mean for c in cur) < best_alone.total.mean:
        return None
    lines = "; ".join(f"{_name(c)}: {_band(c.total)}" for c in sorted(cands, key=lambda c: c.total.mean))
    msg = f"no curriculum is predicted to beat training the target alone: {lines} (interactions, cost model)"
    hints = (
        "`curriculum auto` therefore plans the target alone"
        + (" with DFA shaping" if best_alone.shaping != "none" else ""),
        "`--explain` prints every prediction; `agclc calibrate RUN_DIR... -o FILE` refits the model and"
        " `--cost-model FILE` uses it",
    )
    return Diagnostic("W104", "warning", msg, model.span("curriculum") or model.span("task"), hints)


def _written(model: Model, key: str) -> bool:
    """Whether the file writes the setting `key` (not a default)."""
    return any(k == key for k, _ in model.spans)


def compile_auto(model: Model, cm: CostModel, compile_kind: Callable):
    """The chosen strategy's `Compiled` (solver.compile), its plan carrying `auto` and `training.shaping`.
    `compile_kind(model)` compiles a model of kind sequence or graph with predictions by `cm`."""
    from solver.compile import Compiled

    cur = model.curriculum
    minimise = cur.minimise if _written(model, "curriculum.minimise") else "total"
    compiled: dict[str, Compiled] = {}
    unavailable: dict[str, str] = {}
    errors: list[AgclError] = []
    for kind in ("sequence", "graph"):
        mk = dataclasses.replace(model, curriculum=dataclasses.replace(cur, kind=kind, minimise=minimise))
        try:
            compiled[kind] = compile_kind(mk)
        except AgclError as e:
            errors.append(e)
            unavailable[kind] = e.diagnostics[0].message if e.diagnostics else str(e)
    no_model = AgclError(
        [
            Diagnostic(
                "E105",
                "error",
                f"`curriculum auto` needs a cost model that predicts these tasks; the cost model is for"
                f" {cm.environment}, not {model.environment.id}",
                model.span("curriculum") or model.span("task"),
                (
                    "use `curriculum graph` or `curriculum sequence`",
                    "or `--cost-model FILE` for this environment",
                ),
            )
        ]
    )
    if not compiled:
        if minimise == "total" and all(d.code == "E105" for e in errors for d in e.diagnostics):
            raise no_model
        raise errors[0]
    base = compiled.get("sequence") or compiled["graph"]
    shape = Shape.of_plan(base.plan)
    preds = {k: c.prediction for k, c in compiled.items() if c.prediction is not None}
    if len(preds) != len(compiled) or cm.alone(shape) is None:
        raise no_model
    explicit = _written(model, "training.shaping")
    shapings = (model.training.shaping,) if explicit else SHAPINGS
    cands = candidates_of(cm, shape, preds, shapings)
    chosen = min(cands, key=lambda c: c.total.mean)  # min keeps the first of equal means
    auto = record(chosen, cands, unavailable)
    c = _alone(base) if chosen.strategy == "none" else compiled[chosen.strategy]
    plan = c.plan
    plan = dataclasses.replace(
        plan,
        training=dataclasses.replace(plan.training, shaping=chosen.shaping),  # type: ignore[arg-type]
        auto=auto,
    )
    warnings = tuple(w for w in c.warnings if w.code != "W103")
    w = verdict(model, cands)
    return dataclasses.replace(c, plan=plan, warnings=warnings + ((w,) if w is not None else ()))


def _alone(c):
    """`c` reduced to the target alone: one vertex, no edges, a sequence of no source tasks."""
    plan = c.plan
    target = plan.curriculum.vertex("target")
    cur = PlanCurriculum(
        "sequence",
        plan.curriculum.jump,
        plan.curriculum.eta,
        (target,),
        (),
        (("target",),),
        plan.curriculum.scale,
    )
    sv = plan.solver
    solver = SolverInfo("auto", "optimal", 0.0, sv.candidates, sv.pruned, sv.time_s)
    model = dataclasses.replace(c.model, curriculum=dataclasses.replace(c.model.curriculum, kind="sequence"))
    return dataclasses.replace(
        c,
        plan=dataclasses.replace(plan, curriculum=cur, solver=solver),
        model=model,
        chosen={"target": (None, ())},
        kept_paths=(),
        tie=False,
        slot_ids={},
        prediction=c.cost_model.predict(Shape.of_plan(dataclasses.replace(plan, curriculum=cur)))
        if c.cost_model is not None
        else None,
    )
