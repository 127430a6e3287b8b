"""The plan's semantic checks: what its types and the JSON Schema cannot state, in one function.

`check_integrity(plan)` runs on a well-typed `Plan` (as `agcl_dsl.plan.io` decodes or the compiler builds
one) and raises `PlanError` at the failing JSON path: the DFA's indices within it, a success threshold in
[0, 1], initial and goal entries naming declared parameters (a repair's naming its vertex's, and only
source tasks with repairs or predictions), the environment's rewards within the bound of
the learner's float32 values (`agcl_dsl.rewards`), vertex ids unique, one target vertex with the id
"target", edges naming known vertices, the β into each vertex summing to 1, and the stages a partition of
the vertices in topological order (hence an acyclic graph) ending with ["target"]. The runtime relies on
the last: it trains the stages as they are written.
"""

from __future__ import annotations

from agcl_dsl.diagnostics import UserError
from agcl_dsl.ltlf.dfa import DFA
from agcl_dsl.plan.models import Plan
from agcl_dsl.rewards import SCALE_OPTION, reward_excess

BETA_TOL = 1e-9
TARGET_ID = "target"


class PlanError(UserError):
    """A plan.json that cannot be used: unreadable, not JSON, or not matching the contract (`path`: where).
    Codes: E201 unreadable, E202 not JSON (or nested too deeply), E203 not matching the types, out of range
    or inconsistent, E204 an unsupported version."""

    default_code = "E203"

    def __init__(self, message: str, path: str = "$", *, code: str | None = None):
        super().__init__(message, code=code, path=path)


def check_integrity(plan: Plan) -> None:
    """Raise PlanError at the first inconsistency (see the module docstring), checked in a fixed order."""
    _check_dfa(plan.dfa)
    _check_values(plan)
    _check_rewards(plan)
    _check_curriculum(plan)


def _check_dfa(dfa: DFA) -> None:
    """Indices lie in 0..num_states-1 and, the DFA being complete, every state has an out-edge, so
    `num_states` agrees with the edge table (checked before anything sized by it is allocated)."""
    n, edges = dfa.num_states, dfa.edges
    if n > len(edges):
        raise PlanError(
            f"{n} states but {len(edges)} edges: every state of the (complete) DFA needs an out-edge",
            "$.dfa.num_states",
        )
    if not 0 <= dfa.initial < n:
        raise PlanError(f"state {dfa.initial} is outside 0..{n - 1}", "$.dfa.initial")
    for i, q in enumerate(sorted(dfa.accepting)):
        if not 0 <= q < n:
            raise PlanError(f"state {q} is outside 0..{n - 1}", f"$.dfa.accepting[{i}]")
    src, dst = edges.src.tolist(), edges.dst.tolist()  # type: ignore[attr-defined]  # an EdgeTable
    for i, (a, b) in enumerate(zip(src, dst, strict=True)):
        for end, q in (("src", a), ("dst", b)):
            if not 0 <= q < n:
                raise PlanError(f"state {q} is outside 0..{n - 1}", f"$.dfa.edges[{i}].{end}")
    if len(set(src)) != n:
        missing = min(set(range(n)) - set(src))
        raise PlanError(
            f"state {missing} has no out-edge: num_states does not match the edge table (DFAs are complete)",
            "$.dfa.num_states",
        )


