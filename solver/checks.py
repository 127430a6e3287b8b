"""The checks of a model's settings against its search instance, made before the search: task patterns need
listed values, `minimise = cost` needs a cost model and listed values, `scale = log` needs values ≥ 0 listed
one by one (E105; E107 for a range over the value limit)."""

from __future__ import annotations

from agcl_dsl.model import Model
from solver.errors import error_at
from solver.instance import Instance, IntRange


def check_patterns(model: Model, inst: Instance) -> None:
    """E105 when task patterns name real parameters that `--continuous exact` optimises (no listed values)."""
    if not inst.is_continuous():
        return
    mentioned = {c.param for p in (*model.curriculum.require, *model.curriculum.forbid) for c in p}
    real = sorted(r for r in mentioned if model.param(r).kind == "real")
    if real:
        raise error_at(
            model,
            "E105",
            f"task patterns on {', '.join(real)} need sampled values, not exact optimisation",
            "curriculum",
            "drop --continuous exact, or the patterns on real parameters",
        )


def check_cost(model: Model, inst: Instance) -> None:
    from solver.cost import has_cost

    if not has_cost(inst.params):
        raise error_at(
            model,
            "E105",
            f"`minimise = cost` needs a cost model; {model.environment.id} has none (solver/cost.py)",
            "curriculum.minimise",
            "use `minimise = jump`",
        )
    if inst.is_continuous():
        raise error_at(
            model,
            "E105",
            "`minimise = cost` needs sampled values, not exact optimisation of real parameters",
            "curriculum.minimise",
            "drop --continuous exact",
        )


def _lowest_scored(inst: Instance, j: int) -> tuple[float, str]:
    """The least value parameter j's score is taken at, and what takes it: its search range, the target's
    initial and goal values, and each source task's goal values (a slot's set value or its least initial
    value plus its shift, which an effect such as `-= 1` can take below the range)."""
    p = inst.params[j]
    found = [
        (p.lo, f"the low end of its range [{p.lo:g}, {p.hi:g}]"),
        (p.target, "the target's initial value"),
        (p.goal_target, "the target's goal value"),
    ]
    for slot in inst.slots:
        op = slot.goal[j]
        low = op.value if op.is_set else slot.domains[j][0] + op.value
        found.append((low, f"the goal state of a source task at DFA node {slot.node}"))
    return min(found, key=lambda f: f[0])


def check_scale(model: Model, inst: Instance) -> None:
    """`scale = log` scores log(1 + v): every value it scores must be ≥ 0 (a ratio of two sizes or counts;
    a quantity that can be negative has none), and it is affine on no interval, so every value is listed."""
    for j, p in enumerate(inst.params):
        low, what = _lowest_scored(inst, j)
        if low < 0:
            raise error_at(
                model,
                "E105",
                f"`scale = log` needs values ≥ 0 (it scores log(1 + v)); {p.ref} takes {low:g} ({what})",
                "curriculum.scale",
                "use `scale = linear` (the default) for a model whose parameters can be negative",
            )
    if inst.is_continuous():
        raise error_at(
            model,
            "E105",
            "`scale = log` needs sampled values, not exact optimisation of real parameters",
            "curriculum.scale",
            "drop --continuous exact",
        )
    if inst.is_wide():
        wide = next(
            (p.ref, len(d))
            for s in inst.slots
            for p, d in zip(inst.params, s.domains, strict=True)
            if isinstance(d, IntRange)
        )
        raise error_at(
            model,
            "E107",
            f"`scale = log` lists every value, and {wide[0]}'s integer range of {wide[1]:,} values is over"
            " the value limit",
            "curriculum.scale",
            "narrow the range, or raise the limit with `agclc compile --value-limit N`",
        )
