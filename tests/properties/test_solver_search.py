"""The solver against the paper's Algorithm 1 on small random instances (DFA-like layered graphs of slots,
random OOMDP ranges, similarity on either scale): same argmin under the stated tie-break, the same η-DAG edge
for edge, the same max_tasks selection as brute force, and both MILP backends agreeing."""

from __future__ import annotations

import dataclasses

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from solver import dag, exhaustive, search
from solver.instance import GoalOp, Instance, ParamSpec, PathSpec, Slot
from solver.similarity import SCALES


@st.composite
def instances(
    draw,
    max_params: int = 3,
    max_layers: int = 3,
    min_layers: int = 1,
    max_width: int = 2,
    max_values: int = 3,
    with_patterns=False,
    scales: tuple[str, ...] = SCALES,
):
    """Every parameter on one scale drawn from `scales`; on the log scale no goal value is below 0 (a shift
    never takes a slot's least value under 0), as `agclc compile` requires."""
    scale = draw(st.sampled_from(scales))
    n_params = draw(st.integers(1, max_params))
    params = []
    for j in range(n_params):
        lo = draw(st.integers(0, 2))
        hi = lo + draw(st.integers(1, 4))
        target = draw(st.sampled_from([0, hi, draw(st.integers(lo, hi))]))
        goal = draw(st.integers(lo, hi))
        params.append(
            ParamSpec(f"c{j}.p", "int", float(lo), float(hi), float(target), float(goal), scale=scale)
        )
    n_layers = draw(st.integers(min_layers, max_layers))
    widths = [draw(st.integers(1, max_width)) for _ in range(n_layers)]
    slots: list[Slot] = []
    layer_slots: list[list[int]] = []
    node = 1
    for width in widths:
        ids = []
        for _ in range(width):
            domains, goals = [], []
            for p in params:
                a = draw(st.integers(int(p.lo), int(p.hi)))
                b = min(int(p.hi), a + draw(st.integers(0, max_values - 1)))
                domains.append(tuple(float(v) for v in range(a, b + 1)))
                goals.append(
                    GoalOp(True, float(draw(st.integers(int(p.lo), int(p.hi)))))
                    if draw(st.booleans()) and draw(st.booleans())
                    else GoalOp(False, float(draw(st.integers(-1 if scale == "linear" else max(-1, -a), 1))))
                )
            ids.append(len(slots))
            slots.append(Slot(node, (0, node), (), tuple(domains), tuple(goals)))
            node += 1
        layer_slots.append(ids)
    # paths: a random subset of the layered routes (each consecutive pair of layers an edge), at least one
    routes: list[tuple[int, ...]] = [()]
    for ids in layer_slots:
        routes = [r + (s,) for r in routes for s in ids]
    chosen = draw(st.lists(st.sampled_from(routes), min_size=1, max_size=min(4, len(routes)), unique=True))
    # optionally skip layers so paths have different lengths
    paths = []
    for r in sorted(chosen):
        keep = tuple(s for s in r if draw(st.integers(0, 4)) > 0)
        nodes = (0, *(slots[s].node for s in keep), node)
        paths.append(PathSpec(nodes, tuple("e" for _ in nodes[1:]), keep))
    paths = list(dict.fromkeys(paths))
    target_initial = tuple(draw(st.integers(int(p.lo), int(p.hi))) * 1.0 for p in params)
    params = [dataclasses.replace(p, target=t) for p, t in zip(params, target_initial, strict=True)]

    def pattern():
        j = draw(st.integers(0, len(params) - 1))
        op = draw(st.sampled_from([">=", "<=", "==", "!="]))
        return ((j, op, float(draw(st.integers(int(params[j].lo), int(params[j].hi))))),)

    require = tuple(pattern() for _ in range(draw(st.integers(0, 1)) if with_patterns else 0))
    forbid = tuple(pattern() for _ in range(draw(st.integers(0, 1)) if with_patterns else 0))
    return Instance(
        tuple(params),
        tuple(slots),
        tuple(paths),
        target_initial,
        tuple(p.goal_target for p in params),
        (node,),
        require,
        forbid,
    )


SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
JUMP = st.sampled_from(["smooth", "paper"])


@SETTINGS
@given(instances(with_patterns=True), JUMP)
def test_sequence_argmin_equals_exhaustive(inst, jump):
    try:
        ex = exhaustive.sequence(inst, jump)
    except ValueError:  # the patterns admit no candidate
        try:
            search.sequence(inst, jump)
        except search.SearchError as e:
            assert e.reason == "constraints"
            return
        raise AssertionError("the solver found a candidate the exhaustive algorithm did not") from None
    for method in ("auto", "milp"):
        got = search.sequence(inst, jump, method=method)
        assert abs(got.score - ex.score) <= 1e-7
        assert (got.path, got.configs) == (ex.path, ex.configs)
    if not (inst.require or inst.forbid):
        a, b = search.sequence(inst, jump), search.sequence(inst, jump, method="milp")
        assert a.tie == b.tie
    if not (inst.require or inst.forbid):
        assert abs(dag.best_score(inst, jump) - ex.score) <= 1e-9


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(instances(max_layers=2), JUMP)
def test_cvxpy_backend_gives_the_same_sequence(inst, jump):
    a = search.sequence(inst, jump, backend="highs", method="milp")
    b = search.sequence(inst, jump, backend="cvxpy", method="milp")
    assert (a.path, a.configs, a.tie) == (b.path, b.configs, b.tie)


