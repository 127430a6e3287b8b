"""AST → canonical `.agcl` text, and span-free LTLf formulas → text with minimal parentheses.

`format_document` prints one layout (two-space indents, one section per paragraph, one class, proposition,
assignment or setting per line; a class's parameters on its line while it fits in `MAX_LINE` characters, else
one per line); parsing its output gives back the same tree (spans aside), so printing is
idempotent. Comments are not part of the tree; given separately, they are printed next to the item they were
written at. `format_formula` follows the precedence
ladder of grammars/ltlf.lark (the operator table `agcl_dsl.ltlf.operators`): a child is parenthesised only
where the ladder would otherwise regroup it.
"""

from __future__ import annotations

from agcl_dsl import ast
from agcl_dsl.lower import to_formula
from agcl_dsl.ltlf import formula as f
from agcl_dsl.ltlf.operators import ATOM_PRECEDENCE, BY_NODE, UNARY_PRECEDENCE
from agcl_dsl.source import Span

INDENT = "  "
MAX_LINE = 100


# ---- formulas ---------------------------------------------------------------------------------------------
def _precedence(node: f.Formula) -> int:
    op = BY_NODE.get(type(node))
    return op.precedence if op is not None else ATOM_PRECEDENCE


def format_formula(node: f.Formula) -> str:
    """`node` as LTLf text that parses back to `node`, with the fewest parentheses the ladder allows."""
    if isinstance(node, f.Atom):
        return node.name
    if isinstance(node, f.Const):
        return "true" if node.value else "false"
    if isinstance(node, f.Last):
        return "last"
    op = BY_NODE[type(node)]
    if isinstance(node, f.Unary):
        text = format_formula(node.arg)
        if _precedence(node.arg) < UNARY_PRECEDENCE:
            return f"{op.symbol}({text})"
        return f"{op.prefix}{text}"
    assert isinstance(node, f.Binary)
    left_text = _grouped(node.left, op.precedence + (op.associativity == "right"))
    right_text = _grouped(node.right, op.precedence + (op.associativity == "left"))
    return f"{left_text} {op.symbol} {right_text}"


def _grouped(node: f.Formula, min_prec: int) -> str:
    text = format_formula(node)
    return f"({text})" if _precedence(node) < min_prec else text


# ---- documents --------------------------------------------------------------------------------------------
def format_document(doc: ast.Document, comments: tuple[ast.Comment, ...] = ()) -> str:
    """The canonical text of `doc`. `comments` (from `parser.scan_comments`) stay where they were: before the
    item they precede, at the end of the line of the item they follow, or before a block's closing brace."""
    c = _Comments(list(comments))
    header = f"task {doc.header.name.text}"
    if doc.header.description is not None:
        header += f" {_string(doc.header.description)}"
    paragraphs = [c.around(doc.header.span, header)]
    paragraphs += [c.around(s.span, _section(s, c)) for s in doc.sections]
    paragraphs += [t for t in c.rest()]
    return "\n\n".join(paragraphs) + "\n"


class _Comments:
    """The comments not yet printed, in source order; the printer takes them as it passes their positions."""

    def __init__(self, pending: list[ast.Comment]):
        self.pending = pending

    def before(self, line: int, col: int) -> list[str]:
        taken = []
        while self.pending and (self.pending[0].span.line, self.pending[0].span.col) < (line, col):
            taken.append(self.pending.pop(0).text)
        return taken

    def after(self, line: int, col: int) -> str:
        """The comment that starts on `line` at or after `col` (a trailing comment), or ''."""
        if self.pending and self.pending[0].span.line == line and self.pending[0].span.col >= col:
            return self.pending.pop(0).text
        return ""

    def around(self, span: Span, text: str) -> str:
        lines = self.before(span.line, span.col) + [text]
        trailing = self.after(span.end_line, span.end_col)
        return "\n".join(lines) + (f"  {trailing}" if trailing else "")

    def rest(self) -> list[str]:
        taken, self.pending = [c.text for c in self.pending], []
        return taken


Item = tuple[Span | None, str]  # a line of a block, with the span it was written at (None: no comments)