def _check_values(plan: Plan) -> None:
    """A success threshold lies in [0, 1]; every initial or goal entry names a declared `class.param`; only
    source tasks carry repairs and predictions, each repair naming the vertex's own parameters."""
    for key in ("threshold", "source_threshold"):
        t = getattr(plan.training, key)
        if t.metric == "success" and not 0.0 <= t.value <= 1.0:
            raise PlanError(f"a success threshold lies in [0, 1], not {t.value!r}", f"$.training.{key}.value")
    declared = {f"{c.name}.{p}" for c in plan.classes for p in c.params}
    for i, v in enumerate(plan.curriculum.vertices):
        for key in ("initial", "goal"):
            unknown = sorted({ref for ref, _ in getattr(v, key)} - declared)
            if unknown:
                raise PlanError(
                    f"{unknown[0]!r} is not a parameter of a declared class",
                    f"$.curriculum.vertices[{i}].{key}.{unknown[0]}",
                )
        if v.is_target and (v.repairs or v.predicted_interactions is not None):
            key = "repairs" if v.repairs else "predicted_interactions"
            raise PlanError("only a source task has one", f"$.curriculum.vertices[{i}].{key}")
        for k, r in enumerate(v.repairs):
            for key in ("initial", "goal"):
                if {ref for ref, _ in getattr(r, key)} != {ref for ref, _ in getattr(v, key)}:
                    raise PlanError(
                        "names other parameters than the vertex's own",
                        f"$.curriculum.vertices[{i}].repairs[{k}].{key}",
                    )


def _check_rewards(plan: Plan) -> None:
    """The environment's rewards, summed over an episode and scaled for the learner, fit its float32 values
    (`agcl_dsl.rewards`): refused at the setting (or the `reward_scale` option) to blame."""
    env = plan.environment
    excess = reward_excess(env.id, env.settings_dict(), dict(plan.training.options))
    if excess is None:
        return
    block = "training.options" if excess.key == SCALE_OPTION else "environment.settings"
    where = f"$.{block}.{excess.key}"
    raise PlanError(excess.message, where).with_hints(excess.hint)


def _check_curriculum(plan: Plan) -> None:
    cur, n_states = plan.curriculum, plan.dfa.num_states
    ids = [v.id for v in cur.vertices]
    if len(set(ids)) != len(ids):
        raise PlanError("vertex ids are not unique", "$.curriculum.vertices")
    if TARGET_ID not in ids:
        raise PlanError(f"no vertex has the id {TARGET_ID!r}", "$.curriculum.vertices")
    for i, v in enumerate(cur.vertices):
        if v.is_target != (v.id == TARGET_ID):
            raise PlanError(
                f'is_target must be true exactly for the vertex "{TARGET_ID}"',
                f"$.curriculum.vertices[{i}].is_target",
            )
        for key, nodes in (("dfa_node", (v.dfa_node,)), ("accepting", v.accepting), ("path", v.path)):
            if any(not 0 <= x < n_states for x in nodes):
                raise PlanError(
                    f"names a DFA state outside 0..{n_states - 1}", f"$.curriculum.vertices[{i}].{key}"
                )
    known = set(ids)
    beta: dict[str, float] = {}
    for i, e in enumerate(cur.edges):
        for end in ("src", "dst"):
            if getattr(e, end) not in known:
                raise PlanError(f"unknown vertex {getattr(e, end)!r}", f"$.curriculum.edges[{i}].{end}")
        beta[e.dst] = beta.get(e.dst, 0.0) + e.beta
    for vid, total in beta.items():
        if abs(total - 1.0) > BETA_TOL:
            raise PlanError(f"the β of the edges into {vid!r} sum to {total!r}, not 1", "$.curriculum.edges")
    position: dict[str, int] = {}
    for k, stage in enumerate(cur.stages):
        for j, vid in enumerate(stage):
            if vid not in known:
                raise PlanError(f"unknown vertex {vid!r}", f"$.curriculum.stages[{k}][{j}]")
            if vid in position:
                raise PlanError(f"vertex {vid!r} appears in two stages", f"$.curriculum.stages[{k}][{j}]")
            position[vid] = k
    if set(position) != known:
        missing = sorted(known - set(position))
        raise PlanError(f"vertices {missing} are in no stage", "$.curriculum.stages")
    if not cur.stages or cur.stages[-1] != (TARGET_ID,):
        raise PlanError(f'the last stage must be ["{TARGET_ID}"]', "$.curriculum.stages")
    for i, e in enumerate(cur.edges):
        if position[e.src] >= position[e.dst]:
            raise PlanError(
                "edge goes against the stage order (the graph has a cycle or the stages are not topological)",
                f"$.curriculum.edges[{i}]",
            )
