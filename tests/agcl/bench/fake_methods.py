"""A recording stand-in for a method: what the benchmark runner passes to it is kept in CALLS."""

from __future__ import annotations

from runtime.baselines import MethodResult

CALLS: list[dict] = []


def record(plan, out_dir, settings, config, progress=None) -> MethodResult:
    CALLS.append({"plan": plan, "out_dir": out_dir, "settings": settings, "config": config})
    if progress is not None:
        progress("target", settings.budget // 2, 0.5)
    reached = settings.seed % 2 == 0
    spent = settings.budget // 2 if reached else settings.budget
    return MethodResult(
        method="fake",
        seed=settings.seed,
        budget=settings.budget,
        reached=reached,
        time_to_threshold=spent,
        source_interactions=0,
        target_interactions=spent,
        final_success=0.9 if reached else 0.1,
        wall_time_s=0.0,
        curve=((0, 0.0), (spent, 0.9 if reached else 0.1)),
    )
