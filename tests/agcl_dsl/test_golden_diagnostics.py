"""Golden diagnostics: each row breaks one thing in a small valid task and names the exact diagnostic expected
(code, line, column, message). BASE checks clean as written, so each diagnostic comes from the edit."""

import pytest

from agcl_dsl.diagnostics import render_all
from agcl_dsl.frontend import check_file, check_source

BASE = """\
task golden "a small valid task"
oomdp {
  class trees { env: int in [0, 2]; inv: int in [0, 2]; }
  class rocks { env: int in [0, 2]; inv: int in [0, 2]; }
}
propositions {
  tree = collect trees;
  rock = event "mine" requires rocks.env >= 1 effect rocks.env -= 1, rocks.inv += 1;
}
objective F tree & F rock;
target { initial { trees.env = 2; trees.inv = 0; rocks.env = 2; rocks.inv = 0; } }
environment "agcl/Crafting-v0" { max_steps = 150; }
curriculum graph { eta = 0.3; jump = smooth; }
training { threshold = success 0.8 over 40 episodes; }
"""

# (code, text to replace in BASE, replacement, line, column, message)
CASES = [
    ("E001", "F tree & F rock;", "F tree & & F rock;", 10, 20, "unexpected '&'"),
    ("E001", "max_steps = 150;", "max_steps 150;", 12, 44, "unexpected number '150'"),
    ("E003", "40 episodes; }", "40 episodes;", 14, 53, "unexpected end of file"),
    ("E002", "max_steps = 150;", "max_steps = 150 $;", 12, 50, "unexpected character '$'"),
    ("E006", "max_steps = 150;", "max_steps = 1e400;", 12, 46, "number 1e400 is too large"),
    (
        "E006",
        "max_steps = 150;",
        "max_steps = 12345678901234567890;",
        12,
        46,
        "number 12345678901234567890 is too large",
    ),
    ("E010", "collect trees", "collect tres", 7, 18, "undefined class 'tres'"),
    ("E011", "rocks.env >= 1", "rocks.evn >= 1", 8, 38, "class 'rocks' has no parameter 'evn'"),
    ("E012", "F rock;", "F rok;", 10, 22, "proposition 'rok' is used in the objective but not declared"),
    ("E013", "class rocks", "class trees", 4, 9, "duplicate class 'trees'"),
    (
        "E014",
        "inv: int in [0, 2]; }",
        "env: int in [0, 2]; }",
        3,
        37,
        "duplicate parameter 'env' in class 'trees'",
    ),
    ("E015", "rock = event", "tree = event", 8, 3, "duplicate proposition 'tree'"),
    (
        "E016",
        "objective F tree & F rock;",
        "objective F tree & F rock;\nobjective F tree;",
        11,
        1,
        "duplicate 'objective' section",
    ),
    (
        "E017",
        'environment "agcl/Crafting-v0" { max_steps = 150; }',
        "",
        1,
        1,
        "missing 'environment' section",
    ),
    ("E018", "eta = 0.3;", "eta = 0.3; eta = 0.4;", 13, 31, "'eta' is set twice in the curriculum block"),
    (
        "E018",
        "trees.inv = 0;",
        "trees.inv = 0; trees.inv = 1;",
        11,
        50,
        "'trees.inv' is given twice in the target block",
    ),
    ("E019", "jump = smooth;", "jumps = smooth;", 13, 31, "unknown curriculum setting 'jumps'"),
    ("E019", "training { th", "training { budgt = 10000; th", 14, 12, "unknown training setting 'budgt'"),
    ("E019", "training { th", "training { algoritm = dqn; th", 14, 12, "unknown training setting 'algoritm'"),
    (
        "E019",
        "training { th",
        "training { learning_rate = 0.1; th",
        14,
        12,
        "unknown training setting 'learning_rate'",
    ),
    (
        "E019",
        "max_steps = 150;",
        "max_step = 150;",
        12,
        34,
        "environment \"agcl/Crafting-v0\" has no setting 'max_step'",
    ),
    (
        "E020",
        "env: int in [0, 2]; inv",
        "env: integer in [0, 2]; inv",
        3,
        22,
        "unknown parameter type 'integer'",
    ),
    ("E021", "[0, 2]", "[0.5, 2]", 3, 30, "the bound 0.5 of int parameter 'trees.env' is not an integer"),
    ("E022", "[0, 2]", "[2, 0]", 3, 33, "the range [2, 0] of 'trees.env' is empty"),
    (
        "E023",
        "trees.env = 2;",
        "trees.env = 3;",
        11,
        32,
        "target value 3 of 'trees.env' is outside its range [0, 2]",
    ),
    (
        "E024",
        "rocks.env >= 1",
        "rocks.env >= 1.5",
        8,
        45,
        "'rocks.env' is an int parameter but 1.5 is not an integer",
    ),
    ("E025", "rocks.inv = 0;", "", 11, 1, "the target's initial state has no value for rocks.inv"),
    ("E026", "eta = 0.3;", "eta = high;", 13, 26, "'eta' expects a number, not the name 'high'"),
    (
        "E026",
        "training { th",
        "training { double_dqn = maybe; th",
        14,
        25,
        "'double_dqn' expects true or false, not the name 'maybe'",
    ),
    (
        "E026",
        "training { th",
        'training { hidden = "64,x"; th',
        14,
        21,
        "'hidden' expects layer widths such as \"64,64\", not a string",
    ),
    ("E027", "training { th", "training { gamma = 2; th", 14, 20, "'gamma' must be at most 1, not 2"),
    ("E027", "eta = 0.3;", "eta = -0.3;", 13, 26, "'eta' must be at least 0, not -0.3"),
    (
        "E027",
        "max_steps = 150;",
        "max_steps = 150; events_per_step = 0;",
        12,
        69,
        "'events_per_step' must be at least 1, not 0",
    ),
    (
        "E027",
        "max_steps = 150;",
        "max_steps = 1000000; step_reward = -1e13;",
        12,
        69,
        "step_reward = -1e+13 makes an episode's return too large for the learner's float32 values: "
        "max_steps × |step_reward| + |goal_reward| = 1e+06 × 1e+13 + 1000 = 1e+19, over the bound of 1e+18",
    ),
    (
        "E027",
        "max_steps = 150; }\ncurriculum graph { eta = 0.3; jump = smooth; }\ntraining { th",
        "max_steps = 150; goal_reward = 1e9; }\ncurriculum graph { eta = 0.3; jump = smooth; }\n"
        "training { reward_scale = 1e12; th",
        14,
        27,
        "reward_scale = 1e+12 is too large for these rewards: the learner sees an episode's return, up to "
        "max_steps × |step_reward| + |goal_reward| = 150 × 1 + 1e+09 = 1e+09, times 1e+12: 1e+21, over the "
        "bound of 1e+18",
    ),
    (
        "E027",
        "training { th",
        "training { num_envs = 2048; th",
        14,
        23,
        "'num_envs' must be at most 1024, not 2048",
    ),
    (
        "E027",
        "training { th",
        "training { reward_scale = 1e15; th",
        14,
        27,
        "'reward_scale' must be at most 1e+12, not 1000000000000000",
    ),
    (
        "E027",
        "success 0.8",
        "success 1.5",
        14,
        32,
        "the success level of 'threshold' must be at most 1, not 1.5",
    ),
    ("E028", "jump = smooth;", "jump = smoth;", 13, 38, "unknown jump 'smoth'"),
    ("E028", "training { th", "training { algorithm = ppo; th", 14, 24, "unknown algorithm 'ppo'"),
    ("E028", "curriculum graph", "curriculum tree", 13, 12, "unknown curriculum kind 'tree'"),
    (
        "E030",
        "class rocks",
        "distractor class rocks",
        8,
        32,
        "proposition 'rock' refers to distractor class 'rocks'",
    ),
    (
        "E031",
        "class trees { env: int in [0, 2]; inv:",
        "class trees { env: int in [0, 2]; held:",
        7,
        18,
        "`collect trees` needs class 'trees' to have parameters env and inv (missing: inv)",
    ),
    (
        "E032",
        "rocks.inv += 1",
        "rocks.inv += 3",
        8,
        3,
        "effect `rocks.inv += 3` of proposition 'rock' can take rocks.inv to 3, outside its range [0, 2]",
    ),
    (
        "E033",
        '"mine"',
        '"collect trees"',
        8,
        3,
        "propositions 'tree' and 'rock' share the event \"collect trees\"",
    ),
    (
        "E036",
        "eta = 0.3;",
        "min_tasks = 3; max_tasks = 2;",
        13,
        20,
        "min_tasks = 3 is greater than max_tasks = 2",
    ),
    (
        "E037",
        "tree = collect trees;",
        "F = collect trees;",
        7,
        3,
        "'F' is an LTLf keyword and cannot name a proposition",
    ),
    (
        "E039",
        "training { th",
        "training { hindsight = true; th",
        14,
        24,
        'the training option hindsight moves a goal, and environment "agcl/Crafting-v0" has none to move',
    ),
    (
        "E038",
        "class rocks { env: int in [0, 2]; inv: int in [0, 2]; }",
        "class rocks { env: int in [0, 2]; inv: int in [0, 2]; }\n  noise gaussian { seed = 1; }",
        5,
        3,
        "the noise block needs a 'sigma' setting",
    ),
    (
        "W001",
        "rocks.inv += 1;",
        'rocks.inv += 1;\n  gem = event "gem";',
        9,
        3,
        "proposition 'gem' is declared but not used in the objective",
    ),
    ("W002", '"agcl/Crafting-v0"', '"agcl/Crafting-v9"', 12, 13, 'unknown environment "agcl/Crafting-v9"'),
    (
        "W003",
        "rocks.env >= 1",
        "rocks.env >= 3",
        8,
        3,
        "event \"mine\" of proposition 'rock' can never happen from the target's initial state",
    ),
]


