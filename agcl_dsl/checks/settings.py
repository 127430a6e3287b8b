"""Pass and schema for `key = value;` settings of noise, environment, curriculum and training blocks
(E018, E019, E026–E028, E036, E038).

One table (`BLOCKS`) says which keys a block accepts and what each value must be; `interpret` is the single
place that turns a written value into the model's value, used to report mistakes and, after the checks, by
lowering. The training block's keys are its own fields (`TRAINING_FIELDS`) and the options of its algorithm,
read from the learner registry `agcl_dsl.learners` (`training_block`); an unknown algorithm is E028 and its
options are then not checked.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Literal

from agcl_dsl import ast
from agcl_dsl.checks.context import Context, closest, did_you_mean, error, mean_hint
from agcl_dsl.checks.types import fmt_number
from agcl_dsl.diagnostics import Diagnostic
from agcl_dsl.environments import ENVIRONMENTS
from agcl_dsl.learners import DEFAULT_ALGORITHM, KNOWN_ALGORITHMS, LEARNERS, Option, OptionValueError
from agcl_dsl.model import CURRICULUM_KINDS, SCALES, Threshold

# Jump-score variants the curriculum search implements (the solver extends this list).
JUMP_SCORES: tuple[str, ...] = ("paper", "smooth")
# `training { shaping = ... }`: every task of the plan learns with the potential of its own DFA goal
SHAPING: tuple[str, ...] = ("none", "dfa_distance")
# What the curriculum search minimises: the jump score, the predicted interactions of the source tasks (a
# stated law), or the cost model's predicted total of sources and target after transfer (solver.total).
MINIMISE: tuple[str, ...] = ("jump", "cost", "total")
NOISE_KINDS: tuple[str, ...] = ("gaussian",)
METRICS: tuple[str, ...] = ("success", "return")
# `tasks_per_node`: each node of a path may have a chain of up to this many source tasks; every choice of
# chain lengths is a path of the search, so the bound keeps their number (K^nodes per trace path) in reach.
MAX_TASKS_PER_NODE = 4

Kind = Literal[
    "number", "int", "name", "threshold", "candidates", "sigma", "events", "scalar", "bool", "widths"
]

_EXPECTS: dict[str, str] = {
    "number": "a number",
    "int": "an integer",
    "name": "a name",
    "threshold": "`success <value> over <n> episodes`",
    "candidates": "`all` or `fraction <f> seed <n>`",
    "sigma": "`range / <n>` or a number",
    "events": "an integer or `any`",
    "scalar": "a number, a string or a name",
    "bool": "true or false",
    "widths": 'layer widths such as "64,64"',
}


@dataclass(frozen=True, slots=True)
class Spec:
    kind: Kind
    lo: float | None = None  # inclusive bound on a number / integer
    hi: float | None = None
    lo_open: bool = False  # `lo` itself is out of bounds (the value must be greater)
    choices: tuple[str, ...] = ()  # for names
    required: bool = False
    option: Option | None = None  # a learner's option: its value is checked by `Option.check`


@dataclass(frozen=True, slots=True)
class Block:
    name: str
    specs: dict[str, Spec] = field(default_factory=dict)
    open: bool = False  # other keys are accepted as scalars
    known: str = ""  # the hint listing the accepted keys (default: the keys of `specs`)


# The training block's own fields (model.Training's); every other key is an option of its algorithm.
TRAINING_FIELDS: dict[str, Spec] = {
    "algorithm": Spec("name", choices=KNOWN_ALGORITHMS),
    "threshold": Spec("threshold"),
    "source_threshold": Spec("threshold"),
    "budget": Spec("int", lo=1),
    "source_budget": Spec("int", lo=1),
    "seeds": Spec("int", lo=1),
    "shaping": Spec("name", choices=SHAPING),
}
_OPTION_KINDS: dict[str, Kind] = {"int": "int", "float": "number", "bool": "bool", "widths": "widths"}


def option_spec(option: Option) -> Spec:
    return Spec(_OPTION_KINDS[option.kind], lo=option.lo, hi=option.hi, lo_open=option.lo_open, option=option)


def training_block(algorithm: str) -> Block:
    """The training block for `algorithm`: its fields and the learner's options (open for an unknown one)."""
    learner = LEARNERS.get(algorithm)
    if learner is None:
        return Block("training", TRAINING_FIELDS, open=True)
    options = {o.name: option_spec(o) for o in learner.options}
    known = f"known settings: {', '.join(TRAINING_FIELDS)}; options of {algorithm}: {', '.join(options)}"
    return Block("training", {**TRAINING_FIELDS, **options}, known=known)


