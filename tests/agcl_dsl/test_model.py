"""The model's event semantics: preconditions before each event, effects after, values kept in range."""

from pathlib import Path

from agcl_dsl.frontend import load_model

POGO = Path(__file__).resolve().parents[2] / "examples" / "pogo_stick.agcl"


def test_events_run_in_order_and_update_the_state():
    model = load_model(POGO)
    state = model.target.initial_dict()
    assert model.executes(state, ["tree", "tree", "rock", "pogo"])
    assert (state["trees.env"], state["trees.inv"], state["rocks.inv"]) == (2, 2, 1)


def test_a_failed_precondition_or_a_range_overflow_stops_execution():
    model = load_model(POGO)
    assert not model.executes(model.target.initial_dict(), ["tree", "pogo"])  # one tree is not enough
    no_trees = {**model.target.initial_dict(), "trees.env": 0.0}
    assert not model.executes(no_trees, ["tree"])
    full = {**model.target.initial_dict(), "trees.inv": 4.0}
    assert not model.executes(full, ["tree"])  # trees.inv would leave [0, 4]
