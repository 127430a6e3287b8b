"""The noisy description over random ranges, σ and seeds: deterministic in its seed, within the physical
bounds (counts ≥ 0, crafting worlds ≥ the environment's smallest side), integers whole, lo ≤ hi."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from agcl_dsl.frontend import load_model
from agcl_dsl.model import Noise, Param
from solver.buildability import physical_bounds
from solver.tasks import search_ranges

POGO = load_model(Path(__file__).resolve().parents[2] / "examples" / "pogo_stick.agcl")
REFS = [ref for ref, _, _ in POGO.params()]


@st.composite
def noisy_models(draw):
    def declared(c, p):
        lo = draw(st.integers(0, 12))
        return Param(p.name, p.kind, float(lo), float(lo + draw(st.integers(0, 12))))

    classes = tuple(
        dataclasses.replace(c, params=tuple(declared(c, p) for p in c.params)) for c in POGO.classes
    )
    relative = draw(st.booleans())
    sigma = draw(st.floats(0.0, 2.0)) if relative else draw(st.floats(0.0, 20.0))
    noise = Noise("gaussian", sigma, relative, draw(st.integers(0, 2**32 - 1)))
    return dataclasses.replace(POGO, classes=classes, noise=noise)


@settings(max_examples=200, deadline=None)
@given(noisy_models())
def test_noisy_ranges_are_seeded_and_physical(model):
    got = search_ranges(model)
    assert got == search_ranges(model)
    bounds = physical_bounds(model)
    for ref in REFS:
        lo, hi = got[ref]
        assert bounds[ref][0] <= lo <= hi <= bounds[ref][1]
        assert lo == int(lo) and hi == int(hi)  # every pogo parameter is an integer
