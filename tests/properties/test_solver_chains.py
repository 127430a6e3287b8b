"""`tasks_per_node = 2` on small random instances: the chained instance (`solver.tasks.with_chains`) is an
ordinary instance, so the exact algorithms agree with the paper's Algorithm 1 on it — the sequence argmin
(min-plus and MILP), the η-DAG (min-plus passes and the networkx layered graph) and the max_tasks selection
(sub-DAG elimination and MILP) — and the selection never uses more than max_tasks slots, copies included."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from solver import dag, exhaustive, graph, search
from solver.tasks import with_chains
from tests.properties.test_solver_search import JUMP, instances

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
SMALL = {"max_params": 2, "max_layers": 2, "max_values": 2}


@SETTINGS
@given(instances(**SMALL, with_patterns=True), JUMP)
def test_chained_sequence_equals_exhaustive(inst, jump):
    inst = with_chains(inst, 2)
    assert all(inst.slots[s].copy in (0, 1) for p in inst.paths for s in p.slots)
    try:
        ex = exhaustive.sequence(inst, jump)
    except ValueError:  # the patterns admit no candidate
        return
    for method in ("auto", "milp"):
        got = search.sequence(inst, jump, method=method)
        assert abs(got.score - ex.score) <= 1e-7
        assert (got.path, got.configs) == (ex.path, ex.configs)


@SETTINGS
@given(instances(**SMALL), JUMP, st.floats(0.0, 0.3))
def test_chained_eta_dag_equals_enumerate_then_merge(inst, jump, slack):
    inst = with_chains(inst, 2)
    eta = exhaustive.sequence(inst, jump).score + slack
    want = exhaustive.eta_dag(inst, jump, eta)
    for got in (dag.eta_dag(inst, jump, eta), graph.eta_dag(inst, jump, eta)):
        assert got.vertices == want.vertices
        assert got.edges == want.edges
    size = dag.count_eta_dag(inst, jump, eta)
    assert size.vertices == len(want.vertices)
    assert size.edges >= len(want.edges)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(instances(**SMALL), JUMP, st.integers(1, 4), st.sampled_from([None, 0.05, 0.15, 0.4]))
def test_chained_max_tasks_selection_equals_brute_force(inst, jump, k, eta):
    inst = with_chains(inst, 2, max_tasks=k)
    chained = [p for p in inst.paths if any(inst.slots[s].copy for s in p.slots)]
    assert all(len(p.slots) <= k for p in chained)
    brute = exhaustive.best_subdag(inst, jump, eta, k)
    for method in ("auto", "milp"):
        try:
            got = search.graph(inst, jump, eta, k, method=method)
        except search.SearchError:
            assert brute is None
            continue
        assert brute is not None
        assert len(got.kept) == len(brute.kept)
        assert abs(got.objective - brute.objective) <= 1e-6
        assert len(got.configs) <= k
        assert all(v <= (eta if eta is not None else float("inf")) + 1e-7 for v in got.scores.values())