def algorithm_of(settings: tuple[ast.Setting, ...]) -> str:
    """The algorithm a training block names (its first `algorithm = NAME`), else the default."""
    for s in settings:
        if s.key.text == "algorithm" and isinstance(s.value, ast.Ident):
            return s.value.text
    return DEFAULT_ALGORITHM


BLOCKS: dict[str, Block] = {
    "noise": Block("noise", {"sigma": Spec("sigma", required=True), "seed": Spec("int", lo=0)}),
    "environment": Block("environment", {"events_per_step": Spec("events")}, open=True),
    "curriculum": Block(
        "curriculum",
        {
            "eta": Spec("number", lo=0),
            "jump": Spec("name", choices=JUMP_SCORES),
            "minimise": Spec("name", choices=MINIMISE),
            "scale": Spec("name", choices=SCALES),
            "samples_per_node": Spec("int", lo=1),
            "candidates": Spec("candidates"),
            "max_tasks": Spec("int", lo=1),
            "min_tasks": Spec("int", lo=1),
            "tasks_per_node": Spec("int", lo=1, hi=MAX_TASKS_PER_NODE),
            "seed": Spec("int", lo=0),
        },
    ),
    "training": training_block(DEFAULT_ALGORITHM),
}


def block_for(block_name: str, settings: tuple[ast.Setting, ...]) -> Block:
    """The schema of a block written with `settings` (the training block's depends on its algorithm)."""
    return training_block(algorithm_of(settings)) if block_name == "training" else BLOCKS[block_name]


class _Bad(Exception):
    def __init__(self, diagnostic: Diagnostic):
        self.diagnostic = diagnostic


def interpret(key: str, spec: Spec, value: ast.Value) -> object:
    """The model's value for `key = value` under `spec`; raises `_Bad` with the diagnostic otherwise."""
    kind = spec.kind
    if spec.option is not None:
        return _option_value(key, spec.option, value)
    if kind in ("number", "int") and isinstance(value, ast.Number):
        return _number(f"'{key}'", spec, value)
    if kind == "name" and isinstance(value, ast.Ident):
        if spec.choices and value.text not in spec.choices:
            raise _Bad(_unknown_choice(key, value, spec.choices))
        return value.text
    if kind == "threshold" and isinstance(value, ast.ThresholdValue):
        if value.metric.text not in METRICS:
            raise _Bad(_unknown_choice("threshold metric", value.metric, METRICS))
        hi = 1.0 if value.metric.text == "success" else None
        level = _number(f"the {value.metric.text} level of '{key}'", Spec("number", lo=0, hi=hi), value.value)
        window = _number(f"the episode window of '{key}'", Spec("int", lo=1), value.window)
        return Threshold(value.metric.text, level, window)  # type: ignore[arg-type]
    if kind == "candidates" and isinstance(value, ast.Ident) and value.text == "all":
        return (None, 0)
    if kind == "candidates" and isinstance(value, ast.FractionValue):
        what = f"the fraction of '{key}'"
        fraction = _number(what, Spec("number", hi=1), value.fraction)
        if fraction <= 0:
            raise _Bad(_out_of_range(what, value.fraction, "greater than 0"))
        seed_what = f"the seed of '{key}'"
        seed = _number(seed_what, Spec("int", lo=0), value.seed) if value.seed is not None else 0
        return (fraction, seed)
    if kind == "sigma" and isinstance(value, ast.RelativeValue | ast.Number):
        number = value.divisor if isinstance(value, ast.RelativeValue) else value
        amount = _number(f"'{key}'", Spec("number"), number)
        if amount <= 0:
            raise _Bad(_out_of_range(f"'{key}'", number, "greater than 0"))
        return (1.0 / amount, True) if isinstance(value, ast.RelativeValue) else (amount, False)
    if kind == "events" and isinstance(value, ast.Ident) and value.text == "any":
        return None
    if kind == "events" and isinstance(value, ast.Number):
        return _number(f"'{key}'", Spec("int", lo=1), value)
    if kind == "bool" and isinstance(value, ast.Ident) and value.text in ("true", "false"):
        return value.text == "true"
    if kind == "scalar" and isinstance(value, ast.Number):
        return int(value.value) if value.is_int else value.value
    if kind == "scalar" and isinstance(value, ast.String):
        return value.value
    if kind == "scalar" and isinstance(value, ast.Ident):
        return {"true": True, "false": False}.get(value.text, value.text)
    raise _Bad(error("E026", f"'{key}' expects {_EXPECTS[kind]}, not {_describe(value)}", value))