def test_the_base_task_checks_clean():
    result = check_source(BASE, "golden.agcl")
    assert result.diagnostics == ()
    assert result.model is not None


@pytest.mark.parametrize(("code", "old", "new", "line", "col", "message"), CASES, ids=[c[0] for c in CASES])
def test_golden_diagnostic(code, old, new, line, col, message):
    assert old in BASE
    result = check_source(BASE.replace(old, new, 1), "golden.agcl")
    found = [(d.code, d.span.line, d.span.col, d.message) for d in result.diagnostics if d.span is not None]
    assert (code, line, col, message) in found
    if code.startswith("E"):
        assert result.model is None
    else:
        assert result.model is not None and not result.errors


# (text to replace in BASE, replacement, the first hint of its diagnostic)
HINTS = [
    ("training { th", "training { budgt = 10000; th", "did you mean 'budget'?"),
    ("training { th", "training { algoritm = dqn; th", "did you mean 'algorithm'?"),
    ("training { th", "training { gama = 0.9; th", "did you mean 'gamma'?"),
    (
        "training { th",
        "training { max_step = 150; th",
        "'max_steps' is an environment setting: set it in `environment { }`",
    ),
    ("training { th", "training { algorithm = dqm; th", "did you mean 'dqn'?"),
    ("max_steps = 150;", "max_step = 150;", "did you mean 'max_steps'?"),
]


