"""Easier replacements for a source task: what the runtime trains in a source's slot when it misses its
threshold, instead of dropping it (the learner option `repair_failed_sources`).

A source task is a configuration x of a slot (`solver.instance.Slot`: a DFA node, the prefix of events
reaching it, the per-parameter domains from which that prefix executes). A replacement keeps the slot (the
same node, prefix and goal map, so it is the same objective) and takes another configuration, two kinds:
- `between`: each parameter halfway from the task's predecessor's value p to its own x (its in-edge of the
  largest β, ties by vertex id), (p + x) / 2, an integer rounded toward p;
- `smaller_world`: x with each parameter the solver's cost terms price (`solver.cost`: on `agcl/Crafting-v0`
  the world's side, `world_size.width` and `.height`) shrunk by `SHRINK`, rounded down when an integer,
  never below the predecessor's value where that is smaller than x's.
Each value is then projected onto the slot's domain (the nearest value the prefix can execute from, ties
toward p), so the replacement is a task of P(ω) the search itself could have chosen. A proposal is kept only
when it differs from x, is no dearer than x by the solver's own cost terms (`solver.cost.task_cost`), honours
the model's `forbid` patterns and the environment can build it (`realisable`). Proposals are ordered easiest
first (lower predicted cost; ties: `between` first, as it is the nearer to a task already learned), and two
with the same configuration are one. Everything is a function of its arguments: the same slot, x and
predecessor give the same proposals.

`with_repairs` writes them into plan.json (each source vertex's `repairs`) when the model's training options
ask for repair (`repair_failed_sources = true`), and only then, so a plan that does not use them is the
same bytes as without this module; the runtime reads them from there (it never imports the solver).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal

from agcl_dsl.model import Model
from agcl_dsl.plan import PlanEdge, PlanRepair, Vertex
from solver.cost import task_cost
from solver.instance import Config, Domain, Instance, IntRange, Slot, matches

RepairKind = Literal["between", "smaller_world"]
KINDS: tuple[RepairKind, ...] = ("between", "smaller_world")
SHRINK = 0.8  # smaller_world: the side's factor


@dataclass(frozen=True, slots=True)
class Replacement:
    """One proposal: its kind, the configuration and its goal (one value per `Instance.params`)."""

    kind: RepairKind
    config: Config
    goal: Config


def nearest(domain: Domain, x: float, toward: float, continuous: bool = False) -> float:
    """The value of `domain` nearest to x (ties: the one nearer to `toward`); a continuous domain is the
    interval [domain[0], domain[-1]], x clipped to it."""
    lo, hi = domain[0], domain[-1]
    if continuous:
        return min(max(x, lo), hi)
    if isinstance(domain, IntRange):
        base = min(max(x, float(lo)), float(hi))
        candidates = []
        for step in range(len(domain.excluded) + 2):  # the nearest kept integers below and above
            for v in (math.floor(base) - step, math.ceil(base) + step):
                if v in domain:
                    candidates.append(float(v))
            if candidates:
                break
        values: Sequence[float] = candidates
    else:
        values = domain
    return min(values, key=lambda v: (abs(v - x), abs(v - toward), v))


def _halfway(p: float, x: float, is_int: bool) -> float:
    mid = (p + x) / 2
    if not is_int:
        return mid
    return float(math.floor(mid) if p < x else math.ceil(mid))


def _project(slot: Slot, values: Sequence[float], toward: Sequence[float]) -> Config:
    return tuple(
        nearest(d, v, t, bool(slot.continuous and slot.continuous[j]))
        for j, (d, v, t) in enumerate(zip(slot.domains, values, toward, strict=True))
    )


def between(inst: Instance, slot: Slot, config: Config, predecessor: Config) -> Config:
    """The configuration halfway from the predecessor's to `config`, projected onto the slot's domains."""
    kinds = [p.kind == "int" for p in inst.params]
    mid = [_halfway(p, x, k) for p, x, k in zip(predecessor, config, kinds, strict=True)]
    return _project(slot, mid, predecessor)


def smaller_world(inst: Instance, slot: Slot, config: Config, predecessor: Config | None) -> Config | None:
    """`config` with its world shrunk (module docstring); None when no parameter has a cost term."""
    sized = [j for j, p in enumerate(inst.params) if p.cost[0] > 0]
    if not sized:
        return None
    values = list(config)
    for j in sized:
        side = config[j] * SHRINK
        side = float(math.floor(side)) if inst.params[j].kind == "int" else side
        if predecessor is not None and predecessor[j] < config[j]:
            side = max(side, predecessor[j])
        values[j] = float(side)
    return _project(slot, values, predecessor if predecessor is not None else config)


def replacements(
    inst: Instance,
    slot_index: int,
    config: Config,
    predecessor: Config | None,
    realisable: Callable[[Config], bool] = lambda _: True,
) -> tuple[Replacement, ...]:
    """The easier replacements of the source task `config` of slot `slot_index`, easiest first (module
    docstring); `predecessor`: the configuration of its in-edge of the largest β (None: it has none)."""
    slot = inst.slots[slot_index]
    own = task_cost(inst.params, config)
    proposed: list[tuple[RepairKind, Config]] = []
    if predecessor is not None:
        proposed.append(("between", between(inst, slot, config, predecessor)))
    smaller = smaller_world(inst, slot, config, predecessor)
    if smaller is not None:
        proposed.append(("smaller_world", smaller))
    kept: dict[Config, Replacement] = {}
    for kind, c in proposed:
        if c == config or c in kept or task_cost(inst.params, c) > own:
            continue
        if any(matches(f, c) for f in inst.forbid) or not realisable(c):
            continue
        kept[c] = Replacement(kind, c, slot.goal_of(c))
    return tuple(
        sorted(kept.values(), key=lambda r: (task_cost(inst.params, r.config), KINDS.index(r.kind), r.config))
    )


REPAIR_OPTION = "repair_failed_sources"


def asks_for_repair(model: Model) -> bool:
    return dict(model.training.options).get(REPAIR_OPTION) is True


def with_repairs(
    model: Model,
    inst: Instance,
    chosen: dict[str, tuple[int | None, Config]],
    edges: Sequence[PlanEdge],
    vertices: Sequence[Vertex],
    digits: int = 12,
) -> list[Vertex]:
    """The plan's vertices, each source with its `repairs` when the model asks for them (`asks_for_repair`);
    `chosen`: vertex id → (slot, configuration), `edges` with their β (the predecessor is the in-edge of the
    largest β, ties by source id)."""
    if not asks_for_repair(model):
        return list(vertices)
    import dataclasses

    from solver.buildability import unrealisable

    refs = [p.ref for p in inst.params]

    def buildable(c: Config) -> bool:
        return unrealisable(model, dict(zip(refs, c, strict=True))) is None

    def assignment(c: Config) -> tuple[tuple[str, float], ...]:
        return tuple((r, round(float(v), digits) + 0.0) for r, v in zip(refs, c, strict=True))

    out = []
    for v in vertices:
        slot, config = chosen[v.id]
        if slot is None:
            out.append(v)
            continue
        ins = sorted((e for e in edges if e.dst == v.id), key=lambda e: (-e.beta, e.src))
        pred = chosen[ins[0].src][1] if ins else None
        found = replacements(inst, slot, config, pred, buildable)
        repairs = tuple(PlanRepair(r.kind, assignment(r.config), assignment(r.goal)) for r in found)
        out.append(dataclasses.replace(v, repairs=repairs))
    return out
