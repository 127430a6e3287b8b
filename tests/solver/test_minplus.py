"""solver.minplus: a position's layers hold its listed values and their scores; a jump table is counted
against the work limit before it is built."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from agcl_dsl.frontend import load_model
from solver.compile import compile_model
from solver.instance import WORK_LIMIT, LimitExceeded
from solver.minplus import ParamLayer, pair_jumps, param_layers

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_the_target_layer_is_its_initial_state_and_a_table_is_rows_by_columns():
    c = compile_model(load_model(EXAMPLES / "pogo_stick.agcl"), backend="highs")
    inst = c.instance
    target = param_layers(inst, None)
    assert [float(x.values[0]) for x in target] == list(inst.target_initial)
    first = param_layers(inst, 0)
    for j, layer in enumerate(first):
        assert pair_jumps(c.scorer, j, layer, target[j]).shape == (len(layer.values), 1)


def test_a_table_over_the_work_limit_is_refused_before_it_is_built():
    n = int(np.sqrt(WORK_LIMIT)) + 1
    big = ParamLayer(np.zeros(n), np.zeros(n), np.zeros(n))
    with pytest.raises(LimitExceeded, match="work limit"):
        pair_jumps(None, 0, big, big)  # type: ignore[arg-type]
