"""The syntax tree of a `.agcl` file: frozen, slotted dataclasses, each with the `Span` it was written at.

The tree keeps what the user wrote (names unresolved, settings as generic `key = value` pairs, sections in
source order, duplicates included); the check passes judge it and `agcl_dsl.lower` turns it into the
span-free `Model`.
`without_spans` erases positions so trees can be compared structurally (the printer round trip).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Literal, TypeVar

from agcl_dsl.source import Span

NO_SPAN = Span("", 0, 0, 0, 0)


@dataclass(frozen=True, slots=True)
class Ident:
    text: str
    span: Span


@dataclass(frozen=True, slots=True)
class Number:
    value: float
    is_int: bool  # written without a decimal point or exponent
    span: Span


@dataclass(frozen=True, slots=True)
class String:
    value: str
    span: Span


@dataclass(frozen=True, slots=True)
class Ref:
    """`class.param`."""

    cls: Ident
    param: Ident
    span: Span

    @property
    def text(self) -> str:
        return f"{self.cls.text}.{self.param.text}"


# ---- setting values ---------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class RelativeValue:
    """`range / divisor`: a fraction of a parameter's range."""

    divisor: Number
    span: Span


@dataclass(frozen=True, slots=True)
class ThresholdValue:
    """`success 0.8 over 40 episodes`."""

    metric: Ident
    value: Number
    window: Number
    span: Span


@dataclass(frozen=True, slots=True)
class FractionValue:
    """`fraction 0.25 seed 3`."""

    fraction: Number
    seed: Number | None
    span: Span


Value = Number | String | Ident | RelativeValue | ThresholdValue | FractionValue


@dataclass(frozen=True, slots=True)
class Setting:
    key: Ident
    value: Value
    span: Span


# ---- OOMDP ------------------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class ParamDecl:
    name: Ident
    kind: Ident  # `int` or `real` once checked
    lo: Number
    hi: Number
    unit: Ident | None
    span: Span


@dataclass(frozen=True, slots=True)
class ClassDecl:
    name: Ident
    params: tuple[ParamDecl, ...]
    distractor: bool
    span: Span


@dataclass(frozen=True, slots=True)
class NoiseDecl:
    kind: Ident
    settings: tuple[Setting, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class Oomdp:
    items: tuple[ClassDecl | NoiseDecl, ...]
    span: Span


# ---- propositions -----------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Condition:
    ref: Ref
    op: str
    value: Number
    span: Span


@dataclass(frozen=True, slots=True)
class Effect:
    ref: Ref
    op: str
    value: Number
    span: Span


@dataclass(frozen=True, slots=True)
class CollectProp:
    """`tree = collect trees;`: event "collect trees", requires trees.env >= 1, effect env -= 1, inv += 1."""

    name: Ident
    cls: Ident
    span: Span


@dataclass(frozen=True, slots=True)
class EventProp:
    name: Ident
    event: String
    requires: tuple[Condition, ...]
    effects: tuple[Effect, ...]
    span: Span


PropDecl = CollectProp | EventProp


@dataclass(frozen=True, slots=True)
class Propositions:
    props: tuple[PropDecl, ...]
    span: Span


# ---- LTLf formulas (with spans; `agcl_dsl.lower` maps them to `agcl_dsl.ltlf.formula`) ----------------
@dataclass(frozen=True, slots=True)
class FAtom:
    name: str
    span: Span


@dataclass(frozen=True, slots=True)
class FConst:
    value: bool
    span: Span


@dataclass(frozen=True, slots=True)
class FLast:
    span: Span


@dataclass(frozen=True, slots=True)
class FUnary:
    op: str  # the operator's symbol (`agcl_dsl.ltlf.operators`)
    arg: FormulaNode
    span: Span


@dataclass(frozen=True, slots=True)
class FBinary:
    op: str  # the operator's symbol (`agcl_dsl.ltlf.operators`)
    left: FormulaNode
    right: FormulaNode
    span: Span


FormulaNode = FAtom | FConst | FLast | FUnary | FBinary


@dataclass(frozen=True, slots=True)
class Objective:
    formula: FormulaNode
    span: Span


# ---- target, environment, curriculum, training ------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Assign:
    ref: Ref
    value: Number
    span: Span


@dataclass(frozen=True, slots=True)
class Target:
    initial: tuple[Assign, ...]
    goal: tuple[Assign, ...] | None
    span: Span


@dataclass(frozen=True, slots=True)
class Environment:
    id: String
    settings: tuple[Setting, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class Pattern:
    """`require { … }` or `forbid { … }`: one conjunction of conditions on a task's initial state."""

    kind: Literal["require", "forbid"]
    conditions: tuple[Condition, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class Curriculum:
    kind: Ident
    items: tuple[Setting | Pattern, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class Training:
    settings: tuple[Setting, ...]
    span: Span


Section = Oomdp | Propositions | Objective | Target | Environment | Curriculum | Training
# Each section by the keyword that opens it, in the order grammars/agcl.lark lists them.
SECTION_NAMES: dict[type, str] = {
    Oomdp: "oomdp",
    Propositions: "propositions",
    Objective: "objective",
    Target: "target",
    Environment: "environment",
    Curriculum: "curriculum",
    Training: "training",
}


@dataclass(frozen=True, slots=True)
class Header:
    name: Ident
    description: String | None
    span: Span


@dataclass(frozen=True, slots=True)
class Document:
    header: Header
    sections: tuple[Section, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class Comment:
    """A `// …` or `/* … */` comment, as written (not part of the tree; the printer keeps it)."""

    text: str
    span: Span


N = TypeVar("N")


def without_spans(node: N) -> N:
    """`node` with every span replaced by `NO_SPAN` (for structural comparison)."""
    if isinstance(node, tuple):
        return tuple(without_spans(x) for x in node)  # type: ignore[return-value]
    if not dataclasses.is_dataclass(node) or isinstance(node, Span):
        return node
    changes = {}
    for f in dataclasses.fields(node):
        v = getattr(node, f.name)
        changes[f.name] = NO_SPAN if isinstance(v, Span) else without_spans(v)
    return dataclasses.replace(node, **changes)  # type: ignore[arg-type]
