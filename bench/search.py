"""Benchmark: the curriculum search against the paper's Algorithm 1 (`solver.exhaustive`) on the same inputs.

Run: .venv/bin/python bench/search.py [--repeats 3]
Prints, per instance, |Ψ| and the median (min–max) wall time of the exhaustive algorithm and of the solver for
the sequence curriculum (the min-plus passes `compile` uses, and the MILP with its tie-break solves that task
patterns need; same answer checked) and for the η-DAG (exhaustive
enumerate-then-merge vs the min-plus passes, same vertices and edges checked), run alternately A B A B, with
the ratio per pair and its median. Then one instance with more than 10^30 candidates for the solver alone, and
the wall time of `agclc compile examples/pogo_stick.agcl` as a whole process (interpreter start included).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from agcl_dsl.frontend import load_model  # noqa: E402
from agcl_dsl.ltlf.construct import to_dfa  # noqa: E402
from solver import dag, exhaustive, search  # noqa: E402
from solver.instance import GoalOp, Instance, ParamSpec, PathSpec, Slot  # noqa: E402
from solver.tasks import build_instance  # noqa: E402

JUMP = "smooth"


def pogo_instance(width: int, height: int, inventory: bool) -> Instance:
    """The pogo-stick task with world_size.width ∈ [12 − width, 12], height ∈ [12 − height, 12], a table
    always present and (unless `inventory`) inventories only as large as the effects need: the paper's task
    with narrower ranges (`full_pogo` is the task itself)."""
    model = load_model(ROOT / "examples" / "pogo_stick.agcl")
    bounds = {"width": (12 - width, 12), "height": (12 - height, 12), "crafting_table.env": (1, 1)}

    def param(c, p):
        lo, hi = bounds.get(p.name if c.name == "world_size" else c.ref(p.name), (p.lo, p.hi))
        if p.name == "inv" and not inventory:
            lo, hi = 0, {"trees": 2, "rocks": 1}[c.name]
        return dataclasses.replace(p, lo=float(lo), hi=float(hi))

    classes = tuple(
        dataclasses.replace(c, params=tuple(param(c, p) for p in c.params)) for c in model.classes
    )
    narrowed = dataclasses.replace(model, classes=classes)
    return build_instance(narrowed, to_dfa(narrowed.objective))


def full_pogo() -> Instance:
    model = load_model(ROOT / "examples" / "pogo_stick.agcl")
    return build_instance(model, to_dfa(model.objective))


def chain_instance(length: int, params: int, values: int) -> Instance:
    """A DFA chain ω0 → … → ω_{length+1} (one path, `length` source slots) over `params` integer parameters
    with `values` values each; slot k's goal takes 1 from parameter k mod params (as collecting does)."""
    specs = tuple(
        ParamSpec(f"c{j}.n", "int", 0.0, float(values - 1), float(values - 1), 0.0) for j in range(params)
    )
    domain = tuple(float(v) for v in range(values))
    slots = tuple(
        Slot(
            k + 1,
            tuple(range(k + 2)),
            (),
            (domain,) * params,
            tuple(GoalOp(False, -1.0 if j == k % params else 0.0) for j in range(params)),
        )
        for k in range(length)
    )
    path = PathSpec(tuple(range(length + 2)), ("e",) * (length + 1), tuple(range(length)))
    target = tuple(float(values - 1) for _ in range(params))
    return Instance(specs, slots, (path,), target, (0.0,) * params, (length + 1,))


def machine() -> str:
    try:
        cpu = next(x for x in Path("/proc/cpuinfo").read_text().splitlines() if x.startswith("model name"))
        name = cpu.split(":", 1)[1].strip()
    except (OSError, StopIteration):
        name = platform.machine()
    return f"{name}, {os.cpu_count()} cores visible, CPU only"


def timed(fn):
    t = time.perf_counter()
    out = fn()
    return time.perf_counter() - t, out


def side_by_side(a, b, repeats: int):
    """Alternate a and b; return their times and the per-pair ratios a/b."""
    ta, tb, ratios = [], [], []
    ra = rb = None
    for _ in range(repeats):
        x, ra = timed(a)
        y, rb = timed(b)
        ta.append(x)
        tb.append(y)
        ratios.append(x / y)
    return ta, tb, ratios, ra, rb


