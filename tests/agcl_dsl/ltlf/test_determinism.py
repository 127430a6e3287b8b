"""Byte-for-byte determinism of the compiled DFA across processes with different string-hash seeds."""

from __future__ import annotations

import os
import subprocess
import sys

SCRIPT = """
import random
from agcl_dsl.ltlf.construct import to_dfa
from agcl_dsl.ltlf.families import pogo_stick, random_formula
from agcl_dsl.ltlf.render import render_dfa
rng = random.Random(11)
atoms = ("tree", "rock", "pogo")
formulas = [pogo_stick()] + [random_formula(rng, atoms, rng.randint(2, 8)) for _ in range(40)]
print("".join(render_dfa(to_dfa(f), "json") + render_dfa(to_dfa(f), "dot") for f in formulas))
"""


def _run(seed: str) -> str:
    env = {**os.environ, "PYTHONHASHSEED": seed}
    done = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, env=env, check=True)
    return done.stdout


def test_same_output_under_different_hash_seeds() -> None:
    first = _run("1")
    assert '"num_states": 8' in first
    assert _run("2") == first
