"""The last step: an AST that passed every check → the span-free, resolved `Model` (with where parts were
written).

`lower` assumes the checks found no error; it reads setting values through `settings.values`, the same code
that judged them.
"""

from __future__ import annotations

import hashlib

from agcl_dsl import ast, model
from agcl_dsl.checks.context import Context
from agcl_dsl.checks.propositions import event_name
from agcl_dsl.checks.settings import TRAINING_FIELDS, values
from agcl_dsl.ltlf import formula as f
from agcl_dsl.ltlf.operators import BY_SYMBOL
from agcl_dsl.source import Span


def to_formula(node: ast.FormulaNode) -> f.Formula:
    if isinstance(node, ast.FAtom):
        return f.Atom(node.name)
    if isinstance(node, ast.FConst):
        return f.Const(node.value)
    if isinstance(node, ast.FLast):
        return f.Last()
    if isinstance(node, ast.FUnary):
        return BY_SYMBOL[node.op].node(to_formula(node.arg))  # type: ignore[call-arg]
    assert isinstance(node, ast.FBinary)
    return BY_SYMBOL[node.op].node(to_formula(node.left), to_formula(node.right))  # type: ignore[call-arg]


def lower(ctx: Context, source: bytes) -> model.Model:
    doc = ctx.doc
    objective = ctx.first(ast.Objective)
    target = ctx.first(ast.Target)
    env = ctx.first(ast.Environment)
    assert objective is not None and target is not None and env is not None
    cur = ctx.first(ast.Curriculum)
    tr = ctx.first(ast.Training)
    return model.Model(
        name=doc.header.name.text,
        description=doc.header.description.value if doc.header.description else "",
        source_file=doc.span.file,
        source_sha256=hashlib.sha256(source).hexdigest(),
        classes=tuple(_oclass(c) for c in ctx.classes.values()),
        propositions=tuple(_proposition(p) for p in ctx.props.values()),
        objective=to_formula(objective.formula),
        target=model.Target(
            initial=_state(target.initial),
            goal=_state(target.goal) if target.goal is not None else None,
        ),
        environment=_environment(env),
        curriculum=_curriculum(cur),
        training=_training(tr),
        noise=_noise(ctx.noise()),
        spans=_spans(ctx),
    )


def _oclass(c: ast.ClassDecl) -> model.OClass:
    params = tuple(
        model.Param(p.name.text, p.kind.text, p.lo.value, p.hi.value, p.unit.text if p.unit else None)  # type: ignore[arg-type]
        for p in c.params
    )
    return model.OClass(c.name.text, params, c.distractor)


def _proposition(p: ast.PropDecl) -> model.Proposition:
    if isinstance(p, ast.CollectProp):
        cls = p.cls.text
        return model.Proposition(
            p.name.text,
            event_name(p),
            requires=(model.Condition(f"{cls}.env", ">=", 1.0),),
            effects=(model.Effect(f"{cls}.env", "-=", 1.0), model.Effect(f"{cls}.inv", "+=", 1.0)),
        )
    return model.Proposition(
        p.name.text,
        p.event.value,
        requires=tuple(_condition(c) for c in p.requires),
        effects=tuple(model.Effect(e.ref.text, e.op, e.value.value) for e in p.effects),  # type: ignore[arg-type]
    )


def _condition(c: ast.Condition) -> model.Condition:
    return model.Condition(c.ref.text, c.op, c.value.value)  # type: ignore[arg-type]


def _state(assigns: tuple[ast.Assign, ...]) -> tuple[tuple[str, float], ...]:
    return tuple(sorted((a.ref.text, float(a.value.value)) for a in assigns))


def _environment(env: ast.Environment) -> model.Environment:
    found = values("environment", env.settings)
    events = found.pop("events_per_step", 1)
    return model.Environment(env.id.value, tuple(sorted(found.items())), events)  # type: ignore[arg-type]


def _curriculum(cur: ast.Curriculum | None) -> model.Curriculum:
    if cur is None:
        return model.Curriculum("graph")
    found = values("curriculum", tuple(i for i in cur.items if isinstance(i, ast.Setting)))
    fraction, seed = found.pop("candidates", (None, 0))  # type: ignore[misc]
    patterns = [i for i in cur.items if isinstance(i, ast.Pattern)]
    return model.Curriculum(
        kind=cur.kind.text,  # type: ignore[arg-type]
        candidates_fraction=fraction,
        candidates_seed=seed,
        require=tuple(tuple(_condition(c) for c in p.conditions) for p in patterns if p.kind == "require"),
        forbid=tuple(tuple(_condition(c) for c in p.conditions) for p in patterns if p.kind == "forbid"),
        **found,  # type: ignore[arg-type]
    )


def _training(tr: ast.Training | None) -> model.Training:
    if tr is None:
        return model.Training()
    found = values("training", tr.settings)
    known = {k: v for k, v in found.items() if k in TRAINING_FIELDS}
    options = tuple(sorted((k, v) for k, v in found.items() if k not in TRAINING_FIELDS))
    return model.Training(**known, options=options)  # type: ignore[arg-type]


def _noise(n: ast.NoiseDecl | None) -> model.Noise | None:
    if n is None:
        return None
    found = values("noise", n.settings)
    sigma, relative = found["sigma"]  # type: ignore[misc]
    return model.Noise(n.kind.text, sigma, relative, found.get("seed", 0))  # type: ignore[arg-type]


def _spans(ctx: Context) -> tuple[tuple[str, Span], ...]:
    out: list[tuple[str, Span]] = [("task", ctx.doc.header.span)]
    sections = {name: ctx.first(kind) for kind, name in ast.SECTION_NAMES.items()}
    out += [(k, s.span) for k, s in sections.items() if s is not None]
    objective = sections["objective"]
    if isinstance(objective, ast.Objective):
        out.append(("objective.formula", objective.formula.span))
    out += [(f"class.{name}", c.span) for name, c in ctx.classes.items()]
    out += [(f"proposition.{name}", p.span) for name, p in ctx.props.items()]
    target = sections["target"]
    if isinstance(target, ast.Target):
        out += [(f"target.initial.{a.ref.text}", a.span) for a in target.initial]
        out += [(f"target.goal.{a.ref.text}", a.span) for a in target.goal or ()]
    noise = ctx.noise()
    if noise is not None:
        out.append(("noise", noise.span))
    for key, block in (("environment", sections["environment"]), ("training", sections["training"])):
        if isinstance(block, ast.Environment | ast.Training):
            out += [(f"{key}.{s.key.text}", s.span) for s in block.settings]
    cur = sections["curriculum"]
    if isinstance(cur, ast.Curriculum):
        out += [(f"curriculum.{i.key.text}", i.span) for i in cur.items if isinstance(i, ast.Setting)]
        for kind in ("require", "forbid"):
            pats = [i for i in cur.items if isinstance(i, ast.Pattern) and i.kind == kind]
            out += [(f"curriculum.{kind}.{n}", p.span) for n, p in enumerate(pats)]
    return tuple(out)
