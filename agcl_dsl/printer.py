"""AST → canonical `.agcl` text, and span-free LTLf formulas → text with minimal parentheses.

`format_document` prints one layout (two-space indents, one section per paragraph, one class, proposition,
assignment or setting per line); parsing its output gives back the same tree (spans aside), so printing is
idempotent. Comments are not part of the tree and are not printed. `format_formula` follows the precedence
ladder of grammars/ltlf.lark: a child is parenthesised only where the ladder would otherwise regroup it.
"""

from __future__ import annotations

from agcl_dsl import ast
from agcl_dsl.checks.lower import to_formula
from agcl_dsl.ltlf import formula as f

INDENT = "  "
MAX_LINE = 100

# ---- formulas ---------------------------------------------------------------------------------------------
# (symbol, precedence, associativity) per binary operator; higher precedence binds tighter.
_BINARY: dict[type, tuple[str, int, str]] = {
    f.Iff: ("<->", 1, "left"),
    f.Implies: ("->", 2, "right"),
    f.Or: ("|", 3, "left"),
    f.And: ("&", 4, "left"),
    f.Until: ("U", 5, "right"),
    f.Release: ("R", 5, "right"),
    f.WeakUntil: ("W", 5, "right"),
}
_UNARY: dict[type, str] = {f.Not: "!", f.Next: "X", f.WeakNext: "WX", f.Eventually: "F", f.Always: "G"}
_UNARY_PREC = 6
_ATOM_PREC = 7


def _precedence(node: f.Formula) -> int:
    if type(node) in _BINARY:
        return _BINARY[type(node)][1]
    return _UNARY_PREC if type(node) in _UNARY else _ATOM_PREC


def format_formula(node: f.Formula) -> str:
    """`node` as LTLf text that parses back to `node`, with the fewest parentheses the ladder allows."""
    if isinstance(node, f.Atom):
        return node.name
    if isinstance(node, f.Const):
        return "true" if node.value else "false"
    if isinstance(node, f.Last):
        return "last"
    if type(node) in _UNARY:
        arg = node.arg  # type: ignore[attr-defined]
        text = format_formula(arg)
        if _precedence(arg) < _UNARY_PREC:
            return f"{_UNARY[type(node)]}({text})"
        return f"!{text}" if isinstance(node, f.Not) else f"{_UNARY[type(node)]} {text}"
    symbol, prec, assoc = _BINARY[type(node)]
    left, right = node.left, node.right  # type: ignore[attr-defined]
    left_text = _grouped(left, prec + (assoc == "right"))
    right_text = _grouped(right, prec + (assoc == "left"))
    return f"{left_text} {symbol} {right_text}"


def _grouped(node: f.Formula, min_prec: int) -> str:
    text = format_formula(node)
    return f"({text})" if _precedence(node) < min_prec else text


# ---- documents --------------------------------------------------------------------------------------------
def format_document(doc: ast.Document) -> str:
    header = f"task {doc.header.name.text}"
    if doc.header.description is not None:
        header += f" {_string(doc.header.description)}"
    paragraphs = [header] + [_section(s) for s in doc.sections]
    return "\n\n".join(paragraphs) + "\n"


def _section(s: ast.Section) -> str:
    if isinstance(s, ast.Oomdp):
        return _block("oomdp", [_class(i) if isinstance(i, ast.ClassDecl) else _noise(i) for i in s.items])
    if isinstance(s, ast.Propositions):
        return _block("propositions", [_proposition(p) for p in s.props])
    if isinstance(s, ast.Objective):
        return _objective(to_formula(s.formula))
    if isinstance(s, ast.Target):
        parts = [_block("initial", [_assign(a) for a in s.initial])]
        if s.goal is not None:
            parts.append(_block("goal", [_assign(a) for a in s.goal]))
        return _block("target", parts)
    if isinstance(s, ast.Environment):
        return _block(f"environment {_string(s.id)}", [_setting(x) for x in s.settings])
    if isinstance(s, ast.Curriculum):
        items = [_setting(i) if isinstance(i, ast.Setting) else _pattern(i) for i in s.items]
        return _block(f"curriculum {s.kind.text}", items)
    assert isinstance(s, ast.Training)
    return _block("training", [_setting(x) for x in s.settings])


