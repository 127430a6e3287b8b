"""`--explain`: a readable account of a compiled curriculum — the counts, the chosen tasks, every edge's
sim_t, sim_g, jump and β, the kept trace paths and their mean jumps, and the η-DAG the threshold admits."""

from __future__ import annotations

from solver import dag
from solver.compile import DEFAULT_MAX_TASKS, Compiled
from solver.instance import LimitExceeded
from solver.total_cost import LogNormal

# what each scale scores, in the words of the `tasks` header (solver.similarity)
_SCALE_TEXT = {
    "linear": "the linear scale, each parameter's f_p on its value v",
    "log": "the log scale, each parameter's f_p on log(1 + v)",
}


def _config_text(refs: list[str], values: tuple[float, ...]) -> str:
    return ", ".join(f"{r}={v:g}" for r, v in zip(refs, values, strict=True))


def _product_text(sizes: list[int]) -> str:
    return " × ".join(map(str, sizes)) if sizes else "1"


def _counts(c: Compiled) -> list[str]:
    inst, cur = c.instance, c.model.curriculum
    lines = ["candidates (one task per node along a path; |P| = configurations per slot):"]
    if cur.tasks_per_node > 1:
        lines[0] = (
            f"candidates (a chain of 1 to {cur.tasks_per_node} tasks per node along a path, repeated nodes"
            " are a chain; |P| = configurations per slot):"
        )
    for i, p in enumerate(inst.paths):
        sizes = [inst.slots[s].size() for s in p.slots]
        nodes = [p.nodes[0], *(inst.slots[s].node for s in p.slots)]  # p.nodes when no node is chained
        lines.append(
            f"  path {i}: {' → '.join(map(str, nodes))} ({' '.join(p.events)}): {_product_text(sizes)}"
            f" = {inst.path_candidates(p)}"
        )
    lines.append(f"  considered: {inst.num_candidates()}")
    pruned = c.candidates_before_fraction - inst.num_candidates()
    why = "candidates = fraction" if cur.candidates_fraction is not None else "candidates = all: none"
    lines.append(f"  pruned: {pruned} ({why})")
    if inst.require or inst.forbid:
        lines.append("  (the counts below ignore the require / forbid patterns)")
    if inst.is_wide():  # integer ranges kept as intervals: the listed passes below would refuse them
        from solver.intervals import argmin_sequence

        got = argmin_sequence(inst, cur.jump)
        if got is not None:
            lines.append(f"  least mean jump over all candidates: {got.score:.6f}")
        lines.append("  η-DAG: not counted (integer ranges over the value limit are not listed)")
        return lines
    try:
        lines.append(f"  least mean jump over all candidates: {dag.best_score(inst, cur.jump):.6f}")
        if cur.kind == "graph":
            eta = float("inf") if cur.eta is None else cur.eta
            size = dag.count_eta_dag(inst, cur.jump, eta)
            bound = "" if size.edges_exact else "at most "
            lines.append(
                f"  η-DAG (every candidate with mean jump ≤ η, equal tasks merged): {size.vertices} vertices,"
                f" {bound}{size.edges} edges"
            )
    except LimitExceeded as e:
        lines.append(f"  η-DAG: not counted ({e})")
    return lines


def _costs(c: Compiled) -> list[str]:
    """Predicted interactions of each source task (solver.cost) and what the selection minimised."""
    from solver.cost import has_cost, task_cost

    inst, cur = c.instance, c.model.curriculum
    if not has_cost(inst.params):
        return []
    lines = [
        "",
        "predicted interactions of the stated law `minimise = cost` uses (solver.cost: world side³, 35k at"
        " 12×12; counts not modelled; not fitted):",
    ]
    total = 0.0
    for vid, (slot, config) in c.chosen.items():
        if slot is None:
            continue
        cost = task_cost(inst.params, config)
        total += cost
        lines.append(f"  {vid:8s} {cost:10,.0f}")
    target = task_cost(inst.params, inst.target_initial)
    lines.append(f"  sources  {total:10,.0f}   (target alone, from scratch: {target:,.0f})")
    if cur.minimise == "cost":
        bound = "no bound" if cur.eta is None else f"each kept path's mean jump ≤ η = {cur.eta}"
        lines.append(
            f"  minimise = cost: least predicted source interactions with {bound}; then the most kept paths"
            ", then the least total mean jump"
        )
    if c.cut:
        lines.append(
            f"  {len(c.cut)} chosen task(s) the environment cannot build were cut and the search rerun"
        )
    return lines