def fmt(ts: list[float]) -> str:
    return f"{statistics.median(ts):9.4f} ({min(ts):.4f}–{max(ts):.4f})"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    print(f"# bench/search.py  {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    print(f"# {machine()}, {platform.python_implementation()} {platform.python_version()}")
    print(f"# jump = {JUMP}; times in seconds: median (min–max) over {args.repeats} alternating runs\n")
    cases = [
        ("chain L=2, 2 params × 3", chain_instance(2, 2, 3)),
        ("chain L=3, 2 params × 3", chain_instance(3, 2, 3)),
        ("chain L=4, 2 params × 3", chain_instance(4, 2, 3)),
        ("chain L=5, 2 params × 3", chain_instance(5, 2, 3)),
        # the largest pogo-stick instance under the exhaustive limit (width 11–12 already has 1.2M candidates)
        ("pogo, 12×12, small inventories", pogo_instance(0, 0, False)),
    ]
    head = f"{'instance':40s} {'|Ψ|':>9s} | {'what':8s} | {'exhaustive s':>24s} | {'solver s':>24s} | ratio"
    print(head)
    print("-" * len(head))
    for name, inst in cases:
        n = inst.num_candidates()
        ta, tb, ratios, ex, got = side_by_side(
            lambda inst=inst: exhaustive.sequence(inst, JUMP),
            lambda inst=inst: search.sequence(inst, JUMP),
            args.repeats,
        )
        assert (ex.path, ex.configs) == (got.path, got.configs), name
        print(f"{name:40s} {n:9d} | sequence | {fmt(ta)} | {fmt(tb)} | {statistics.median(ratios):8.1f}×")
        ta, tb, ratios, ex, got = side_by_side(
            lambda inst=inst: exhaustive.sequence(inst, JUMP),
            lambda inst=inst: search.sequence(inst, JUMP, method="milp"),
            args.repeats,
        )
        assert (ex.path, ex.configs) == (got.path, got.configs), name
        print(f"{'':40s} {'':9s} | seq MILP | {fmt(ta)} | {fmt(tb)} | {statistics.median(ratios):8.1f}×")
        eta = ex.score + 0.02
        ta, tb, ratios, want, have = side_by_side(
            lambda inst=inst, eta=eta: exhaustive.eta_dag(inst, JUMP, eta),
            lambda inst=inst, eta=eta: dag.count_eta_dag(inst, JUMP, eta),
            args.repeats,
        )
        assert have.vertices == len(want.vertices), name
        assert have.edges == len(want.edges) or (not have.edges_exact and have.edges >= len(want.edges)), name
        print(f"{'':40s} {'':9s} | η-DAG    | {fmt(ta)} | {fmt(tb)} | {statistics.median(ratios):8.1f}×")
    print()
    per_candidate = statistics.median(ta) / cases[-1][1].num_candidates()
    pogo = full_pogo()
    print(
        f"the pogo-stick task itself: |Ψ| = {pogo.num_candidates()} candidates; at the exhaustive algorithm's"
    )
    print(
        f"last measured cost per candidate ({per_candidate * 1e6:.1f} µs) it would need about "
        f"{pogo.num_candidates() * per_candidate / 86400:.0f} days (an extrapolation, not a run)"
    )
    t, res = timed(lambda: search.sequence(pogo, JUMP))
    t2, size = timed(lambda: dag.count_eta_dag(pogo, JUMP, 0.3))
    print(
        f"solver on it: sequence {t:.3f} s (mean jump {res.score:.6f}); η-DAG size {t2:.3f} s "
        f"({size.vertices} vertices, {'' if size.edges_exact else '≤ '}{size.edges} edges)"
    )
    print()
    big = chain_instance(12, 6, 9)
    print(f"large: chain L=12, 6 params × 9 values: |Ψ| = {big.num_candidates():.3e} candidates")
    t, res = timed(lambda: search.sequence(big, JUMP, method="milp"))
    t2, dp = timed(lambda: search.sequence(big, JUMP))
    assert abs(res.score - dp.score) < 1e-7
    print(f"  sequence: MILP (+ tie-break solves) {t:.3f} s, min-plus {t2:.4f} s; mean jump {dp.score:.6f}")
    t, g = timed(lambda: search.graph(big, JUMP, 0.5, 12))
    print(f"  graph MILP (K 12, η 0.5) {t:.3f} s: {len(g.configs)} tasks, mean jump {g.objective:.6f}")
    print()
    walls = []
    for _ in range(5):
        t, _ = timed(
            lambda: subprocess.run(
                [
                    str(ROOT / ".venv" / "bin" / "agclc"),
                    "compile",
                    str(ROOT / "examples" / "pogo_stick.agcl"),
                    "-o",
                    "/tmp/agcl_bench_plan.json",
                ],
                check=True,
                capture_output=True,
            )
        )
        walls.append(t)
    print(f"agclc compile examples/pogo_stick.agcl (whole process, 5 runs): {fmt(walls)} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