@SETTINGS
@given(instances(), JUMP, st.floats(0.0, 0.3))
def test_eta_dag_equals_enumerate_then_merge(inst, jump, slack):
    eta = exhaustive.sequence(inst, jump).score + slack
    want = exhaustive.eta_dag(inst, jump, eta)
    got = dag.eta_dag(inst, jump, eta)
    assert got.vertices == want.vertices
    assert got.edges == want.edges
    size = dag.count_eta_dag(inst, jump, eta)
    assert size.vertices == len(want.vertices)
    assert size.edges == len(want.edges) if size.edges_exact else size.edges >= len(want.edges)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    instances(max_values=2, with_patterns=True),
    JUMP,
    st.integers(1, 4),
    st.sampled_from([None, 0.05, 0.15, 0.4]),
)
def test_max_tasks_selection_equals_brute_force(inst, jump, k, eta):
    brute = exhaustive.best_subdag(inst, jump, eta, k)
    try:
        got = search.graph(inst, jump, eta, k)
    except search.SearchError:
        assert brute is None
        return
    assert brute is not None
    assert len(got.kept) == len(brute.kept)
    assert abs(got.objective - brute.objective) <= 1e-6
    assert len(got.configs) <= k
    assert all(v <= (eta if eta is not None else float("inf")) + 1e-7 for v in got.scores.values())


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(instances(max_values=2), st.integers(1, 4))
def test_paper_graph_with_small_targets_equals_brute_force(inst, k):
    """Targets far below the range make the signed paper scores large: the big-M bounds must still hold."""
    params = tuple(dataclasses.replace(p, target=0.25, goal_target=0.25) for p in inst.params)
    inst = dataclasses.replace(
        inst,
        params=params,
        target_initial=tuple(p.target for p in params),
        target_goal=tuple(p.goal_target for p in params),
    )
    brute = exhaustive.best_subdag(inst, "paper", None, k)
    if brute is None:  # every path needs more than k tasks
        assert all(len(set(p.slots)) > k for p in inst.paths)
        return
    got = search.graph(inst, "paper", None, k)
    assert len(got.kept) == len(brute.kept)
    assert abs(got.objective - brute.objective) <= 1e-6


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(instances(max_layers=2, max_values=2), JUMP, st.integers(1, 3))
def test_cvxpy_backend_gives_the_same_graph_objective(inst, jump, k):
    try:
        a = search.graph(inst, jump, None, k, backend="highs", method="milp")
    except search.SearchError:
        return
    b = search.graph(inst, jump, None, k, backend="cvxpy", method="milp")
    assert len(a.kept) == len(b.kept)
    assert abs(a.objective - b.objective) <= 1e-6


@st.composite
def costed_instances(draw, **kw):
    """Instances whose parameters carry random cost terms coef·v^power (some free)."""
    inst = draw(instances(**kw))
    params = tuple(
        dataclasses.replace(
            p, cost=(draw(st.sampled_from([0.0, 1.0, 2.5])), draw(st.sampled_from([1.0, 3.0])))
        )
        for p in inst.params
    )
    return dataclasses.replace(inst, params=params)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    costed_instances(max_values=2, with_patterns=True),
    JUMP,
    st.integers(1, 4),
    st.sampled_from([None, 0.05, 0.15, 0.4]),
)
def test_cost_selection_equals_brute_force(inst, jump, k, eta):
    """minimise = cost: least predicted cost, then most kept paths, then least Σ mean jump, as brute force."""
    from solver.cost import task_cost

    brute = exhaustive.best_subdag(inst, jump, eta, k, objective="cost")
    try:
        got = search.graph(inst, jump, eta, k, objective="cost")
    except search.SearchError:
        assert brute is None
        return
    assert brute is not None
    cost = sum(task_cost(inst.params, c) for c in got.configs.values())
    assert abs(cost - brute.cost) <= 1e-6 * max(1.0, brute.cost)
    assert len(got.kept) == len(brute.kept)
    assert abs(got.objective - brute.objective) <= 1e-6
    assert all(v <= (eta if eta is not None else float("inf")) + 1e-7 for v in got.scores.values())


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(costed_instances(max_values=2), JUMP, st.sampled_from([None, 0.05, 0.15, 0.4]))
def test_cost_sequence_equals_brute_force(inst, jump, eta):
    from solver.cost import task_cost

    brute = exhaustive.best_subdag(inst, jump, eta, len(inst.slots), objective="cost", max_paths=1)
    try:
        got = search.sequence(inst, jump, objective="cost", eta=eta)
    except search.SearchError:
        assert brute is None
        return
    assert brute is not None
    cost = sum(task_cost(inst.params, c) for c in got.configs)
    assert abs(cost - brute.cost) <= 1e-6 * max(1.0, brute.cost)
    assert abs(got.score - brute.objective) <= 1e-6
    assert got.score <= (eta if eta is not None else float("inf")) + 1e-7
