"""`agclc check` and `agcl run` accept and refuse exactly the same values of every numeric learner option.

Each value is written into `training { }` of a small task and checked (`check_source`, as `agclc check`
does), and given to the runtime the way `agcl run` reads a plan's options (`runtime.cli._check_option_types`,
then `DQNConfig.from_options`). The values are the bounds in `agcl_dsl.learners` (at each bound, just inside
and just outside it: the next integer or the next float), values of the wrong type, and probes that do not
read the table (so a bound the table leaves out but the runtime has still shows: `num_envs = 2048`)."""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import pytest

from agcl_dsl.frontend import check_source
from agcl_dsl.learners import LEARNERS, Option
from runtime.cli import _check_option_types
from runtime.dqn import DQNConfig, TrainingOptionError
from tests.agcl_dsl.test_golden_diagnostics import BASE

RUNTIMES = {"dqn": DQNConfig}
NUMERIC = [
    (algorithm, option)
    for algorithm, learner in sorted(LEARNERS.items())
    for option in learner.options
    if option.kind in ("int", "float")
]
PROBES = (-1, 0, 1, 2, 1_024, 1_025, 2_048, 65_537, 10_000_001, 10**9 + 1, 10**13)  # independent of the table
WRONG_TYPE = object()  # marks a value of the wrong type in `_cases`


def _next(option: Option, value: float, direction: int) -> int | float:
    """The next value of the option's type from `value` towards ±∞."""
    if option.kind == "int":
        return int(value) + direction
    return math.nextafter(float(value), direction * math.inf)


def _cases(option: Option) -> Iterator[tuple[object, bool | None]]:
    """(value, whether the table says it is accepted; None: a probe, only agreement is asserted)."""
    cast = int if option.kind == "int" else float
    if option.lo is not None and option.lo_open:
        yield cast(option.lo), False
        yield _next(option, option.lo, +1), True
    elif option.lo is not None:
        yield cast(option.lo), True
        yield _next(option, option.lo, -1), False
    if option.hi is not None:
        yield cast(option.hi), True
        yield _next(option, option.hi, +1), False
        yield _next(option, option.hi, -1), True
    yield True, False  # a bool is no number
    if option.kind == "int":
        yield 2.5, False  # nor a fraction an integer
    for probe in PROBES:
        yield cast(probe), None


def _literal(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value) if isinstance(value, int) else repr(value)


def _language(option: Option, value: object) -> tuple[bool, list[tuple[str, int, int]]]:
    """Whether `agclc check` accepts `option = value;`, and its diagnostics (code, line, col)."""
    written = f"{option.name} = {_literal(value)};"
    result = check_source(BASE.replace("training { ", f"training {{ {written} ", 1), "bounds.agcl")
    found = [(d.code, d.span.line, d.span.col) for d in result.diagnostics if d.span is not None]
    return result.ok and not result.diagnostics, found


def _runtime(algorithm: str, option: Option, value: object) -> tuple[bool, TrainingOptionError | None]:
    """Whether `agcl run` accepts a plan whose options hold `value` (JSON types: the same Python value)."""
    options = {option.name: value}
    try:
        _check_option_types(options)
        RUNTIMES[algorithm].from_options(options)
    except TrainingOptionError as exc:
        return False, exc
    return True, None


@pytest.mark.parametrize(("algorithm", "option"), NUMERIC, ids=[o.name for _, o in NUMERIC])
def test_check_and_run_accept_and_refuse_the_same_values(algorithm, option):
    column = len("training { ") + len(f"{option.name} = ") + 1
    disagree = []
    for value, expected in _cases(option):
        checked, diagnostics = _language(option, value)
        ran, error = _runtime(algorithm, option, value)
        if checked != ran or (expected is not None and checked != expected):
            disagree.append((value, f"table {expected}", f"check {checked}", f"run {ran}"))
            continue
        if not checked:  # each side says so in its own style: the setting's line:col, the option's JSON path
            code = "E026" if isinstance(value, bool) or value == 2.5 and option.kind == "int" else None
            assert [c for c, _, _ in diagnostics] in (["E026"], ["E027"]), (value, diagnostics)
            assert diagnostics[0][1:] == (14, column), (value, diagnostics)
            assert code is None or diagnostics[0][0] == code, (value, diagnostics)
            assert error is not None and error.code == "E213", value
            assert error.path == f"$.training.options.{option.name}", value
    assert disagree == [], option.name


@pytest.mark.parametrize(("algorithm", "option"), NUMERIC, ids=[o.name for _, o in NUMERIC])
def test_every_numeric_option_is_bounded_on_both_sides(algorithm, option):
    assert option.lo is not None and option.hi is not None and option.lo < option.hi


def test_num_envs_is_refused_by_both_above_what_the_runtime_allocates():
    (option,) = (o for _, o in NUMERIC if o.name == "num_envs")
    assert _language(option, 2048)[0] is False
    ran, error = _runtime("dqn", option, 2048)
    assert ran is False and "must lie in [1, 1024], not 2048" in str(error)


def _written(bound: float) -> str:
    return f"10^{round(math.log10(bound))}" if bound >= 1e6 else f"{bound:g}"


def test_the_language_reference_states_the_tables_bounds():
    text = (Path(__file__).parents[2] / "docs" / "language.md").read_text(encoding="utf-8")
    for _, option in NUMERIC:
        lo = ("(" if option.lo_open else "[") + _written(option.lo)
        assert f"| `{option.name}` | {option.kind} | {lo}, {_written(option.hi)}] |" in text, option.name
