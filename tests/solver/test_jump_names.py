"""The language accepts exactly the jump scores and scales the solver defines (two lists, one meaning)."""

from agcl_dsl.checks.settings import JUMP_SCORES
from solver.similarity import JUMPS


def test_language_and_solver_agree_on_jump_names():
    assert sorted(JUMP_SCORES) == sorted(JUMPS)


def test_language_and_solver_agree_on_scale_names():
    from agcl_dsl.checks.settings import SCALES as LANGUAGE_SCALES
    from solver.similarity import SCALES

    assert LANGUAGE_SCALES == SCALES