def _objective(formula: f.Formula) -> str:
    """One line when it fits; otherwise one top-level conjunct per line, `&` leading."""
    text = f"objective {format_formula(formula)};"
    if len(text) <= MAX_LINE or not isinstance(formula, f.And):
        return text
    conjuncts: list[f.Formula] = []
    node: f.Formula = formula
    while isinstance(node, f.And):
        conjuncts.append(node.right)
        node = node.left
    conjuncts.append(node)
    first, *rest = [_grouped(c, _BINARY[f.And][1] + 1) for c in reversed(conjuncts)]
    return "\n".join([f"objective\n    {first}"] + [f"  & {c}" for c in rest]) + ";"


def _block(head: str, lines: list[str]) -> str:
    if not lines:
        return f"{head} {{ }}"
    body = "\n".join(INDENT + line.replace("\n", "\n" + INDENT) for line in lines)
    return f"{head} {{\n{body}\n}}"


def _inline(head: str, items: list[str]) -> str:
    return f"{head} {{ {' '.join(items)} }}" if items else f"{head} {{ }}"


def _class(c: ast.ClassDecl) -> str:
    head = ("distractor " if c.distractor else "") + f"class {c.name.text}"
    return _inline(head, [_param(p) for p in c.params])


def _param(p: ast.ParamDecl) -> str:
    unit = f" {p.unit.text}" if p.unit is not None else ""
    return f"{p.name.text}: {p.kind.text} in [{_number(p.lo)}, {_number(p.hi)}]{unit};"


def _noise(n: ast.NoiseDecl) -> str:
    return _inline(f"noise {n.kind.text}", [_setting(s) for s in n.settings])


def _proposition(p: ast.PropDecl) -> str:
    if isinstance(p, ast.CollectProp):
        return f"{p.name.text} = collect {p.cls.text};"
    text = f"{p.name.text} = event {_string(p.event)}"
    if p.requires:
        text += " requires " + ", ".join(_condition(c) for c in p.requires)
    if p.effects:
        text += " effect " + ", ".join(f"{e.ref.text} {e.op} {_number(e.value)}" for e in p.effects)
    return text + ";"


def _condition(c: ast.Condition) -> str:
    return f"{c.ref.text} {c.op} {_number(c.value)}"


def _assign(a: ast.Assign) -> str:
    return f"{a.ref.text} = {_number(a.value)};"


def _pattern(p: ast.Pattern) -> str:
    return f"{p.kind} {{ {', '.join(_condition(c) for c in p.conditions)} }};"


def _setting(s: ast.Setting) -> str:
    return f"{s.key.text} = {_value(s.value)};"


def _value(v: ast.Value) -> str:
    if isinstance(v, ast.Number):
        return _number(v)
    if isinstance(v, ast.String):
        return _string(v)
    if isinstance(v, ast.Ident):
        return v.text
    if isinstance(v, ast.RelativeValue):
        return f"range / {_number(v.divisor)}"
    if isinstance(v, ast.ThresholdValue):
        return f"{v.metric.text} {_number(v.value)} over {_number(v.window)} episodes"
    seed = f" seed {_number(v.seed)}" if v.seed is not None else ""
    return f"fraction {_number(v.fraction)}{seed}"


def _number(n: ast.Number) -> str:
    if n.is_int:
        return str(int(n.value))
    return repr(float(n.value))


def _string(s: ast.String) -> str:
    escaped = s.value.replace("\\", "\\\\").replace('"', '\\"')
    return f'"{escaped}"'
