"""Random small search instances: DFA-like layered graphs of slots with random OOMDP ranges (for tests)."""

from __future__ import annotations

from hypothesis import strategies as st

from solver.instance import GoalOp, Instance, ParamSpec, PathSpec, Slot


@st.composite
def instances(draw, max_params: int = 3, max_layers: int = 3, max_width: int = 2, max_values: int = 3):
    n_params = draw(st.integers(1, max_params))
    params = []
    for j in range(n_params):
        lo = draw(st.integers(0, 2))
        hi = lo + draw(st.integers(1, 4))
        target = draw(st.sampled_from([0, hi, draw(st.integers(lo, hi))]))
        goal = draw(st.integers(lo, hi))
        params.append(ParamSpec(f"c{j}.p", "int", float(lo), float(hi), float(target), float(goal)))
    n_layers = draw(st.integers(1, max_layers))
    widths = [draw(st.integers(1, max_width)) for _ in range(n_layers)]
    slots: list[Slot] = []
    layer_slots: list[list[int]] = []
    node = 1
    for width in widths:
        ids = []
        for _ in range(width):
            domains, goals = [], []
            for p in params:
                a = draw(st.integers(int(p.lo), int(p.hi)))
                b = min(int(p.hi), a + draw(st.integers(0, max_values - 1)))
                domains.append(tuple(float(v) for v in range(a, b + 1)))
                goals.append(
                    GoalOp(True, float(draw(st.integers(int(p.lo), int(p.hi)))))
                    if draw(st.booleans()) and draw(st.booleans())
                    else GoalOp(False, float(draw(st.integers(-1, 1))))
                )
            ids.append(len(slots))
            slots.append(Slot(node, (0, node), (), tuple(domains), tuple(goals)))
            node += 1
        layer_slots.append(ids)
    # paths: a random subset of the layered routes (each consecutive pair of layers an edge), at least one
    routes: list[tuple[int, ...]] = [()]
    for ids in layer_slots:
        routes = [r + (s,) for r in routes for s in ids]
    chosen = draw(st.lists(st.sampled_from(routes), min_size=1, max_size=min(4, len(routes)), unique=True))
    # optionally skip layers so paths have different lengths
    paths = []
    for r in sorted(chosen):
        keep = tuple(s for s in r if draw(st.integers(0, 4)) > 0)
        nodes = (0, *(slots[s].node for s in keep), node)
        paths.append(PathSpec(nodes, tuple("e" for _ in nodes[1:]), keep))
    paths = list(dict.fromkeys(paths))
    target_initial = tuple(draw(st.integers(int(p.lo), int(p.hi))) * 1.0 for p in params)
    params = [
        ParamSpec(p.ref, p.kind, p.lo, p.hi, t, p.goal_target)
        for p, t in zip(params, target_initial, strict=True)
    ]
    return Instance(
        tuple(params),
        tuple(slots),
        tuple(paths),
        target_initial,
        tuple(p.goal_target for p in params),
        (node,),
    )
