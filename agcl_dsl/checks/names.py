"""Pass: names are declared once and every use resolves (E010–E015, E037, W001), with "did you mean" hints."""

from __future__ import annotations

from collections.abc import Iterable, Iterator

from agcl_dsl import ast
from agcl_dsl.checks.context import Context, all_classes, all_props, all_refs, did_you_mean, error, warning
from agcl_dsl.diagnostics import Diagnostic
from agcl_dsl.ltlf.operators import KEYWORDS


def check_names(ctx: Context) -> Iterator[Diagnostic]:
    yield from _duplicates((c.name for c in all_classes(ctx.doc)), "E013", "duplicate class '{}'")
    for c in all_classes(ctx.doc):
        what = f"duplicate parameter '{{}}' in class '{c.name.text}'"
        yield from _duplicates((p.name for p in c.params), "E014", what)
    yield from _duplicates((p.name for p in all_props(ctx.doc)), "E015", "duplicate proposition '{}'")
    for p in all_props(ctx.doc):
        if p.name.text in KEYWORDS:
            yield error(
                "E037",
                f"'{p.name.text}' is an LTLf keyword and cannot name a proposition",
                p.name,
                f"rename the proposition; {' '.join(KEYWORDS)} are reserved",
            )
        if isinstance(p, ast.CollectProp):
            yield from _class_use(ctx, p.cls)
    for ref in all_refs(ctx):
        yield from _ref_use(ctx, ref)
    yield from _objective_atoms(ctx)


def _duplicates(names: Iterable[ast.Ident], code: str, message: str) -> Iterator[Diagnostic]:
    """`message` has one `{}` for the name."""
    seen: dict[str, ast.Ident] = {}
    for n in names:
        if n.text in seen:
            first = seen[n.text].span.line
            yield error(code, message.format(n.text), n, f"first declared at line {first}")
        else:
            seen[n.text] = n


def _class_use(ctx: Context, name: ast.Ident) -> Iterator[Diagnostic]:
    if name.text not in ctx.classes:
        hints = did_you_mean(name.text, list(ctx.classes))
        declared = ", ".join(sorted(ctx.classes)) or "none yet"
        yield error(
            "E010",
            f"undefined class '{name.text}'",
            name,
            *hints,
            f"declare it in the `oomdp` section (`class {name.text} {{ … }}`); declared classes: {declared}",
        )


def _ref_use(ctx: Context, ref: ast.Ref) -> Iterator[Diagnostic]:
    cls = ctx.classes.get(ref.cls.text)
    if cls is None:
        yield from _class_use(ctx, ref.cls)
        return
    names = [p.name.text for p in cls.params]
    if ref.param.text not in names:
        yield error(
            "E011",
            f"class '{cls.name.text}' has no parameter '{ref.param.text}'",
            ref.param,
            *did_you_mean(ref.param.text, names),
            f"'{cls.name.text}' (line {cls.span.line}) declares: {', '.join(names) or 'no parameters'}",
        )


def _formula_atoms(node: ast.FormulaNode) -> Iterator[ast.FAtom]:
    stack = [node]
    while stack:
        n = stack.pop()
        if isinstance(n, ast.FAtom):
            yield n
        elif isinstance(n, ast.FUnary):
            stack.append(n.arg)
        elif isinstance(n, ast.FBinary):
            stack += [n.right, n.left]


def _objective_atoms(ctx: Context) -> Iterator[Diagnostic]:
    used: set[str] = set()
    for obj in ctx.sections(ast.Objective):
        for atom in _formula_atoms(obj.formula):
            used.add(atom.name)
            if atom.name not in ctx.props:
                yield error(
                    "E012",
                    f"proposition '{atom.name}' is used in the objective but not declared",
                    atom,
                    *did_you_mean(atom.name, list(ctx.props)),
                    "declare it in the 'propositions' section",
                )
    if ctx.sections(ast.Objective):
        for name, p in ctx.props.items():
            if name not in used:
                yield warning(
                    "W001",
                    f"proposition '{name}' is declared but not used in the objective",
                    p.name,
                    "remove it, or use it in the objective",
                )
