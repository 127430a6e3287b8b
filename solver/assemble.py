"""A selection → the Plan: each vertex's states, scores and DFA node, each edge's jump and β, the stages, and
the model's training settings and the solver's account.

β of the edges into a vertex: ∝ 1/J; when some in-edges have J ≤ 0 (a zero or, with the signed paper
score, negative jump: the limit of 1/J is unbounded), those share β equally and the others get 0.
Stages: a vertex's stage is the length of the longest path to it from a vertex without in-edges; the target
alone forms the last stage. Derived floats are rounded to `DIGITS` decimals.
"""

from __future__ import annotations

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
from solver.instance import Config, Instance
from solver.repair import with_repairs
from solver.selection import Selection
from solver.similarity import Scorer

DIGITS = 12  # derived floats in the plan are rounded to this many decimals
OBSERVE_DFA_STATE = True  # the paper's product: the Q-network sees a one-hot of the DFA node (not a setting)


def betas(jumps: list[float]) -> list[float]:
    zero = [j <= 0.0 for j in jumps]
    if any(zero):
        share = 1.0 / sum(zero)
        return [share if z else 0.0 for z in zero]
    inv = [1.0 / j for j in jumps]
    total = sum(inv)
    return [x / total for x in inv]


def stages_of(ids: list[str], edges: list[tuple[str, str]]) -> tuple[tuple[str, ...], ...]:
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


def _state(refs: list[str], values: Config) -> tuple[tuple[str, float], ...]:
    return tuple((r, _r(v)) for r, v in zip(refs, values, strict=True))


def _order(
    ids: list[str], edges: list[tuple[str, str]]
) -> tuple[tuple[tuple[str, ...], ...], dict[str, int]]:
    """The stages and each vertex's stage index (the plan lists vertices and edges in stage order)."""
    stages = stages_of(ids, edges)
    return stages, {vid: k for k, stage in enumerate(stages) for vid in stage}


def selection_shape(inst: Instance, sel: Selection) -> tuple[tuple, tuple]:
    """What the plan of a selection lists of its curriculum, in the plan's order: each vertex's id and
    initial state, each edge's ends (W102 compares the noisy and the noise-free selection by it)."""
    refs = [p.ref for p in inst.params]
    initial = {
        vid: _state(refs, inst.target_initial if slot is None else config)
        for vid, (slot, config) in sel.chosen.items()
    }
    _, order = _order(list(sel.chosen), list(sel.edges))
    vertices = tuple((vid, initial[vid]) for vid in sorted(sel.chosen, key=lambda v: (order[v], v)))
    return vertices, tuple(sorted(sel.edges, key=lambda e: (order[e[1]], e[1], e[0])))


def assemble_plan(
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
                initial=_state(refs, initial),
                goal=_state(refs, goal),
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
        for (a, j), beta in zip(srcs, betas([j for _, j in srcs]), strict=True):
            edges.append(PlanEdge(a, b, _r(j), _r(beta)))
    # renormalise rounded β so they still sum to 1 exactly enough
    vertices = with_repairs(model, inst, chosen, edges, vertices, DIGITS)  # when the options ask for them
    stages, order = _order([v.id for v in vertices], [(e.src, e.dst) for e in edges])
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
