"""Lark parse tree → AST (`agcl_dsl.ast`): one Transformer method per grammar rule, children by name.

Numbers that cannot be represented (beyond ±10^15, or with more digits than Python converts) become a
diagnostic (E006) and the value 0, so that the checks still run over the rest of the file.
"""

from __future__ import annotations

from lark import Token, Transformer, v_args
from lark.tree import Meta
from lark.visitors import merge_transformers

from agcl_dsl import ast
from agcl_dsl.diagnostics import Diagnostic
from agcl_dsl.ltlf.operators import OPERATORS, Operator
from agcl_dsl.source import Span

NUMBER_LIMIT = 1e15


def span_of(file: str, meta: Meta | Token) -> Span:
    return Span(file, meta.line, meta.column, meta.end_line, meta.end_column)


def decode_string(raw: str) -> str:
    """A string literal's value: quotes removed, `\\\\` and `\\"` unescaped, other escapes kept as written."""
    out: list[str] = []
    body = raw[1:-1]
    i = 0
    while i < len(body):
        if body[i] == "\\" and i + 1 < len(body) and body[i + 1] in '\\"':
            out.append(body[i + 1])
            i += 2
        else:
            out.append(body[i])
            i += 1
    return "".join(out)


class _Base(Transformer):
    def __init__(self, file: str, diagnostics: list[Diagnostic]):
        super().__init__(visit_tokens=False)
        self.file = file
        self.diagnostics = diagnostics

    def _span(self, meta: Meta | Token) -> Span:
        return span_of(self.file, meta)


def _operator_rules(cls: type[_Base]) -> type[_Base]:
    """Adds one method per operator of the table, named by its grammar rule (`not_op`, `until_op`, ...)."""
    for op in OPERATORS:
        setattr(cls, op.rule, _operator_rule(op))
    return cls


def _operator_rule(op: Operator):
    node = ast.FUnary if op.arity == 1 else ast.FBinary

    def rule(self: _Base, meta: Meta, *operands: ast.FormulaNode) -> ast.FUnary | ast.FBinary:
        return node(op.symbol, *operands, self._span(meta))

    return rule


@v_args(inline=True, meta=True)
@_operator_rules
class FormulaBuilder(_Base):
    """The rules of ltlf.lark: the constants and atoms here, an operator's rule from the operator table."""

    def atom(self, meta: Meta, name: Token) -> ast.FAtom:
        return ast.FAtom(str(name), self._span(name))

    def true_const(self, meta: Meta) -> ast.FConst:
        return ast.FConst(True, self._span(meta))

    def false_const(self, meta: Meta) -> ast.FConst:
        return ast.FConst(False, self._span(meta))

    def last_const(self, meta: Meta) -> ast.FLast:
        return ast.FLast(self._span(meta))


