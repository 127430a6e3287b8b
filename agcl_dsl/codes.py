"""The registry of diagnostic codes: every error (E…) and warning (W…) code of every layer, stated once.

Each code has one meaning, a category (which stage of `agclc` / `agcl` reports it), where the diagnostic
points, and an exit status that follows from its kind (an error exits 2, `EXIT_USER`; a warning leaves the
exit status as it is, 0). A `Diagnostic` or a `UserError` with a code this registry does not list is refused
when it is made (a bug, exit 70), and tests/agcl_dsl/test_codes.py checks that the codes written in the
source tree are exactly the registry's live codes. docs/errors.md is generated from it
(`python -m agcl_dsl.codes > docs/errors.md`, part of `make schema`; the same test compares the two), and no
other page of docs/ repeats the table.

A code is never reused: one the tools no longer raise stays here with `retired` set, so an old log still
finds its meaning.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import Literal

Category = Literal["read", "check", "compile", "calibrate", "plan", "run", "bench", "command line"]

CATEGORIES: dict[Category, str] = {  # the heading of each category in docs/errors.md, in that order
    "read": "Reading a .agcl file (every command that takes one)",
    "check": "Checking a .agcl file (`agclc check`, and before every other `agclc` command)",
    "compile": "Compiling a curriculum (`agclc compile`)",
    "calibrate": "Fitting the cost model (`agclc calibrate`)",
    "plan": "Reading a plan.json (`agcl run`, `gym.make(id, plan=...)`)",
    "run": "Running a plan (`agcl run`)",
    "bench": "Benchmarks (`agcl bench`)",
    "command line": "Command lines and tools (`agclc`, `agcl`)",
}
AGCL_FILE = "the .agcl file: line and column"


@dataclass(frozen=True, slots=True)
class Code:
    code: str  # "E012": E an error, W a warning, then three digits
    category: Category
    meaning: str  # one line: what the diagnostic says is wrong
    where: str = AGCL_FILE  # what its location names
    retired: bool = False  # no longer raised (kept so the code is never reused)

    @property
    def severity(self) -> Literal["error", "warning"]:
        return "warning" if self.code.startswith("W") else "error"

    @property
    def exit_status(self) -> int:
        """The exit status of a command whose worst diagnostic is this one (`agcl_dsl.clitools`' table)."""
        from agcl_dsl.clitools import EXIT_OK, EXIT_USER

        return EXIT_USER if self.severity == "error" else EXIT_OK


def _c(code: str, category: Category, meaning: str, where: str = AGCL_FILE, retired: bool = False) -> Code:
    return Code(code, category, meaning, where, retired)


CODES: dict[str, Code] = {
    c.code: c
    for c in (
        _c("E001", "read", "syntax error: unexpected token (the hint lists what was expected)"),
        _c("E002", "read", "unexpected character"),
        _c("E003", "read", "unexpected end of file"),
        _c("E004", "read", "the file is not valid UTF-8"),
        _c("E005", "read", "the file is empty"),
        _c("E006", "read", "number too large (beyond ±10^15)"),
        _c("E007", "read", "nesting too deep (more than 200 levels)"),
        _c("E008", "read", "the file cannot be read", "the file"),
        _c("E010", "check", "undefined class"),
        _c("E011", "check", "a class has no such parameter"),
        _c("E012", "check", "proposition used in the objective but not declared"),
        _c("E013", "check", "duplicate class"),
        _c("E014", "check", "duplicate parameter in a class"),
        _c("E015", "check", "duplicate proposition"),
        _c("E016", "check", "duplicate section (or noise declaration)"),
        _c("E017", "check", "missing section"),
        _c("E018", "check", "a setting or a target value given twice"),
        _c(
            "E019",
            "check",
            "unknown setting in `curriculum`, `noise` or `training` (not a field nor an option of its "
            "algorithm), or one a known environment does not declare",
        ),
        _c("E020", "check", "unknown parameter type (not `int` or `real`)"),
        _c("E021", "check", "non-integer bound of an `int` parameter"),
        _c("E022", "check", "empty range (lower bound above the upper)"),
        _c("E023", "check", "target or goal value outside its parameter's range"),
        _c("E024", "check", "non-integer value for an `int` parameter"),
        _c("E025", "check", "the target's initial state misses parameters"),
        _c("E026", "check", "a setting's value has the wrong form"),
        _c(
            "E027",
            "check",
            "a setting's value is out of bounds (rewards: the environment's, times `reward_scale`, over the "
            "learner's float32 bound)",
        ),
        _c(
            "E028",
            "check",
            "unknown choice (curriculum kind, jump, minimise, noise kind, threshold metric, training "
            "algorithm, shaping)",
        ),
        _c("E030", "check", "a proposition refers to a distractor class"),
        _c("E031", "check", "`collect C` where C lacks `env` or `inv`"),
        _c(
            "E032",
            "check",
            "an effect can leave its parameter's range (docs/language.md, the effect-range rule)",
        ),
        _c("E033", "check", "two propositions share an event"),
        _c("E036", "check", "`min_tasks` greater than `max_tasks`"),
        _c("E037", "check", "a proposition named by an LTLf keyword"),
        _c("E038", "check", "a required setting is missing (`sigma` of noise)"),
        _c(
            "E039",
            "check",
            "the training option `hindsight` on an environment without a movable goal, or with "
            "`action_repeat` above 1",
        ),
        _c(
            "E040",
            "check",
            "no longer raised: `agclc dfa` reports E052 with the limit it ran under",
            retired=True,
        ),
        _c(
            "E050",
            "check",
            "no trace satisfies the objective: unsatisfiable, or only with several events in one step",
        ),
        _c("E051", "check", "every trace satisfies the objective: nothing to learn"),
        _c(
            "E052",
            "check",
            "the objective's automaton exceeds the state limit (or its guards the cube budget that goes "
            "with it) while checking; the message names the limit",
        ),
        _c("W001", "check", "proposition declared but not used in the objective"),
        _c("W002", "check", "unknown environment id"),
        _c("W003", "check", "an event can never happen from the target's initial state"),
        _c("E101", "compile", "the DFA or the number of trace paths exceeds its limit", "`objective`"),
        _c(
            "E102",
            "compile",
            "no trace path reaches acceptance with the environment's letters",
            "`objective`",
        ),
        _c(
            "E103",
            "compile",
            "infeasible: no configuration executes any trace path (names the node, parameter and event); "
            "the target's initial state executes no trace path; the environment can build no task at some "
            "node of every trace path (asked before the search); or more than `--cut-limit` (60) chosen "
            "source tasks cannot be built",
            "`oomdp` (`target` for the target)",
        ),
        _c("E104", "compile", "η admits nothing (the hint prints the least mean jump)", "`curriculum.eta`"),
        _c(
            "E105",
            "compile",
            "contradictory constraints (max_tasks below every path, min_tasks, require / forbid, `minimise "
            "= cost` without a cost model), or `scale = log` on a parameter that takes a value below 0 or "
            "with `--continuous exact`",
            "`curriculum.…` (the task header, with a hint to add the section, when the file has no "
            "`curriculum` section and a default is at fault)",
        ),
        _c("E106", "compile", "writing the plan failed", "the output file"),
        _c(
            "E107",
            "compile",
            "a work limit, counted before the work: `samples_per_node` over the value limit, too many "
            "letters (`events_per_step = any` with many propositions), a min-plus table over 4,000,000 "
            "entries, task patterns / costs / `candidates = fraction` / `scale = log` on a range kept as an "
            "interval; the hint names the setting or flag",
            "the setting",
        ),
        _c(
            "E109",
            "compile",
            "`agclc compile --cost-model FILE`: the file cannot be read, is not JSON, or is not a cost "
            "model of this version (`agcl-cost-model/1`)",
            "the file",
        ),
        _c("W101", "compile", "the choice is a tie under the telescoping `paper` score", "`curriculum.jump`"),
        _c(
            "W102",
            "compile",
            "the noise leaves the plan unchanged (same tasks and edges as without it)",
            "`noise`",
        ),
        _c(
            "W103",
            "compile",
            "the total-cost model predicts the curriculum (sources + target after transfer) to cost at "
            "least as much as the target alone, with or without DFA shaping (medians); the plan is written "
            "all the same, the same bytes",
            "`curriculum`",
        ),
        _c(
            "W104",
            "compile",
            "`curriculum auto`: no curriculum, with or without shaping, is predicted to beat the target "
            "alone (every prediction in the message); the plan is the target alone",
            "`curriculum`",
        ),
        _c(
            "E108",
            "calibrate",
            "`agclc calibrate RUN_DIR...`: a folder with no finished runs (no "
            "`runs/<task>/<method>/seed-<s>/result.json`, no `results.json`), a run file that is not one, a "
            "plan that is missing or not the one that ran, or runs only on environments without a cost "
            "model",
            "the folder or file",
        ),
        _c("E201", "plan", "the plan cannot be read", "the file"),
        _c(
            "E202",
            "plan",
            "the plan is not JSON, or nested too deeply to parse (a `.agcl` file given to `agcl run`: the "
            "hint shows the `agclc compile` command)",
            "the file",
        ),
        _c(
            "E203",
            "plan",
            "the plan does not match its schema (strict types: a non-integer or NaN/Infinity where a number "
            "is due; an object with a key written twice), a value out of range (budget, window, success "
            "threshold, DFA index, num_states, `events_per_step`, rewards over the learner's float32 "
            "bound), or is inconsistent (unknown vertices, β not summing to 1, a cycle)",
            "JSON path",
        ),
        _c("E204", "plan", "an unsupported plan version", "`$.version`"),
        _c(
            "E210",
            "run",
            "the environment cannot be built with the plan's settings or a task's initial state (a negative "
            "count, a world over 1024 cells)",
            "`$.environment` (the hint names the vertex)",
        ),
        _c("E211", "run", "an unknown environment id", "`$.environment.id`"),
        _c(
            "E212",
            "run",
            "a run that cannot go on with its curriculum (checkpoints without the replay states a "
            "distillation needs); a plan whose curriculum is inconsistent (no single target, a cycle) is "
            "E203",
            "`$.curriculum`",
        ),
        _c(
            "E213",
            "run",
            "an unknown training option, or a value of the wrong JSON type or out of its range",
            "`$.training.options.NAME`",
        ),
        _c(
            "E214",
            "run",
            "`gym.make(id, plan=..., task=...)`: a task the plan does not have (the message lists its "
            "tasks), or `task` without `plan`",
            "`$.curriculum.vertices`",
        ),
        _c(
            "E215",
            "run",
            "the training option `hindsight` on an environment without a movable goal (only "
            "agcl/PandaPickPlace-v0 has one), or with the environment setting `action_repeat` above 1",
            "`$.training.options.hindsight`",
        ),
        _c(
            "E220",
            "bench",
            "`agcl bench`: an unknown experiment, method or task, a bad experiment file, a DIR holding "
            "other runs",
            "the experiment",
        ),
        _c(
            "E300",
            "command line",
            "a mistake in the user's input that no more specific code names (`UserError`'s own)",
            "the file or option named",
        ),
        _c(
            "E301",
            "command line",
            "command-line options that do not fit together, or a value out of bounds",
            "the option",
        ),
        _c(
            "E302",
            "command line",
            "an optional package or program an option needs is not installed (Ray, TensorBoard, Graphviz's "
            "`dot` for `agclc compile --emit svg`, which writes the plan first when given `-o`); the hint "
            "says how to install it",
            "the option",
        ),
        _c(
            "E303",
            "command line",
            "`agcl run --resume DIR`: no run in DIR, or a seed, budget or `--scratch` that differs from "
            "DIR's",
            "DIR",
        ),
        _c(
            "E304",
            "command line",
            "`runtime.results_io.load_results` (for tools): a results.json that cannot be read, is not "
            "JSON, has another version or does not match its models (strict types, bounds, the DQN options' "
            "ranges)",
            "the file and the JSON path",
        ),
    )
}


class UnregisteredCode(ValueError):
    """A diagnostic made with a code `CODES` does not list, or with the other kind's severity: a bug."""


def require(code: str, severity: str | None = None) -> Code:
    """The registry's entry of `code`; UnregisteredCode when there is none, it is retired, or `severity`
    (when given) is not the code's."""
    entry = CODES.get(code)
    if entry is None or entry.retired:
        raise UnregisteredCode(f"diagnostic code {code!r} is not in agcl_dsl.codes.CODES")
    if severity is not None and severity != entry.severity:
        raise UnregisteredCode(f"diagnostic code {code} is an {entry.severity}, not a {severity}")
    return entry


def markdown() -> str:
    """docs/errors.md: one table per category, every code in it with its meaning, location and exit status."""
    out = [
        "# Diagnostic codes",
        "",
        "Generated from `agcl_dsl/codes.py` (`python -m agcl_dsl.codes > docs/errors.md`); do not edit it",
        "by hand. Every diagnostic prints as `error[E012]: …` or `warning[W001]: …`. An error makes the",
        "command exit 2, with nothing written unless its row says otherwise; a warning leaves the exit",
        'status as it is (0). The other exit statuses (1, 70, 75) are in docs/language.md ("Exit codes and',
        'errors of the command lines").',
    ]
    for category, heading in CATEGORIES.items():
        rows = [c for c in CODES.values() if c.category == category]
        out += ["", f"## {heading}", "", "| code | meaning | points at | exit |", "|---|---|---|---|"]
        for c in sorted(rows, key=lambda c: (c.code[0] == "W", c.code)):
            exit_status = "— (retired)" if c.retired else str(c.exit_status)
            out.append(f"| {c.code} | {c.meaning} | {c.where} | {exit_status} |")
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    sys.stdout.write(markdown())
