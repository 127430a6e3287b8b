"""solver.assemble: β and stages as the plan states them, and the shape W102 compares is the plan's."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from agcl_dsl.frontend import load_model
from solver.assemble import betas, selection_shape, stages_of
from solver.compile import compile_model
from solver.selection import Selection

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_beta_is_inverse_jump_and_zero_jumps_share_it():
    assert betas([1.0, 3.0]) == pytest.approx([0.75, 0.25])
    assert betas([0.0, 2.0, -1.0]) == [0.5, 0.0, 0.5]


def test_stages_are_longest_paths_and_the_target_is_last():
    edges = [("a", "b"), ("b", "target"), ("a", "target"), ("c", "target")]
    assert stages_of(["target", "c", "b", "a"], edges) == (("a", "c"), ("b",), ("target",))


@pytest.mark.parametrize("kind", ["graph", "sequence"])
def test_the_selection_shape_is_the_plans_vertices_and_edges_in_order(kind):
    model = load_model(EXAMPLES / "pogo_stick.agcl")
    c = compile_model(dataclasses.replace(model, curriculum=dataclasses.replace(model.curriculum, kind=kind)))
    cur = c.plan.curriculum
    edges = tuple(reversed([(e.src, e.dst) for e in cur.edges]))  # any order: the shape orders them
    sel = Selection(c.chosen, edges, c.kept_paths, 0.0, "optimal", "test", c.tie, c.slot_ids)
    vertices, ordered = selection_shape(c.instance, sel)
    assert vertices == tuple((v.id, v.initial) for v in cur.vertices)
    assert ordered == tuple((e.src, e.dst) for e in cur.edges)