@v_args(inline=True, meta=True)
class DocumentBuilder(_Base):
    """The rules of agcl.lark."""

    # ---- leaves ----
    def _ident(self, tok: Token) -> ast.Ident:
        return ast.Ident(str(tok), self._span(tok))

    def _string(self, tok: Token) -> ast.String:
        return ast.String(decode_string(str(tok)), self._span(tok))

    def number(self, meta: Meta, tok: Token) -> ast.Number:
        text = str(tok)
        is_int = not any(c in text for c in ".eE")
        span = self._span(tok)
        try:
            value = float(int(text)) if is_int else float(text)
        except (ValueError, OverflowError):
            value = float("inf")
        if not abs(value) <= NUMBER_LIMIT:
            self.diagnostics.append(
                Diagnostic(
                    "E006",
                    "error",
                    f"number {_shorten(text)} is too large",
                    span,
                    ("numbers must lie within ±10^15",),
                )
            )
            value = 0.0
        return ast.Number(value, is_int, span)

    def ref(self, meta: Meta, cls: Token, param: Token) -> ast.Ref:
        return ast.Ref(self._ident(cls), self._ident(param), self._span(meta))

    # ---- header and sections ----
    def start(self, meta: Meta, header: ast.Header, *sections: ast.Section) -> ast.Document:
        return ast.Document(header, sections, self._span(meta))

    def header(self, meta: Meta, name: Token, description: Token | None) -> ast.Header:
        desc = self._string(description) if description is not None else None
        return ast.Header(self._ident(name), desc, self._span(meta))

    def oomdp(self, meta: Meta, *items: ast.ClassDecl | ast.NoiseDecl) -> ast.Oomdp:
        return ast.Oomdp(items, self._span(meta))

    def class_decl(
        self, meta: Meta, distractor: Token | None, name: Token, *params: ast.ParamDecl
    ) -> ast.ClassDecl:
        return ast.ClassDecl(self._ident(name), params, distractor is not None, self._span(meta))

    def param_decl(
        self,
        meta: Meta,
        name: Token,
        kind: Token,
        lo: ast.Number,
        hi: ast.Number,
        unit: Token | None,
    ) -> ast.ParamDecl:
        unit_ident = self._ident(unit) if unit is not None else None
        return ast.ParamDecl(self._ident(name), self._ident(kind), lo, hi, unit_ident, self._span(meta))

    def noise_decl(self, meta: Meta, kind: Token, *settings: ast.Setting) -> ast.NoiseDecl:
        return ast.NoiseDecl(self._ident(kind), settings, self._span(meta))

    def propositions(self, meta: Meta, *props: ast.PropDecl) -> ast.Propositions:
        return ast.Propositions(props, self._span(meta))

    def collect_prop(self, meta: Meta, name: Token, cls: Token) -> ast.CollectProp:
        return ast.CollectProp(self._ident(name), self._ident(cls), self._span(meta))

    def event_prop(
        self,
        meta: Meta,
        name: Token,
        event: Token,
        requires: tuple[ast.Condition, ...] | None,
        effects: tuple[ast.Effect, ...] | None,
    ) -> ast.EventProp:
        return ast.EventProp(
            self._ident(name), self._string(event), requires or (), effects or (), self._span(meta)
        )

    def requires(self, meta: Meta, *conditions: ast.Condition) -> tuple[ast.Condition, ...]:
        return conditions

    def effects(self, meta: Meta, *effects: ast.Effect) -> tuple[ast.Effect, ...]:
        return effects

    def condition(self, meta: Meta, ref: ast.Ref, op: str, value: ast.Number) -> ast.Condition:
        return ast.Condition(ref, op, value, self._span(meta))

    def effect(self, meta: Meta, ref: ast.Ref, op: str, value: ast.Number) -> ast.Effect:
        return ast.Effect(ref, op, value, self._span(meta))

    def compare_op(self, meta: Meta, tok: Token) -> str:
        return str(tok)

    effect_op = compare_op
    pattern_kind = compare_op

    def objective(self, meta: Meta, formula: ast.FormulaNode) -> ast.Objective:
        return ast.Objective(formula, self._span(meta))

    def target(
        self, meta: Meta, initial: tuple[ast.Assign, ...], goal: tuple[ast.Assign, ...] | None
    ) -> ast.Target:
        return ast.Target(initial, goal, self._span(meta))

    def initial(self, meta: Meta, *assigns: ast.Assign) -> tuple[ast.Assign, ...]:
        return assigns

    goal = initial

    def assign(self, meta: Meta, ref: ast.Ref, value: ast.Number) -> ast.Assign:
        return ast.Assign(ref, value, self._span(meta))

    def environment(self, meta: Meta, env_id: Token, *settings: ast.Setting) -> ast.Environment:
        return ast.Environment(self._string(env_id), settings, self._span(meta))

    def curriculum(self, meta: Meta, kind: Token, *items: ast.Setting | ast.Pattern) -> ast.Curriculum:
        return ast.Curriculum(self._ident(kind), items, self._span(meta))

    def pattern(self, meta: Meta, kind: str, *conditions: ast.Condition) -> ast.Pattern:
        return ast.Pattern(kind, conditions, self._span(meta))  # type: ignore[arg-type]

    def training(self, meta: Meta, *settings: ast.Setting) -> ast.Training:
        return ast.Training(settings, self._span(meta))

    # ---- settings ----
    def setting(self, meta: Meta, *parts: Token | ast.Value) -> ast.Setting:
        *keys, value = parts  # key tokens, then the value (a dotted key: `recipe.trees`)
        first, last = self._span(keys[0]), self._span(keys[-1])  # type: ignore[arg-type]
        key = ast.Ident(
            ".".join(map(str, keys)), Span(first.file, first.line, first.col, last.end_line, last.end_col)
        )
        return ast.Setting(key, value, self._span(meta))  # type: ignore[arg-type]

    def string_value(self, meta: Meta, tok: Token) -> ast.String:
        return self._string(tok)

    def name_value(self, meta: Meta, tok: Token) -> ast.Ident:
        return self._ident(tok)

    def relative_value(self, meta: Meta, divisor: ast.Number) -> ast.RelativeValue:
        return ast.RelativeValue(divisor, self._span(meta))

    def threshold_value(
        self, meta: Meta, metric: Token, value: ast.Number, window: ast.Number
    ) -> ast.ThresholdValue:
        return ast.ThresholdValue(self._ident(metric), value, window, self._span(meta))

    def fraction_value(self, meta: Meta, fraction: ast.Number, seed: ast.Number | None) -> ast.FractionValue:
        return ast.FractionValue(fraction, seed, self._span(meta))


def _shorten(text: str, limit: int = 24) -> str:
    return text if len(text) <= limit else f"{text[:10]}…{text[-6:]} ({len(text)} characters)"


def make_transformer(file: str, diagnostics: list[Diagnostic]) -> Transformer:
    """The transformer for the whole grammar (ltlf.lark's rules live in the `ltlf` namespace)."""
    return merge_transformers(DocumentBuilder(file, diagnostics), ltlf=FormulaBuilder(file, diagnostics))
