"""The paper's noisy OOMDP description: ranges widen and shrink, seeded; unbuildable tasks stay out of the
plan; W102 when the noise changes nothing."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from agcl_dsl.frontend import load_model
from agcl_dsl.layout import least_side
from agcl_dsl.model import Noise, Param
from solver.buildability import physical_bounds, unrealisable
from solver.compile import compile_model
from solver.tasks import search_ranges

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def pogo():
    return load_model(EXAMPLES / "pogo_stick.agcl")


def _noisy(model, seed: int, sigma: float = 1 / 6, relative: bool = True):
    return dataclasses.replace(model, noise=Noise("gaussian", sigma, relative, seed))


def test_noise_widens_some_range_and_shrinks_another_and_is_seeded(pogo):
    declared = search_ranges(pogo)
    wider = narrower = False
    for seed in range(20):
        got = search_ranges(_noisy(pogo, seed))
        assert got == search_ranges(_noisy(pogo, seed))
        for ref, (lo, hi) in got.items():
            a, b = declared[ref]
            wider |= lo < a or hi > b
            narrower |= lo > a or hi < b
    assert wider and narrower
    assert search_ranges(_noisy(pogo, 3)) != search_ranges(_noisy(pogo, 4))


def test_world_sizes_stay_buildable_and_counts_non_negative(pogo):
    side = least_side()
    assert unrealisable(pogo, {"world_size.width": side, "world_size.height": side}) is None
    assert unrealisable(pogo, {"world_size.width": side - 1, "world_size.height": side}) is not None
    bounds = physical_bounds(pogo)
    assert bounds["world_size.width"][0] == side and bounds["trees.env"][0] == 0.0
    huge = _noisy(pogo, 1, sigma=40.0, relative=False)
    for seed in range(10):
        for ref, (lo, hi) in search_ranges(
            dataclasses.replace(huge, noise=Noise("gaussian", 40, False, seed))
        ).items():
            assert lo >= bounds[ref][0] and lo <= hi and lo == int(lo) and hi == int(hi)


def test_pogo_noisy_compiles_to_another_curriculum_than_pogo_stick(pogo):
    noisy = compile_model(load_model(EXAMPLES / "pogo_noisy.agcl"), backend="highs")
    plain = compile_model(pogo, backend="highs")

    def tasks(c):
        return [(v.id, v.initial) for v in c.plan.curriculum.vertices if not v.is_target]

    assert tasks(noisy) != tasks(plain)
    assert not [w for w in noisy.warnings if w.code == "W102"]


def test_unchanged_plan_warning_fires_when_the_noise_cannot_change_anything(pogo):
    tiny = compile_model(_noisy(pogo, 0, sigma=1e-3, relative=False), backend="highs")
    (w,) = [w for w in tiny.warnings if w.code == "W102"]
    assert w.severity == "warning" and w.span == pogo.span("noise") and w.hints
    assert not [w for w in compile_model(pogo, backend="highs").warnings if w.code == "W102"]


@pytest.mark.parametrize("kind", ["graph", "sequence"])
def test_tasks_the_environment_cannot_build_are_cut_from_the_plan(pogo, kind):
    """Worlds down to 3×3 with at least 2 trees and a table in every task: the least jump starts in a 4×4
    world (4 free cells, one the agent's) with 2 trees, a rock and the table, which the environment refuses;
    each such task is cut and the search runs again."""

    def declared(c, p):
        if c.name == "world_size":
            return Param(p.name, p.kind, 3.0, p.hi)
        if c.name == "trees" and p.name == "env":
            return Param(p.name, p.kind, 2.0, p.hi)
        return Param(p.name, p.kind, 1.0, p.hi) if c.name == "crafting_table" else p

    classes = tuple(
        dataclasses.replace(c, params=tuple(declared(c, p) for p in c.params)) for c in pogo.classes
    )
    cur = dataclasses.replace(pogo.curriculum, kind=kind)
    model = dataclasses.replace(pogo, classes=classes, curriculum=cur)
    c = compile_model(model, backend="highs")
    assert c.cut
    refs = [p.ref for p in c.instance.params]
    assert all(unrealisable(model, dict(zip(refs, x, strict=True))) for x in c.cut)
    for v in c.plan.curriculum.vertices:
        assert unrealisable(model, dict(v.initial)) is None, v.id
