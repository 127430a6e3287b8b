"""Bounded work on any input (issue #12, items 7 and 8): each reported input compiles within a stated time to
a plan or stops with a limit error (a code, the construct's span, a hint naming what raises the limit; exit 2,
nothing written), and a wide integer range compiles without listing its values to the plan its listed
small-range counterpart gives."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from agcl_dsl.diagnostics import AgclError
from agcl_dsl.frontend import load_model
from solver.cli import main
from solver.compile import compile_model

ROOT = Path(__file__).resolve().parents[2]
POGO = (ROOT / "examples" / "pogo_stick.agcl").read_text()
TURTLEBOT = (ROOT / "examples" / "turtlebot.agcl").read_text()
BOUND_S = 10.0  # generous: each takes 1–3 s on the shared machine


def _with_classes(text: str, classes: dict[str, int], extra: str = "") -> str:
    """The pogo-stick task with classes `name { n: int in [0, hi]; }` (target n = hi), more settings."""
    decl = "".join(f"  class {c} {{ n: int in [0, {hi}]; }}\n" for c, hi in classes.items())
    target = "".join(f" {c}.n = {hi};" for c, hi in classes.items())
    text = _sub(
        text,
        "  class crafting_table { env: int in [0, 1]; }\n",
        "  class crafting_table { env: int in [0, 1]; }\n" + decl,
    )
    text = _sub(text, "crafting_table.env = 1;", "crafting_table.env = 1;" + target, 1)
    return _sub(text, "candidates = all;", "candidates = all; " + extra)


def _sub(text: str, old: str, new: str, count: int = -1) -> str:
    """text with `old` replaced, which must be there (a layout change of the examples must not make a test
    quietly test the unchanged file)."""
    assert old in text, f"{old!r} is not in the example any more"
    return text.replace(old, new, count)


def _load(tmp_path: Path, text: str, name: str = "task.agcl"):
    path = tmp_path / name
    path.write_text(text)
    return load_model(path)


def _timed_compile(model, **kw):
    start = time.perf_counter()
    try:
        return compile_model(model, **kw), time.perf_counter() - start
    except AgclError as e:
        return e, time.perf_counter() - start


def _values(compiled, ref: str) -> list[float]:
    return [dict(v.initial)[ref] for v in compiled.plan.curriculum.vertices]


@pytest.mark.parametrize(
    "classes, extra",
    [
        ({"big": 10**15}, ""),  # one parameter over [0, 10^15]
        ({"big": 10**6}, "max_tasks = 50;"),
        ({f"c{i}": 10**6 for i in range(12)}, ""),  # 12 classes over [0, 10^6]
    ],
)
def test_wide_integer_ranges_compile_within_the_bound(tmp_path, classes, extra):
    got, took = _timed_compile(_load(tmp_path, _with_classes(POGO, classes, extra)))
    assert not isinstance(got, AgclError), got
    assert took < BOUND_S
    ref = f"{next(iter(classes))}.n"
    hi = next(iter(classes.values()))
    values = _values(got, ref)
    assert values[-1] == hi and all(0 <= v <= hi and float(v).is_integer() for v in values)
    # the smooth score spreads the sources between the origin and the target: not all at one end
    assert min(values[:-1]) > 0 and max(values[:-1]) < hi


def test_a_wide_range_gives_the_plan_of_the_same_range_listed(tmp_path):
    model = _load(tmp_path, _with_classes(POGO, {"big": 40}))
    listed = compile_model(model, value_limit=64)  # 41 values: listed, min-plus elimination
    wide = compile_model(model, value_limit=8)  # the same range as an interval: the descent
    assert not listed.instance.is_wide() and wide.instance.is_wide()
    shape = lambda c: ([(v.id, v.initial) for v in c.plan.curriculum.vertices], c.plan.curriculum.edges)  # noqa: E731
    assert shape(wide) == shape(listed)
    assert wide.plan.solver.objective == listed.plan.solver.objective


def _limit_error(model, **kw) -> AgclError:
    got, took = _timed_compile(model, **kw)
    assert isinstance(got, AgclError), "expected a limit error"
    assert took < BOUND_S
    return got


def test_samples_per_node_over_the_value_limit_is_refused_before_sampling(tmp_path):
    model = _load(tmp_path, _sub(TURTLEBOT, "samples_per_node = 25", "samples_per_node = 1000000"))
    e = _limit_error(model)
    assert e.code == "E107" and "samples_per_node = 1,000,000" in e.message
    assert e.span is not None and e.span == model.span("curriculum.samples_per_node")
    assert any("--value-limit" in h for h in e.diagnostics[0].hints)


def test_many_propositions_with_any_events_per_step_are_refused_before_the_letters(tmp_path):
    props = "".join(f'  p{i} = event "e{i}";\n' for i in range(24))
    text = (
        'task t "any order"\noomdp { class world_size { width: int in [6, 12]; height: int in [6, 12]; } }\n'
        f"propositions {{\n{props}}}\nobjective F p0 & F p1;\n"
        "target { initial { world_size.width = 12; world_size.height = 12; } }\n"
        'environment "agcl/Crafting-v0" { max_steps = 150; step_reward = -1; goal_reward = 1000;'
        " events_per_step = any; }\ncurriculum graph { eta = 0.3; }\n"
    )
    model = _load(tmp_path, text)
    e = _limit_error(model)
    assert e.code == "E107" and "16,777,216 letters" in e.message
    assert e.span == model.span("environment.events_per_step")
    assert any("events_per_step" in h for h in e.diagnostics[0].hints)


def test_a_world_too_small_for_every_task_stops_at_once(tmp_path):
    text = _sub(
        POGO, "width: int in [6, 12]; height: int in [6, 12]", "width: int in [2, 4]; height: int in [2, 4]"
    )
    text = _sub(
        text,
        "world_size.width = 12;\n    world_size.height = 12;",
        "world_size.width = 4;\n    world_size.height = 4;",
    )
    e = _limit_error(_load(tmp_path, text))
    assert e.code == "E103" and "can build no task at DFA node" in e.message


def test_cli_limits_exit_2_and_write_nothing(tmp_path, capsys):
    wide = tmp_path / "wide.agcl"
    wide.write_text(_with_classes(POGO, {"big": 10**15}))
    out = tmp_path / "plan.json"
    assert main(["compile", str(wide), "-o", str(out)]) == 0 and out.exists()
    out.unlink()
    assert main(["compile", str(wide), "-o", str(out), "--value-limit", "10", "--kind", "sequence"]) == 0
    out.unlink()
    samples = tmp_path / "samples.agcl"
    samples.write_text(_sub(TURTLEBOT, "samples_per_node = 25", "samples_per_node = 100"))
    assert main(["compile", str(samples), "-o", str(out)]) == 2 and not out.exists()
    assert "E107" in capsys.readouterr().err
    assert main(["compile", str(samples), "-o", str(out), "--value-limit", "100", "--seed", "1"]) == 0
    with pytest.raises(SystemExit) as stop:
        main(["compile", str(samples), "--value-limit", "0"])
    assert stop.value.code == 2


@pytest.mark.parametrize(
    "old, new, words",
    [
        ("candidates = all;", "candidates = fraction 0.5 seed 1;", "`candidates = fraction`"),
        ("candidates = all;", "candidates = all; require { big.n >= 5 };", "task patterns"),
    ],
)
def test_what_would_list_an_interval_is_refused(tmp_path, old, new, words):
    model = _load(tmp_path, _sub(_with_classes(POGO, {"big": 10**6}), old, new))
    e = _limit_error(model)
    assert e.code == "E107" and words in e.message
    assert any("--value-limit" in h for h in e.diagnostics[0].hints)