@pytest.mark.parametrize(("old", "new", "hint"), HINTS)
def test_a_typo_gets_a_did_you_mean(old, new, hint):
    assert old in BASE
    (d,) = check_source(BASE.replace(old, new, 1), "golden.agcl").diagnostics
    assert d.hints[0] == hint


def test_an_empty_file_is_a_diagnostic():
    for text in ("", "  \n\t\n"):
        result = check_source(text, "empty.agcl")
        assert [(d.code, d.message) for d in result.diagnostics] == [("E005", "the file is empty")]


def test_non_utf8_bytes_are_a_diagnostic(tmp_path):
    path = tmp_path / "latin1.agcl"
    path.write_bytes(BASE.replace("a small valid task", "caf\xe9").encode("latin-1"))
    (d,) = check_file(path).diagnostics
    assert (d.code, d.span.line, d.span.col) == ("E004", 1, 17)
    assert d.message == "the file is not valid UTF-8 (byte 0xe9 at offset 16)"


def test_deep_nesting_is_a_diagnostic():
    parenthesised = "(" * 5000 + "tree" + ")" * 5000  # parentheses add no depth to the tree
    assert check_source(BASE.replace("F tree & F rock", f"F {parenthesised} & F rock"), "p.agcl").ok
    deep = "F(" * 5000 + "tree" + ")" * 5000
    result = check_source(BASE.replace("F tree & F rock", f"{deep} & F rock"), "deep.agcl")
    assert [d.code for d in result.diagnostics] == ["E007"]
    chain = " & ".join(["F tree"] * 3000)
    result = check_source(BASE.replace("F tree & F rock", f"{chain} & F rock"), "long.agcl")
    assert [d.code for d in result.diagnostics] == ["E007"]