def _option_value(key: str, option: Option, value: ast.Value) -> object:
    """The model's value of a learner's option written `key = value`: the written value read as the option's
    kind (a number, `true`/`false`, layer widths as text), then checked by `Option.check`, the check the
    runtime's `DQNConfig` makes too; E026 or E027 otherwise."""
    kind = _OPTION_KINDS[option.kind]
    candidate: object = None
    if option.kind in ("int", "float") and isinstance(value, ast.Number):
        number = value.value
        candidate = int(number) if option.kind == "int" and number.is_integer() else number
    elif option.kind == "bool" and isinstance(value, ast.Ident) and value.text in ("true", "false"):
        candidate = value.text == "true"
    elif option.kind == "widths" and isinstance(value, ast.String | ast.Number):
        text = fmt_number(value.value) if isinstance(value, ast.Number) else value.value
        try:
            candidate = option.parse(text)
        except OptionValueError:
            candidate = None
    try:
        held = option.check(candidate)
    except OptionValueError as exc:
        if exc.code == "E027" and isinstance(value, ast.Number):
            raise _Bad(_out_of_range(f"'{key}'", value, exc.bound)) from None
        if option.kind == "int" and isinstance(value, ast.Number):
            message = f"'{key}' expects an integer, not {fmt_number(value.value)}"
            raise _Bad(error("E026", message, value)) from None
        raise _Bad(
            error("E026", f"'{key}' expects {_EXPECTS[kind]}, not {_describe(value)}", value)
        ) from None
    if isinstance(held, tuple):
        return ",".join(str(w) for w in held)
    return held


def _number(what: str, spec: Spec, value: ast.Number) -> float | int:
    """`value` checked against `spec`; `what` names it in messages ("'eta'", "the seed of 'candidates'")."""
    if spec.kind == "int" and not value.value.is_integer():
        raise _Bad(error("E026", f"{what} expects an integer, not {fmt_number(value.value)}", value))
    if spec.lo is not None and spec.lo_open and value.value <= spec.lo:
        raise _Bad(_out_of_range(what, value, f"greater than {fmt_number(spec.lo)}"))
    if spec.lo is not None and value.value < spec.lo:
        raise _Bad(_out_of_range(what, value, f"at least {fmt_number(spec.lo)}"))
    if spec.hi is not None and value.value > spec.hi:
        raise _Bad(_out_of_range(what, value, f"at most {fmt_number(spec.hi)}"))
    return int(value.value) if spec.kind == "int" else value.value


def _out_of_range(what: str, value: ast.Number, bound: str) -> Diagnostic:
    return error("E027", f"{what} must be {bound}, not {fmt_number(value.value)}", value)


def _unknown_choice(key: str, value: ast.Ident, choices: tuple[str, ...]) -> Diagnostic:
    return error(
        "E028",
        f"unknown {key} '{value.text}'",
        value,
        *did_you_mean(value.text, choices),
        f"choose one of: {', '.join(choices)}",
    )


def _describe(value: ast.Value) -> str:
    if isinstance(value, ast.Number):
        return f"the number {fmt_number(value.value)}"
    if isinstance(value, ast.String):
        return "a string"
    if isinstance(value, ast.Ident):
        return f"the name '{value.text}'"
    if isinstance(value, ast.RelativeValue):
        return "`range / …`"
    if isinstance(value, ast.ThresholdValue):
        return "a threshold"
    return "a fraction"


