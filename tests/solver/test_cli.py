"""`agclc compile`: outputs, --explain, --emit, and user mistakes (exit 2, a diagnostic, nothing written)."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from agcl_dsl.plan import load_plan
from solver.cli import main

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "pogo_stick.agcl"


def _variant(tmp_path: Path, old: str, new: str) -> Path:
    text = EXAMPLE.read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / "task.agcl"
    path.write_text(text.replace(old, new), encoding="utf-8")
    return path


def test_compile_writes_a_loadable_plan_and_explains(tmp_path, capsys):
    out = tmp_path / "deep" / "plan.json"
    assert main(["compile", str(EXAMPLE), "-o", str(out), "--explain"]) == 0
    plan = load_plan(out)
    captured = capsys.readouterr()
    assert captured.out == ""  # stdout carries --emit's output only
    text = captured.err
    per_path = [int(n) for n in re.findall(r"^  path \d+: .* = (\d+)$", text, re.M)]
    (considered,) = re.findall(r"considered: (\d+)", text)
    assert len(per_path) == 3 and int(considered) == sum(per_path) == int(plan.solver.candidates)
    assert "pruned: 0" in text
    assert re.search(r"η-DAG .*: \d+ vertices", text)
    for e in plan.curriculum.edges:
        assert re.search(rf"{e.src}\s+→ {e.dst}\s+sim_t .* J {e.jump:.6f}, β {e.beta:.4f}", text)


def test_emit_dot_and_json(tmp_path, capsys):
    assert main(["compile", str(EXAMPLE), "--emit", "dot"]) == 0
    dot = capsys.readouterr().out
    assert dot.startswith("digraph plan {") and "cluster_dfa" in dot and '"v_target"' in dot
    assert main(["compile", str(EXAMPLE), "--emit", "json", "-o", str(tmp_path / "p.json")]) == 0
    assert capsys.readouterr().out == (tmp_path / "p.json").read_text(encoding="utf-8")


def test_explain_goes_to_stderr_and_emit_alone_to_stdout(capsys):
    assert main(["compile", str(EXAMPLE), "--emit", "dot", "--explain"]) == 0
    captured = capsys.readouterr()
    assert captured.out.startswith("digraph plan {") and captured.out.rstrip().endswith("}")
    assert "considered:" in captured.err and "considered:" not in captured.out


def test_svg_without_graphviz_writes_the_plan_then_exits_2(tmp_path, monkeypatch, capsys):
    import solver.render

    monkeypatch.setattr(solver.render.shutil, "which", lambda name: None)
    out = tmp_path / "plan.json"
    assert main(["compile", str(EXAMPLE), "-o", str(out), "--emit", "svg"]) == 2
    err = capsys.readouterr().err
    # after the warnings of the compile (W103: the cost model's verdict, tests/solver/test_explain.py)
    assert re.search(r"(^|\n)error\[E302\]: --emit svg: SVG output needs Graphviz's `dot` program", err)
    assert "apt-get install graphviz" in err and f"the plan is written all the same: {out}" in err
    assert load_plan(out).curriculum.vertices  # the computed plan is kept


def test_svg_without_graphviz_or_output_stops_before_the_search(monkeypatch, capsys):
    import solver.compile
    import solver.render

    monkeypatch.setattr(solver.render.shutil, "which", lambda name: None)
    monkeypatch.setattr(solver.compile, "compile_model", lambda *a, **k: pytest.fail("searched"))
    assert main(["compile", str(EXAMPLE), "--emit", "svg"]) == 2
    assert "error[E302]" in capsys.readouterr().err


@pytest.mark.parametrize("umask", [0o022, 0o077])
def test_the_plan_file_gets_the_umask_mode(tmp_path, umask):
    import os

    old = os.umask(umask)
    try:
        assert main(["compile", str(EXAMPLE), "-o", str(tmp_path / "plan.json")]) == 0
    finally:
        os.umask(old)
    assert (tmp_path / "plan.json").stat().st_mode & 0o777 == 0o666 & ~umask


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz is not installed")
def test_emit_svg(capsys):
    assert main(["compile", str(EXAMPLE), "--emit", "svg"]) == 0
    assert "<svg" in capsys.readouterr().out


def test_seed_changes_nothing_without_sampling(tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert main(["compile", str(EXAMPLE), "-o", str(a), "--seed", "1"]) == 0
    assert main(["compile", str(EXAMPLE), "-o", str(b), "--seed", "1"]) == 0
    assert a.read_bytes() == b.read_bytes()


@pytest.mark.parametrize(
    ("old", "new", "code", "at"),  # at: the text on the line the diagnostic must name
    [
        ("trees.inv >= 2,", "trees.inv >= 2, rocks.inv >= 3,", "E103", "oomdp {"),
        ("eta = 0.3;", "eta = 0.01;", "E104", "eta = 0.01;"),
        ("trees.env = 4;", "trees.env = 1;", "E103", "target {"),
        ("eta = 0.3;", "eta = 0.3; max_tasks = 2;", "E105", "max_tasks = 2;"),
        ("150;\n  step_reward = -1;", "10000;\n  step_reward = -1e15;", "E027", "step_reward = -1e15;"),
    ],
)
def test_user_mistakes_exit_2_and_write_nothing(tmp_path, capsys, old, new, code, at):
    src = _variant(tmp_path, old, new)
    text = src.read_text(encoding="utf-8")
    line = text[: text.index(at)].count("\n") + 1
    out = tmp_path / "plan.json"
    assert main(["compile", str(src), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"{src}:{line}:" in err and f"error[{code}]" in err
    assert "Traceback" not in err
    assert not out.exists()


def test_paper_jump_prints_the_tie_warning(tmp_path, capsys):
    src = _variant(tmp_path, "jump = smooth", "jump = paper")
    assert main(["compile", str(src), "-o", str(tmp_path / "p.json")]) == 0
    assert "warning[W101]" in capsys.readouterr().err


def test_kind_and_jump_overrides(tmp_path, capsys):
    out = tmp_path / "seq.json"
    assert main(["compile", str(EXAMPLE), "-o", str(out), "--kind", "sequence", "--jump", "paper"]) == 0
    plan = load_plan(out)
    assert plan.curriculum.kind == "sequence" and plan.curriculum.jump == "paper"
    assert "warning[W101]" in capsys.readouterr().err


def test_set_and_noise_seed_reach_the_plan_and_mistakes_exit_2(tmp_path, capsys):
    out = tmp_path / "p.json"
    assert main(["compile", str(EXAMPLE), "-o", str(out), "--set", "lr=0.0005", "--set", "budget=7777"]) == 0
    plan = load_plan(out)
    assert dict(plan.training.options)["lr"] == 0.0005 and plan.training.budget == 7777
    bad = tmp_path / "bad.json"
    assert main(["compile", str(EXAMPLE), "-o", str(bad), "--set", "gama=0.9"]) == 2
    assert "did you mean 'gamma'" in capsys.readouterr().err and not bad.exists()
    assert main(["compile", str(EXAMPLE), "-o", str(bad), "--noise-seed", "3"]) == 2
    assert "declares no noise" in capsys.readouterr().err and not bad.exists()
    noisy = EXAMPLE.parent / "pogo_noisy.agcl"
    texts = []
    for seed in (3, 3, 4):
        assert main(["compile", str(noisy), "--emit", "json", "--noise-seed", str(seed)]) == 0
        texts.append(capsys.readouterr().out)
    assert texts[0] == texts[1] != texts[2]  # another draw per seed, the same for the same seed


def test_a_model_without_parameters_compiles(tmp_path):
    src = tmp_path / "bare.agcl"
    src.write_text(
        'task bare "two events, nothing to vary"\n'
        "oomdp { class c { } }\n"
        'propositions { a = event "a"; b = event "b"; }\n'
        "objective F a & F b;\n"
        "target { initial { } }\n"
        'environment "agcl/Crafting-v0" { }\n'
        "curriculum graph { eta = 0.5; }\n",
        encoding="utf-8",
    )
    for kind in ("graph", "sequence"):
        out = tmp_path / f"{kind}.json"
        assert main(["compile", str(src), "-o", str(out), "--kind", kind]) == 0
        plan = load_plan(out)
        assert all(e.jump == 0.0 for e in plan.curriculum.edges)
        assert sum(e.beta for e in plan.curriculum.in_edges("target")) == pytest.approx(1.0)