def test_all_errors_of_a_file_are_reported_in_one_run():
    broken = (
        BASE.replace("collect trees", "collect tres")
        .replace("F rock;", "F rok;")
        .replace("eta = 0.3", "eta = -1")
    )
    codes = [d.code for d in check_source(broken, "many.agcl").diagnostics]
    assert {"E010", "E012", "E027"} <= set(codes)


@pytest.mark.parametrize(("code", "old", "new", "line", "col", "message"), CASES, ids=[c[0] for c in CASES])
def test_every_golden_diagnostic_has_a_hint(code, old, new, line, col, message):
    result = check_source(BASE.replace(old, new, 1), "golden.agcl")
    (d,) = [d for d in result.diagnostics if d.code == code and (d.span.line, d.span.col) == (line, col)]
    assert d.hints and all(h.strip() for h in d.hints)


@pytest.mark.parametrize(
    ("code", "old", "new", "hint"),
    [
        ("E010", "collect trees", "collect tres", "declared classes: rocks, trees"),
        ("E011", "rocks.env >= 1", "rocks.envv >= 1", "'rocks' (line 4) declares: env, inv"),
        ("E023", "trees.env = 2;", "trees.env = 7;", "declared `int in [0, 2]` at line 3"),
        ("E024", "trees.env = 2;", "trees.env = 1.5;", "write an integer such as 2, or declare 'trees.env'"),
        ("E026", "eta = 0.3;", "eta = high;", "docs/language.md lists the form"),
        ("E027", "eta = 0.3;", "eta = -0.3;", "docs/language.md lists the bounds"),
    ],
)
def test_the_common_codes_give_useful_hints(code, old, new, hint):
    result = check_source(BASE.replace(old, new, 1), "golden.agcl")
    (d,) = [d for d in result.diagnostics if d.code == code]
    assert any(hint in h for h in d.hints), d.hints


@pytest.mark.parametrize(
    "keyword", ["objective", "propositions", "environment", "training", "oomdp", "target"]
)
def test_a_misspelt_section_keyword_gets_a_did_you_mean(keyword):
    misspelt = keyword[:2] + keyword[3:]  # one letter dropped
    text = BASE.replace(f"\n{keyword} ", f"\n{misspelt} ", 1)
    d = check_source(text, "golden.agcl").diagnostics[0]
    assert d.code == "E001" and d.message == f"unexpected name '{misspelt}'"
    assert d.hints[0] == f"did you mean '{keyword}'?"


@pytest.mark.parametrize("odd", ["\r", "\f", "\v", "\u2028", "\u2029", "\x1c", "\x85", "\r\n"])
def test_the_excerpt_shows_the_line_that_was_counted(tmp_path, odd):
    """Characters `str.splitlines` breaks at are not line ends (only "\\n" is): not in the excerpt either."""
    text = BASE.replace('task golden "a small valid task"', f'task golden "a small valid task" /* a{odd}b */')
    text = text.replace("F tree & F rock", "F tree & F rok")
    path = tmp_path / "odd.agcl"
    path.write_bytes(text.encode())
    (d,) = [d for d in check_file(path).diagnostics if d.code == "E012"]
    expected_line = 10 + ("\n" in odd)
    assert (d.span.line, d.span.col) == (expected_line, 22)
    for rendered in (render_all([d]), render_all([d], text)):  # read from the file, or given
        head, source_line, carets = rendered.splitlines()[:3]
        assert head.startswith(f"{path}:{expected_line}:22:")
        assert source_line == f" {expected_line} | objective F tree & F rok;"
        assert carets.index("^") == source_line.index("rok") and carets.count("^") == 3


def test_an_invisible_character_is_named():
    (d,) = check_source(BASE.replace("oomdp {", "\u2028oomdp {"), "golden.agcl").diagnostics
    assert d.code == "E002" and "U+2028 LINE SEPARATOR" in d.hints[0]
    line = render_all([d], BASE.replace("oomdp {", "\u2028oomdp {")).splitlines()[1]
    assert line == " 2 |  oomdp {"


def test_a_syntax_error_without_expectations_still_has_a_hint():
    text = "[" + BASE.replace("curriculum graph", "curriculumgraph")
    assert all(d.hints for d in check_source(text, "golden.agcl").diagnostics)