def _section(s: ast.Section, c: _Comments) -> str:
    if isinstance(s, ast.Oomdp):
        items = [(i.span, _class(i) if isinstance(i, ast.ClassDecl) else _noise(i)) for i in s.items]
        return _block("oomdp", items, c, s.span)
    if isinstance(s, ast.Propositions):
        return _block("propositions", [(p.span, _proposition(p)) for p in s.props], c, s.span)
    if isinstance(s, ast.Objective):
        return _objective(to_formula(s.formula))
    if isinstance(s, ast.Target):
        parts: list[Item] = [(None, _block("initial", [(a.span, _assign(a)) for a in s.initial], c, None))]
        if s.goal is not None:
            parts.append((None, _block("goal", [(a.span, _assign(a)) for a in s.goal], c, None)))
        return _block("target", parts, c, s.span)
    if isinstance(s, ast.Environment):
        return _block(f"environment {_string(s.id)}", [(x.span, _setting(x)) for x in s.settings], c, s.span)
    if isinstance(s, ast.Curriculum):
        items = [(i.span, _setting(i) if isinstance(i, ast.Setting) else _pattern(i)) for i in s.items]
        return _block(f"curriculum {s.kind.text}", items, c, s.span)
    assert isinstance(s, ast.Training)
    return _block("training", [(x.span, _setting(x)) for x in s.settings], c, s.span)


def _objective(formula: f.Formula) -> str:
    """One line when it fits; otherwise one top-level conjunct per line, `&` leading, and a conjunct that is
    still too long broken after the opening parenthesis of its outermost `X(`, `F(`, ... (`_lines`)."""
    text = f"objective {format_formula(formula)};"
    if len(text) <= MAX_LINE:
        return text
    conjuncts: list[f.Formula] = []
    node: f.Formula = formula
    while isinstance(node, f.And):
        conjuncts.append(node.right)
        node = node.left
    conjuncts.append(node)
    min_prec = BY_NODE[f.And].precedence + 1 if len(conjuncts) > 1 else 0
    out = ["objective"]
    for k, conjunct in enumerate(reversed(conjuncts)):
        first, *rest = _lines(conjunct, min_prec, MAX_LINE - len(_BODY))
        out += [("  & " if k else _BODY) + first, *(_BODY + line for line in rest)]
    return "\n".join(out) + ";"


_BODY = "    "  # the indent of an objective's lines


def _lines(node: f.Formula, min_prec: int, width: int, lead: int = 0, tail: int = 0) -> list[str]:
    """`_grouped(node, min_prec)` as lines of at most `width` characters where it can (`lead`, `tail`: how
    many characters precede its first line and follow its last): a unary operator over a parenthesised
    argument ends its line with `X(`, the argument follows on the next lines at the same indent and the
    parenthesis closes at its end, so a chain of nested eventualities reads top to bottom."""
    text = _grouped(node, min_prec)
    if lead + len(text) + tail <= width or isinstance(node, f.Atom | f.Const | f.Last):
        return [text]
    if _precedence(node) < min_prec:
        return _join("(", _lines(node, 0, width, lead + 1, tail + 1), ")")
    op = BY_NODE[type(node)]
    if isinstance(node, f.Unary):
        if _precedence(node.arg) < UNARY_PRECEDENCE:
            return [f"{op.symbol}(", *_join("", _lines(node.arg, 0, width, 0, tail + 1), ")")]
        return _join(op.prefix, _lines(node.arg, UNARY_PRECEDENCE, width, lead + len(op.prefix), tail), "")
    assert isinstance(node, f.Binary)
    left = _lines(node.left, op.precedence + (op.associativity == "right"), width, lead)
    before = (lead if len(left) == 1 else 0) + len(left[-1]) + len(op.symbol) + 2
    right = _lines(node.right, op.precedence + (op.associativity == "left"), width, before, tail)
    return [*left[:-1], f"{left[-1]} {op.symbol} {right[0]}", *right[1:]]


def _join(before: str, lines: list[str], after: str) -> list[str]:
    """`lines` with `before` glued to the start of the first and `after` to the end of the last."""
    lines = list(lines)
    lines[0] = before + lines[0]
    lines[-1] += after
    return lines


def _block(head: str, items: list[Item], c: _Comments, whole: Span | None) -> str:
    lines = [c.around(span, text) if span is not None else text for span, text in items]
    if whole is not None:  # comments left inside the braces go before the closing one
        lines += c.before(whole.end_line, whole.end_col - 1)
    if not lines:
        return f"{head} {{ }}"
    body = "\n".join(INDENT + line.replace("\n", "\n" + INDENT) for line in lines)
    return f"{head} {{\n{body}\n}}"


def _inline(head: str, items: list[str]) -> str:
    """`head { a; b; }` on one line when it fits (inside its section's indent), else one item per line."""
    if not items:
        return f"{head} {{ }}"
    line = f"{head} {{ {' '.join(items)} }}"
    if len(INDENT) + len(line) <= MAX_LINE:
        return line
    return f"{head} {{\n" + "".join(f"{INDENT}{item}\n" for item in items) + "}"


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
