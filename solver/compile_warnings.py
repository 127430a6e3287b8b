"""The warnings of a compile: W101 (the paper score ties), W102 (the noise changes nothing) and W103 (the
curriculum is predicted to cost more than the target alone)."""

from __future__ import annotations

from agcl_dsl.diagnostics import Diagnostic
from agcl_dsl.model import Model
from solver.total_cost import SHAPING_METHOD, CostModel, Prediction


def tie_warning(model: Model) -> Diagnostic:
    msg = "several curricula tie for the least mean jump; the lexicographically smallest was chosen"
    hints = (
        "the published jump score telescopes: all intermediate tasks of a path score the same",
        "use `jump = smooth` for a score that tells them apart",
    )
    return Diagnostic("W101", "warning", msg, model.span("curriculum.jump"), hints)


def noise_warning(model: Model) -> Diagnostic:
    """W102: the noisy description selects the same tasks and edges as the declared ranges."""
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


# what the target-only baselines of `agcl bench` are, for W103's hint
METHOD_WORDS = {
    "gsrs": "reward shaping",
    "qrm": "reward machines",
    "teacher-student": "a teacher over the plan's tasks",
    "self-play": "asymmetric self-play",
}


def fitted_on(cm: CostModel) -> str:
    runs = cm.fit.get("runs") or {}
    tasks = sorted({k.split("/")[0] for k in runs})
    n = sum(runs.values())
    if not runs:
        return "a model whose fit data are not recorded"
    return f"{n} runs of {len(tasks)} task{'s' * (len(tasks) != 1)} ({', '.join(tasks)})"


def cost_warning(model: Model, p: Prediction | None, cm: CostModel) -> Diagnostic | None:
    """W103 when the curriculum's predicted total (median) is not below the target alone's, with or without
    DFA shaping."""
    if p is None or not p.costs_more:
        return None
    assert p.sources is not None
    shaped = p.shaped_alone
    with_shaping = "" if shaped is None else f" and {shaped.median:,.0f} with DFA shaping ({SHAPING_METHOD})"
    msg = (
        f"the curriculum is predicted to cost more than training the target alone: {p.total.median:,.0f}"
        f" interactions (sources {p.sources.median:,.0f}, target after transfer {p.target.median:,.0f})"
        f" against {p.alone.median:,.0f} from scratch{with_shaping} (medians of the cost model)"
    )
    cheaper = [
        f"{m}{f' ({METHOD_WORDS[m]})' if m in METHOD_WORDS else ''} {q.median:,.0f}"
        for m, q in p.methods
        if q.median < p.total.median
    ]
    hints = (
        ["training the target alone (`agcl run plan.json --scratch`) is predicted cheaper"]
        if p.total.median >= p.alone.median
        else ["training the target alone with `training { shaping = dfa_distance; }` is predicted cheaper"]
    )
    if cheaper:
        hints.append(f"so are these target-only methods (`agcl bench`): {', '.join(cheaper)}")
    hints.append(
        f"the cost model was fitted on {fitted_on(cm)}; `--explain` prints each prediction with its"
        " uncertainty, `agclc calibrate RUN_DIR... -o FILE` refits it and `--cost-model FILE` uses that"
    )
    span = model.span("curriculum") or model.span("task")
    return Diagnostic("W103", "warning", msg, span, tuple(hints))
