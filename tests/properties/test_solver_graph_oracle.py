"""The explicit networkx layered graph agrees with the exhaustive algorithm and the min-plus passes: same
least mean jump, the same η-DAG vertex for vertex and edge for edge."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from solver import dag, exhaustive, graph
from tests.properties.test_solver_search import JUMP, instances

SETTINGS = settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(instances(), JUMP)
def test_shortest_path_is_the_exhaustive_argmin(inst, jump):
    want = exhaustive.sequence(inst, jump).score
    assert abs(graph.best_mean_jump(inst, jump) - want) <= 1e-9
    assert abs(dag.best_score(inst, jump) - want) <= 1e-9


@SETTINGS
@given(instances(), JUMP, st.floats(0.0, 0.3))
def test_layered_graph_eta_dag_equals_enumerate_then_merge_and_min_plus(inst, jump, slack):
    eta = exhaustive.sequence(inst, jump).score + slack
    got = graph.eta_dag(inst, jump, eta)
    want = exhaustive.eta_dag(inst, jump, eta)
    assert got.vertices == want.vertices
    assert got.edges == want.edges
    assert got.edges == dag.eta_dag(inst, jump, eta).edges


def test_patterns_are_refused():
    from solver.instance import Instance

    inst = Instance((), (), (), (), (), (1,), require=(((0, ">=", 1.0),),))
    try:
        graph.layered_graph(inst, None, 0)  # type: ignore[arg-type]
    except ValueError as e:
        assert "require / forbid" in str(e)
    else:
        raise AssertionError("patterns must be refused")