def _range(p: LogNormal) -> str:
    return f"{p.median:10,.0f}  [{p.low:8,.0f} – {p.high:9,.0f}]"


def _total(c: Compiled) -> list[str]:
    """The total-cost model's predictions (solver.total_cost) and its verdict."""
    from solver.compile_warnings import fitted_on

    p, cm = c.prediction, c.cost_model
    if cm is None:
        return []
    env = c.plan.environment.id
    if p is None:
        why = f"it has no parts for {env}" if env == cm.environment else f"it covers {cm.environment} only"
        return ["", f"predicted total cost: no prediction ({why}; solver/total_cost.py)"]
    lines = [
        "",
        f"predicted total cost (solver.total_cost, fitted on {fitted_on(cm)}): median [16th – 84th"
        " percentile], log-normal",
    ]
    for vid, q in p.tasks:
        lines.append(f"  {vid:22s} {_range(q)}")
    if p.sources is not None:
        lines.append(f"  {'sources':22s} {_range(p.sources)}")
        ins = c.plan.curriculum.in_edges("target")
        acc = set(c.plan.dfa.accepting)
        by = {v.id: v for v in c.plan.curriculum.vertices}
        frm = ", ".join(
            f"{e.src}{' (accepting node)' if by[e.src].dfa_node in acc else ''} β {e.beta:.2f} J {e.jump:.3f}"
            for e in ins
        )
        lines.append(f"  {'target after transfer':22s} {_range(p.target)}   from {frm}")
        lines.append(f"  {'total':22s} {_range(p.total)}")
    lines.append(f"  {'target alone (scratch)':22s} {_range(p.alone)}")
    for m, q in p.methods:
        lines.append(f"  {m + ' (target only)':22s} {_range(q)}")
    if p.sources is not None:
        rel = "≥" if p.costs_more else "<"
        what = "is predicted to cost more than" if p.costs_more else "is predicted to cost less than"
        how, best = p.best_alone
        lines.append(
            f"  verdict: the curriculum {what} the target alone (predicted medians {p.total.median:,.0f}"
            f" {rel} {best.median:,.0f}{', with DFA shaping' if how == 'shaping' else ''})"
        )
    return lines


def _auto(c: Compiled) -> list[str]:
    """`curriculum auto`: every strategy weighed (solver.auto), the least predicted mean first."""
    a = c.plan.auto
    if a is None:
        return []
    lines = [
        "",
        "curriculum auto (solver.auto; a shaped curriculum is its sources plus the target alone with"
        " shaping): predicted total interactions, mean, median [16th – 84th percentile]",
    ]
    for s in a.candidates:
        mark = "*" if (s.strategy, s.shaping) == (a.strategy, a.shaping) else " "
        lines.append(
            f" {mark}{s.strategy:9s} shaping {s.shaping:12s} {s.source_tasks} source tasks:"
            f" mean {s.mean:,.0f}, median {s.median:,.0f} [{s.low:,.0f} – {s.high:,.0f}]"
        )
    for name, why in a.unavailable:
        lines.append(f"  {name:9s} unavailable: {why}")
    lines.append(f"  chosen: {a.strategy}, shaping = {a.shaping} ({a.reason})")
    return lines