def spec_for(block: Block, key: str) -> Spec | None:
    if key in block.specs:
        return block.specs[key]
    return Spec("scalar") if block.open else None


def values(block_name: str, settings: tuple[ast.Setting, ...]) -> dict[str, object]:
    """The valid settings of a block as model values (first occurrence of a key wins)."""
    block = block_for(block_name, settings)
    out: dict[str, object] = {}
    for s in settings:
        spec = spec_for(block, s.key.text)
        if spec is None or s.key.text in out:
            continue
        try:
            out[s.key.text] = interpret(s.key.text, spec, s.value)
        except _Bad:
            continue
    return out


def check_block(
    block_name: str, settings: tuple[ast.Setting, ...], owner: object, block: Block | None = None
) -> Iterator[Diagnostic]:
    """The diagnostics of one block's settings, against `block` (default: the block they are written in)."""
    block = block or block_for(block_name, settings)
    seen: dict[str, ast.Setting] = {}
    for s in settings:
        key = s.key.text
        if key in seen:
            yield error(
                "E018",
                f"'{key}' is set twice in the {block.name} block",
                s.key,
                f"the first value is at line {seen[key].span.line}",
            )
            continue
        seen[key] = s
        spec = spec_for(block, key)
        if spec is None:
            yield error(
                "E019",
                f"unknown {block.name} setting '{key}'",
                s.key,
                *_unknown_key_hints(block, key),
                block.known or f"known settings: {', '.join(block.specs)}",
            )
            continue
        try:
            interpret(key, spec, s.value)
        except _Bad as bad:
            yield bad.diagnostic
    for key, spec in block.specs.items():
        if spec.required and key not in seen:
            yield error("E038", f"the {block.name} block needs a '{key}' setting", owner)


def _unknown_key_hints(block: Block, key: str) -> tuple[str, ...]:
    """The did-you-mean of an unknown key among the block's own settings, unless it is a training key closer
    to an environment setting (which belongs elsewhere) than to any of them: then the hint says so."""
    own = closest(key, tuple(block.specs))
    misplaced = _misplaced(block.name, key)
    if misplaced is not None and (own is None or _similarity(key, misplaced) > _similarity(key, own)):
        return (f"'{misplaced}' is an environment setting: set it in `environment {{ }}`",)
    return mean_hint(own)


def _similarity(key: str, candidate: str) -> float:
    """difflib's ratio, as `difflib.get_close_matches` scores a candidate."""
    return difflib.SequenceMatcher(None, candidate, key).ratio()


def _misplaced(block_name: str, key: str) -> str | None:
    """The environment setting a training key is (close to), if any."""
    if block_name != "training":
        return None
    return closest(key, tuple(k for e in ENVIRONMENTS.values() for k in e.settings))


def check_settings(ctx: Context) -> Iterator[Diagnostic]:
    noise = ctx.noise()
    for o in ctx.sections(ast.Oomdp):
        for item in o.items:
            if isinstance(item, ast.NoiseDecl):
                if item is not noise:
                    yield error("E016", "duplicate 'noise' declaration", item, "declare noise once")
                if item.kind.text not in NOISE_KINDS:
                    yield _unknown_choice("noise kind", item.kind, NOISE_KINDS)
                yield from check_block("noise", item.settings, item)
    for env in ctx.sections(ast.Environment):
        yield from check_block("environment", env.settings, env)
    for cur in ctx.sections(ast.Curriculum):
        if cur.kind.text not in CURRICULUM_KINDS:
            yield _unknown_choice("curriculum kind", cur.kind, CURRICULUM_KINDS)
        settings = tuple(i for i in cur.items if isinstance(i, ast.Setting))
        yield from check_block("curriculum", settings, cur)
        found = values("curriculum", settings)
        lo, hi = found.get("min_tasks"), found.get("max_tasks")
        if isinstance(lo, int) and isinstance(hi, int) and lo > hi:
            min_setting = next(s for s in settings if s.key.text == "min_tasks")
            yield error("E036", f"min_tasks = {lo} is greater than max_tasks = {hi}", min_setting)
    for tr in ctx.sections(ast.Training):
        yield from check_block("training", tr.settings, tr)
