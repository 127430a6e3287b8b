"""What every check pass reads: the document, its sections by kind, and first-declaration lookup tables."""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import TypeVar

from agcl_dsl import ast
from agcl_dsl.diagnostics import Diagnostic

S = TypeVar("S")


@dataclass(frozen=True, slots=True)
class Context:
    doc: ast.Document
    classes: dict[str, ast.ClassDecl]  # first declaration of each name
    props: dict[str, ast.PropDecl]

    @classmethod
    def of(cls, doc: ast.Document) -> Context:
        classes: dict[str, ast.ClassDecl] = {}
        for c in all_classes(doc):
            classes.setdefault(c.name.text, c)
        props: dict[str, ast.PropDecl] = {}
        for p in all_props(doc):
            props.setdefault(p.name.text, p)
        return cls(doc, classes, props)

    def sections(self, kind: type[S]) -> tuple[S, ...]:
        return tuple(s for s in self.doc.sections if isinstance(s, kind))

    def first(self, kind: type[S]) -> S | None:
        found = self.sections(kind)
        return found[0] if found else None

    def param(self, ref: ast.Ref) -> tuple[ast.ClassDecl, ast.ParamDecl] | None:
        """The class and parameter a reference names, or None when either is undefined."""
        c = self.classes.get(ref.cls.text)
        if c is None:
            return None
        for p in c.params:
            if p.name.text == ref.param.text:
                return c, p
        return None

    def noise(self) -> ast.NoiseDecl | None:
        for o in self.sections(ast.Oomdp):
            for item in o.items:
                if isinstance(item, ast.NoiseDecl):
                    return item
        return None


def all_classes(doc: ast.Document) -> tuple[ast.ClassDecl, ...]:
    return tuple(
        item
        for s in doc.sections
        if isinstance(s, ast.Oomdp)
        for item in s.items
        if isinstance(item, ast.ClassDecl)
    )


def all_props(doc: ast.Document) -> tuple[ast.PropDecl, ...]:
    return tuple(p for s in doc.sections if isinstance(s, ast.Propositions) for p in s.props)


def all_refs(ctx: Context) -> tuple[ast.Ref, ...]:
    """Every `class.param` reference in the file, in source order of its section."""
    refs: list[ast.Ref] = []
    for p in ctx.props.values():
        if isinstance(p, ast.EventProp):
            refs += [c.ref for c in p.requires] + [e.ref for e in p.effects]
    for t in ctx.sections(ast.Target):
        refs += [a.ref for a in t.initial + (t.goal or ())]
    for cur in ctx.sections(ast.Curriculum):
        refs += [c.ref for item in cur.items if isinstance(item, ast.Pattern) for c in item.conditions]
    return tuple(refs)


def closest(name: str, candidates: list[str] | tuple[str, ...]) -> str | None:
    """The candidate closest to `name` by difflib's ratio (at least 0.6), or None."""
    close = difflib.get_close_matches(name, sorted(set(candidates)), n=1, cutoff=0.6)
    return close[0] if close else None


def mean_hint(close: str | None) -> tuple[str, ...]:
    """The hint naming a close candidate, or none."""
    return (f"did you mean '{close}'?",) if close is not None else ()


def did_you_mean(name: str, candidates: list[str] | tuple[str, ...]) -> tuple[str, ...]:
    return mean_hint(closest(name, candidates))


def error(code: str, message: str, node: object, *hints: str) -> Diagnostic:
    return Diagnostic(code, "error", message, getattr(node, "span", None), tuple(h for h in hints if h))


def warning(code: str, message: str, node: object, *hints: str) -> Diagnostic:
    return Diagnostic(code, "warning", message, getattr(node, "span", None), tuple(h for h in hints if h))