def explain(c: Compiled) -> str:
    plan, inst, model = c.plan, c.instance, c.model
    cur = model.curriculum
    refs = [p.ref for p in inst.params]
    lines = [f"task {plan.task_name}: {cur.kind} curriculum, jump = {cur.jump}"]
    if cur.minimise in ("cost", "total"):
        lines[0] += f", minimise = {cur.minimise}"
    if cur.scale != "linear":
        lines[0] += f", scale = {cur.scale}"
    if cur.kind == "graph":
        k = cur.max_tasks if cur.max_tasks is not None else DEFAULT_MAX_TASKS
        default = "" if cur.max_tasks is not None else " (default)"
        lines[0] += f", η = {cur.eta if cur.eta is not None else '∞ (unset)'}, max_tasks = {k}{default}"
    if cur.tasks_per_node > 1:
        lines[0] += f", tasks_per_node = {cur.tasks_per_node}"
        traces = sum(all(inst.slots[s].copy == 0 for s in p.slots) for p in inst.paths)
        lines.append(
            f"DFA: {c.dfa.num_states} states, accepting {sorted(c.dfa.accepting)}; {traces} trace paths with"
            f" feasible tasks, {len(inst.paths)} paths with chains of up to {cur.tasks_per_node} tasks per"
            f" node, {len(inst.slots)} source-task slots"
        )
    else:
        lines.append(
            f"DFA: {c.dfa.num_states} states, accepting {sorted(c.dfa.accepting)}; {len(inst.paths)} trace"
            f" paths with feasible tasks, {len(inst.slots)} source-task slots"
        )
    lines.append("")
    if c.candidates_before_fraction is None:
        lines.append(
            "candidates: uncountable (real parameters are optimised exactly, as continuous variables)"
        )
        lines.append(f"  least mean jump of the chosen curriculum: {plan.solver.objective:.6f}")
    else:
        lines += _counts(c)
    lines.append("")
    lines.append(f"tasks (sim_t, sim_g: {_SCALE_TEXT[cur.scale]}):")
    for v in plan.curriculum.vertices:
        slot, config = c.chosen[v.id]
        if slot is None:
            what = "target"
            config = inst.target_initial
        else:
            what = "after " + " ".join(inst.slots[slot].events)
            if inst.slots[slot].copy:
                what += f"; task {inst.slots[slot].copy + 1} of its chain"
        lines.append(f"  {v.id:8s} DFA node {v.dfa_node} ({what}); sim_t {v.sim_t:.4f}, sim_g {v.sim_g:.4f}")
        lines.append(f"           initial: {_config_text(refs, config)}")
    lines.append("")
    lines.append("edges (jump J, transfer weight β):")
    sims = {v.id: v for v in plan.curriculum.vertices}
    for e in plan.curriculum.edges:
        a, b = sims[e.src], sims[e.dst]
        lines.append(
            f"  {e.src:8s} → {e.dst:8s} sim_t {a.sim_t:.4f} → {b.sim_t:.4f},"
            f" sim_g {a.sim_g:.4f} → {b.sim_g:.4f},"
            f" J {e.jump:.6f}, β {e.beta:.4f}"
        )
    lines.append("")
    lines.append(
        "kept trace paths (mean jump = Σ J / tasks, the origin step included when the score charges it):"
    )
    ids = c.slot_ids or {s: vid for vid, (s, _) in c.chosen.items() if s is not None}
    for i in c.kept_paths:
        p = inst.paths[i]
        configs = tuple(c.chosen[ids[s]][1] for s in p.slots)
        names = [ids[s] for s in p.slots]
        # a chain copy equal to the previous one is the same task, merged: written "n7 (×2)"
        shown = [f"{v} (×{names.count(v)})" if names.count(v) > 1 else v for v in dict.fromkeys(names)]
        seq = " → ".join([*shown, "target"])
        lines.append(f"  path {i}: {seq}: mean jump {c.scorer.mean_jump(i, configs):.6f}")
    if c.tie:
        lines.append("  (other candidates tie with this one; the lexicographically smallest was chosen)")
    lines += _costs(c)
    lines += _total(c)
    lines += _auto(c)
    lines.append("")
    lines.append(f"stages: {' | '.join(', '.join(s) for s in plan.curriculum.stages)}")
    sv = plan.solver
    lines.append(f"solver: {sv.backend}, {sv.status}, objective {sv.objective:.6f}")
    return "\n".join(lines) + "\n"
