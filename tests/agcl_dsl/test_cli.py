"""agclc through main(argv): exit codes, output streams, extra commands; one real subprocess."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from agcl_dsl import __version__
from agcl_dsl.cli import Command, main
from agcl_dsl.clitools import EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_USER, MissingDependency, require_module
from agcl_dsl.diagnostics import AgclError, Diagnostic, UserError

ROOT = Path(__file__).parents[2]
POGO = ROOT / "examples" / "pogo_stick.agcl"
BROKEN = 'task t "x"\noomdp { class a { n: int in [0, 1]; } }\nobjective F b;\n'


@pytest.fixture()
def broken(tmp_path):
    path = tmp_path / "broken.agcl"
    path.write_text(BROKEN)
    return path


def test_check_ok(capsys):
    assert main(["check", str(POGO)]) == 0
    out, err = capsys.readouterr()
    assert out == f"{POGO}: ok\n" and err == ""


def test_check_reports_every_error_and_exits_2(broken, capsys):
    assert main(["check", str(broken)]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert f"{broken}:3:13: error[E012]: proposition 'b' is used in the objective but not declared" in err
    assert " 3 | objective F b;\n   |             ^\n" in err
    assert "missing 'propositions' section" in err and "missing 'target' section" in err
    assert err.rstrip().endswith("4 errors, 0 warnings")


def test_warnings_print_but_exit_0(tmp_path, capsys):
    path = tmp_path / "w.agcl"
    path.write_text(POGO.read_text().replace("agcl/Crafting-v0", "other/Env-v0"))
    assert main(["check", str(path)]) == 0
    assert "warning[W002]" in capsys.readouterr().err


def test_fmt_prints_canonical_text_and_check_compares(tmp_path, capsys):
    assert main(["fmt", str(POGO)]) == 0
    canonical = capsys.readouterr().out
    assert canonical.startswith("// The paper's gridworld")  # comments are kept
    assert '\ntask pogo_stick "Collect 2 trees' in canonical
    assert main(["fmt", "--check", str(POGO)]) == 0  # the shipped example is canonical
    path = tmp_path / "messy.agcl"
    path.write_text(canonical.replace("; ", ";\n  "))
    assert main(["fmt", "--check", str(path)]) == 1
    assert capsys.readouterr().out == ""


def test_fmt_refuses_a_syntax_error(tmp_path, capsys):
    path = tmp_path / "s.agcl"
    path.write_text('task t "x" objective F a')
    assert main(["fmt", str(path)]) == 2
    assert "error[E003]: unexpected end of file" in capsys.readouterr().err


def test_dfa_text_and_json(capsys):
    assert main(["dfa", str(POGO)]) == 0
    text = capsys.readouterr().out
    assert "states: 8" in text
    assert main(["dfa", str(POGO), "--format", "json"]) == 0
    assert len(json.loads(capsys.readouterr().out)["accepting"]) >= 1


def test_dfa_state_limit_is_a_user_error(capsys):
    assert main(["dfa", str(POGO), "--state-limit", "2"]) == 2
    err = capsys.readouterr().err
    assert "error[E052]" in err and "state limit of 2 states" in err


def _eventualities(tmp_path, k: int):
    path = tmp_path / f"f{k}.agcl"
    classes = " ".join(f"class c{i} {{ env: int in [0, 1]; inv: int in [0, 1]; }}" for i in range(k))
    props = " ".join(f"p{i} = collect c{i};" for i in range(k))
    initial = " ".join(f"c{i}.env = 1; c{i}.inv = 0;" for i in range(k))
    objective = " & ".join(f"F p{i}" for i in range(k))
    path.write_text(
        f'task t "x" oomdp {{ {classes} }} propositions {{ {props} }} objective {objective};'
        f' target {{ initial {{ {initial} }} }} environment "agcl/Crafting-v0" {{ max_steps = 150; }}'
    )
    return path


def test_state_limit_raises_the_limit_of_check_and_dfa(tmp_path, capsys):
    path = _eventualities(tmp_path, 8)  # 256 states (257 progression states)
    assert main(["check", str(path), "--state-limit", "100"]) == 2
    assert "state limit of 100 states" in capsys.readouterr().err
    assert main(["check", str(path), "--state-limit", "300"]) == 0
    capsys.readouterr()
    assert main(["dfa", str(path), "--state-limit", "100"]) == 2
    capsys.readouterr()
    assert main(["dfa", str(path), "--state-limit", "300"]) == 0
    assert "states: 256" in capsys.readouterr().out


def test_extra_commands_get_the_state_limit(tmp_path, capsys):
    from agcl_dsl.frontend import load_model

    path = _eventualities(tmp_path, 8)
    extra = Command(
        "load",
        "load",
        lambda p: p.add_argument("file"),
        lambda a: load_model(a.file, a.state_limit).dfa.num_states,
    )
    assert main(["load", str(path), "--state-limit", "100"], extra_commands=(extra,)) == 2
    assert main(["load", str(path), "--state-limit", "300"], extra_commands=(extra,)) == 256
    with pytest.raises(SystemExit):
        main(["fmt", str(POGO), "--state-limit", "300"])  # fmt builds no DFA


def test_state_limit_must_be_positive(capsys):
    with pytest.raises(SystemExit) as info:
        main(["check", str(POGO), "--state-limit", "0"])
    assert info.value.code == 2 and "expected an integer >= 1" in capsys.readouterr().err


def test_version(capsys):
    from importlib.metadata import version

    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0 and capsys.readouterr().out.strip() == f"agclc {__version__}"
    assert __version__ == version("agcl")  # from the package metadata, not a second copy


def test_fmt_in_place_rewrites_the_file_and_keeps_its_mode(tmp_path, capsys):
    assert main(["fmt", str(POGO)]) == 0
    canonical = capsys.readouterr().out
    path = tmp_path / "messy.agcl"
    path.write_text(canonical.replace("\n", "   \n"))  # trailing blanks everywhere
    path.chmod(0o640)
    assert main(["fmt", "--check", str(path)]) == 1
    assert main(["fmt", "--in-place", str(path)]) == 0
    assert path.read_text() == canonical and (path.stat().st_mode & 0o777) == 0o640
    assert "reformatted" in capsys.readouterr().err
    assert main(["fmt", "--check", str(path)]) == 0
    before = path.stat().st_mtime_ns
    assert main(["fmt", "--in-place", str(path)]) == 0  # canonical already: not rewritten
    assert path.stat().st_mtime_ns == before and capsys.readouterr().err == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["messy.agcl"]  # no temporary file left


def test_fmt_checks_and_rewrites_several_files(tmp_path, capsys):
    canonical = POGO.read_text()
    paths = [tmp_path / name for name in ("a.agcl", "b.agcl", "c.agcl")]
    paths[0].write_text(canonical)
    for path in paths[1:]:
        path.write_text(canonical.replace("\n", "  \n"))
    assert main(["fmt", "--check", *map(str, paths)]) == 1
    err = capsys.readouterr().err
    assert f"{paths[1]}: not in canonical form" in err and f"{paths[2]}: not in canonical form" in err
    assert str(paths[0]) not in err
    assert main(["fmt", "-i", *map(str, paths)]) == 0
    assert [p.read_text() for p in paths] == [canonical] * 3


def test_fmt_prints_one_file_at_a_time(capsys):
    assert main(["fmt", str(POGO), str(POGO)]) == 2
    assert "error[E301]" in capsys.readouterr().err


def test_fmt_check_and_in_place_exclude_each_other(tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        main(["fmt", "--check", "--in-place", str(POGO)])
    assert info.value.code == 2 and "not allowed with" in capsys.readouterr().err


@pytest.mark.parametrize("umask", [0o022, 0o002, 0o077])
def test_new_files_get_the_umask_mode(tmp_path, umask):
    import os

    from agcl_dsl.files import write_atomic

    old = os.umask(umask)
    try:
        write_atomic(tmp_path / "out.json", "{}")
    finally:
        os.umask(old)
    assert ((tmp_path / "out.json").stat().st_mode & 0o777) == 0o666 & ~umask
    assert (tmp_path / "out.json").read_text() == "{}"


def _boom(args):
    raise RuntimeError("boom")


def _user_mistake(args):
    raise AgclError([Diagnostic("E300", "error", "a mistake of the user's", None, ("fix it",))])


def _bare_value_error(args):
    raise ValueError("a bug that happens to be a ValueError")


def _located_mistake(args):
    raise UserError("must be positive", code="E213", file="plan.json", path="$.training.budget", hints=("h",))


def _ctrl_c(args):
    raise KeyboardInterrupt


EXTRA = (
    Command("boom", "fails", lambda p: None, _boom),
    Command("mistake", "raises AgclError", lambda p: None, _user_mistake),
    Command("valueerror", "a bug", lambda p: None, _bare_value_error, checks=False),
    Command("located", "a UserError with a path", lambda p: None, _located_mistake, checks=False),
    Command("ctrlc", "interrupted", lambda p: None, _ctrl_c, checks=False),
)


def test_a_bare_value_error_is_internal_and_a_user_error_is_the_users(capsys):
    assert main(["valueerror"], extra_commands=EXTRA) == EXIT_INTERNAL
    err = capsys.readouterr().err
    assert "internal error (ValueError: a bug" in err and "--debug" in err and "Traceback" not in err
    assert main(["located"], extra_commands=EXTRA) == EXIT_USER
    assert capsys.readouterr().err.startswith(
        "error[E213]: plan.json: $.training.budget: must be positive\n  = hint: h"
    )
    assert main(["ctrlc"], extra_commands=EXTRA) == EXIT_INTERRUPTED
    assert capsys.readouterr().err.strip() == "agclc: interrupted"


def test_a_missing_module_is_a_missing_dependency(monkeypatch):
    monkeypatch.setitem(sys.modules, "json", None)  # `import json` now raises ImportError
    with pytest.raises(MissingDependency) as info:
        require_module("json", "--option", "pip install json")
    assert info.value.path == "--option" and info.value.hints == ("pip install json",)
    assert info.value.code == "E302"


def test_extra_commands_and_exit_codes(capsys):
    assert main(["mistake"], extra_commands=EXTRA) == 2
    assert capsys.readouterr().err.startswith("error[E300]: a mistake of the user's\n  = hint: fix it")
    assert main(["boom"], extra_commands=EXTRA) == 70
    err = capsys.readouterr().err
    assert "internal error (RuntimeError: boom); please report" in err and "Traceback" not in err
    assert main(["--debug", "boom"], extra_commands=EXTRA) == 70
    assert "Traceback" in capsys.readouterr().err


def test_subprocess_user_error_exits_2_without_traceback(broken):
    proc = subprocess.run(
        [sys.executable, "-m", "agcl_dsl.cli", "check", str(broken)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2
    assert "error[E012]" in proc.stderr and "Traceback" not in proc.stderr
