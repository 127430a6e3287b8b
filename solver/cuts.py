"""Selection held to what the environment can build: trace paths through a slot of no buildable task are
dropped before the search, and every chosen source task the environment cannot build is cut (forbidden) and
the search run again (`solver.buildability.unrealisable`; E103 past `cut_limit`)."""

from __future__ import annotations

import dataclasses

from agcl_dsl.model import Model
from solver.buildability import CUT_LIMIT, has_build_rule, unrealisable
from solver.errors import error_at
from solver.instance import Config, Instance, Pattern
from solver.selection import Selection, selector
from solver.total_cost import CostModel

PRECHECK_LIMIT = 50_000  # configurations of one slot asked of the environment before the search


def _exact(config: Config) -> Pattern:
    return tuple((j, "==", v) for j, v in enumerate(config))


def _buildable_paths(inst: Instance, model: Model) -> Instance:
    """The instance less the trace paths through a slot none of whose tasks the environment can build
    (exact: the lazy cuts would forbid every one of them). Only slots of at most `PRECHECK_LIMIT`
    configurations are asked, each until one buildable task is found; E103 when no path is left."""
    if not has_build_rule(model):  # the catalogue states which tasks it builds, or it builds every one
        return inst
    refs = [p.ref for p in inst.params]
    dead: dict[int, str] = {}
    for i, s in enumerate(inst.slots):
        if s.is_continuous() or s.size() > PRECHECK_LIMIT:
            continue
        why = None
        for c in s.configs():
            why = unrealisable(model, dict(zip(refs, c, strict=True)))
            if why is None:
                break
        if why is not None:
            dead[i] = why
    if not dead:
        return inst
    paths = tuple(p for p in inst.paths if not dead.keys() & set(p.slots))
    if not paths:
        slot = min(dead)
        raise error_at(
            model,
            "E103",
            f"infeasible task space: the environment can build no task at DFA node {inst.slots[slot].node}"
            f" (all {inst.slots[slot].size():,} of its configurations are refused, e.g. {dead[slot]}),"
            " and every trace path passes such a node",
            "oomdp",
            "widen the ranges (e.g. larger worlds) so the tasks' objects fit",
        )
    return dataclasses.replace(inst, paths=paths)


def select_buildable(
    inst: Instance,
    model: Model,
    ids: dict[int, str],
    backend: str,
    cut_limit: int = CUT_LIMIT,
    cm: CostModel | None = None,
) -> tuple[Instance, Selection, tuple[Config, ...]]:
    """Select, then ask the environment to build every chosen source task
    (`solver.buildability.unrealisable`); each one it cannot build becomes a forbid pattern matching exactly
    that configuration and the search runs again (lazy cuts: exact, since the optimum over the remaining
    tasks is what the last search returns)."""
    select = selector(model, cm)
    refs = [p.ref for p in inst.params]
    inst = _buildable_paths(inst, model)
    cut: list[Config] = []
    while True:
        sel = select(inst, model, ids, backend)
        bad = sorted(
            {
                c
                for s, c in sel.chosen.values()
                if s is not None and unrealisable(model, dict(zip(refs, c, strict=True)))
            }
        )
        if not bad:
            return inst, sel, tuple(cut)
        cut += bad
        if len(cut) > cut_limit:  # counted before the next search
            why = unrealisable(model, dict(zip(refs, bad[0], strict=True)))
            raise error_at(
                model,
                "E103",
                f"infeasible task space: more than {cut_limit} chosen source tasks cannot be built ({why})",
                "oomdp",
                "narrow the ranges (or the noise) so small worlds do not hold more objects than they fit",
                f"or raise the limit of {cut_limit} excluded tasks with `agclc compile --cut-limit N`"
                " (each costs a search)",
            )
        inst = dataclasses.replace(inst, forbid=inst.forbid + tuple(_exact(c) for c in bad))
