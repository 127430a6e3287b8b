"""What a run leaves behind: DIR/results.json (schema-versioned), DIR/curves.csv, DIR/learning_curve.png, and
the summary table `agcl run` prints.

`build_results` builds the results document as its typed models (`runtime.results_model`), checked against
their types and bounds before anything is written; `write_all` writes it as `runtime.results_io` does.
Time-to-threshold counts every interaction the agent had: all source tasks of the curriculum plus the target's
interactions until its threshold first held. A target that never reached it within the budget is *censored*:
its time-to-threshold is then the interactions spent, a lower bound, and is flagged so. Tasks are laid end to
end in stage order (vertex ids sorted within a stage) to give each one an x-offset, as the paper plots them.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from pathlib import Path
from typing import IO, Any

from rich.console import Console
from rich.measure import Measurement
from rich.table import Table

from agcl_dsl.files import write_atomic
from agcl_dsl.plan import Plan
from runtime import kernels
from runtime.dqn import DQNConfig
from runtime.repair import RepairRecord
from runtime.results_io import check_results, results_text
from runtime.results_model import (
    RESULTS_VERSION,
    Handoff,
    Results,
    ResultsPlan,
    RunInfo,
    TargetOutcome,
    TaskRow,
)
from runtime.train import TaskOutcome


def atomic_write_text(path: Path, text: str) -> None:
    atomic_write_bytes(path, text.encode())


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """`agcl_dsl.files.write_atomic` into a folder made first (new files get the umask's mode)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(path, data)


def build_results(
    plan: Plan,
    plan_sha256: str,
    order: tuple[tuple[str, ...], ...],
    outcomes: dict[str, TaskOutcome],
    run: RunInfo,
    config: DQNConfig,
    wall_time_s: float,
    repairs: Sequence[RepairRecord] = (),
) -> Results:
    """The results.json document, with this process's platform and kernels (its workers inherit them: see
    `runtime.kernels`); a value its models refuse (a NaN, a negative count) is a bug, raised as
    typedjson.ShapeError (a ValueError) naming its JSON path."""
    tasks: list[TaskRow] = []
    offset = 0
    handoffs = handoff(outcomes, repairs)
    for stage_index, stage in enumerate(order):
        for vid in stage:
            res = outcomes[vid].result
            tasks.append(TaskRow.of(res, stage_index, offset, handoffs.get(vid)))
            offset += res.interactions
    target = outcomes[order[-1][0]].result
    curriculum = sum(t.interactions for t in tasks if not t.is_target)
    reached = target.threshold_interactions is not None
    results = Results(
        schema=RESULTS_VERSION,
        plan=ResultsPlan(
            task_name=plan.task_name,
            kind="scratch" if run.scratch else plan.curriculum.kind,
            plan_sha256=plan_sha256,
            source_file=plan.source_file,
            source_sha256=plan.source_sha256,
        ),
        run=run,
        dqn=config,
        threshold=plan.training.threshold,
        source_threshold=plan.training.source_threshold,
        stages=order,
        tasks=tuple(tasks),
        curriculum_interactions=curriculum,
        target=TargetOutcome(
            vertex_id=target.vertex_id,
            reached=reached,
            censored=not reached,
            time_to_threshold=curriculum
            + (target.threshold_interactions if reached else target.interactions),
            target_interactions=target.interactions,
            final_success=target.final_success,
        ),
        total_interactions=offset,
        wall_time_s=wall_time_s,
        platform=kernels.platform(),
        repairs=tuple(repairs),
    )
    check_results(results)
    return results


def handoff(outcomes: dict[str, TaskOutcome], repairs: Sequence[RepairRecord] = ()) -> dict[str, Handoff]:
    """What became of each task's network: "transferred" into a successor's initial network, "dropped"
    (it missed its threshold and was left out), or "replaced" (a repair task's network went on in its
    place, and that task gets the slot's handoff); tasks without successors (the target) are absent."""
    out: dict[str, Handoff] = {}
    for outcome in outcomes.values():
        for use in outcome.result.sources:
            if not use.dropped or use.vertex_id not in out:
                out[use.vertex_id] = "dropped" if use.dropped else "transferred"
    for r in repairs:
        if r.handed_on != r.vertex_id and r.vertex_id in out:
            out[r.handed_on], out[r.vertex_id] = out[r.vertex_id], "replaced"
        if r.retry is not None and r.handed_on != r.retry:
            out[r.retry] = "replaced"
    return out


def curves_csv(order: tuple[tuple[str, ...], ...], outcomes: dict[str, TaskOutcome]) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(
        [
            "vertex",
            "stage",
            "interactions",
            "global_interactions",
            "episodes",
            "success",
            "mean_return",
            "epsilon",
        ]
    )
    offset = 0
    for stage_index, stage in enumerate(order):
        for vid in stage:
            res = outcomes[vid].result
            for p in res.curve:
                writer.writerow(
                    [
                        vid,
                        stage_index,
                        p.interactions,
                        offset + p.interactions,
                        p.episodes,
                        f"{p.success:.4f}",
                        f"{p.mean_return:.3f}",
                        f"{p.epsilon:.4f}",
                    ]
                )
            offset += res.interactions
    return buf.getvalue()


HANDOFF_MARKERS: dict[str, tuple[str, str]] = {  # a source's handoff → its end marker and its words
    "transferred": ("o", "handed on"),
    "dropped": ("X", "dropped"),
    "replaced": ("s", "replaced"),
}
SOURCE_COLOURS = ("C1", "C2", "C4", "C5", "C6", "C7", "C8", "C9")  # C0 is the target's, C3 the threshold's


def learning_curve_figure(results: Results, outcomes: dict[str, TaskOutcome]) -> Any:
    """The learning curves as a matplotlib Figure: the target's rolling success in the lower panel, offset by
    the curriculum's interactions; above it, when there are source tasks, each source's in a colour of its
    own, labelled with its id, why it stopped and what became of its network, its last point marked by that
    (● handed on, ✖ dropped, ■ replaced). Both panels share the interactions axis, the threshold and the
    curriculum's end."""
    from matplotlib.figure import Figure  # no pyplot: no global figure state, no backend to choose

    sources = [task for task in results.tasks if not task.is_target]
    if sources:
        fig = Figure(figsize=(9, 6.5))
        top, ax = fig.subplots(2, 1, sharex=True, height_ratios=(1, 1.3))
        panels = (top, ax)
    else:
        fig = Figure(figsize=(8, 4.5))
        ax = fig.subplots()
        top, panels = None, (ax,)
    threshold = results.threshold
    for task in results.tasks:
        curve = outcomes[task.vertex_id].result.curve
        xs = [task.offset + p.interactions for p in curve]
        ys = [p.success for p in curve]
        if task.is_target:
            ax.plot(xs, ys, color="C0", linewidth=2, label=f"target ({results.plan.kind})")
            continue
        marker, fate = HANDOFF_MARKERS.get(task.handoff or "", ("", "not handed on"))
        colour = SOURCE_COLOURS[sources.index(task) % len(SOURCE_COLOURS)]
        top.plot(
            xs,
            ys,
            color=colour,
            linewidth=1.2,
            marker=marker or None,
            markevery=[len(xs) - 1] if xs else None,
            markersize=7,
            label=f"{task.vertex_id}: {task.stop_reason}, {fate}",
        )
    for panel in panels:
        if results.curriculum_interactions:
            ends = results.curriculum_interactions
            panel.axvline(ends, color="0.3", linestyle=":", label="curriculum ends")
        if threshold.metric == "success":
            panel.axhline(threshold.value, color="C3", linestyle="--", label=f"threshold {threshold.value}")
        panel.set_ylim(-0.02, 1.02)
    ylabel = f"success rate (last {threshold.window} episodes)"
    ax.set_xlabel("interactions (curriculum included)")
    ax.set_ylabel(ylabel)
    ax.legend(loc="lower right")
    if top is not None:
        top.set_ylabel("source tasks")
        top.set_title(f"{results.plan.task_name}: {ylabel}, source tasks above, the target below")
        top.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", title="stopped, network")
    else:
        ax.set_title(results.plan.task_name)
    fig.tight_layout()
    return fig


def plot_learning_curve(path: Path, results: Results, outcomes: dict[str, TaskOutcome]) -> None:
    """`learning_curve_figure` written to `path` as a PNG."""
    buf = io.BytesIO()
    learning_curve_figure(results, outcomes).savefig(buf, format="png", dpi=100)
    atomic_write_bytes(path, buf.getvalue())


def write_all(
    out_dir: Path, results: Results, order: tuple[tuple[str, ...], ...], outcomes: dict[str, TaskOutcome]
) -> None:
    # strict JSON: a NaN or infinity in the results is a bug, raised (ValueError) before anything is written
    text = results_text(results)
    atomic_write_text(out_dir / "curves.csv", curves_csv(order, outcomes))
    plot_learning_curve(out_dir / "learning_curve.png", results, outcomes)
    atomic_write_text(out_dir / "results.json", text)


def summary_table(results: Results) -> Table:
    table = Table(title=f"{results.plan.task_name} — {results.plan.kind}, seed {results.run.seed}")
    for name, justify in (
        ("task", "left"),
        ("stage", "right"),
        ("interactions", "right"),
        ("episodes", "right"),
        ("success", "right"),
        ("stop", "center"),
        ("start", "center"),
        ("handed on", "center"),
        ("time (s)", "right"),
    ):
        table.add_column(name, justify=justify)  # type: ignore[arg-type]
    for t in results.tasks:
        distil = f" ({t.distill_wall_time_s:.1f} s)" if t.init == "distilled" else ""
        table.add_row(
            t.vertex_id,
            str(t.stage),
            f"{t.interactions:,}",
            f"{t.episodes:,}",
            f"{t.final_success:.2f}",
            t.stop_reason,
            f"{t.init}{distil}",
            t.handoff or "—",
            f"{t.wall_time_s:.1f}",
        )
    target = results.target
    verdict = "censored at" if target.censored else "reached at"
    table.caption = (
        f"time-to-threshold: {verdict} {target.time_to_threshold:,} interactions "
        f"(curriculum {results.curriculum_interactions:,})"
    )
    if results.repairs:
        table.caption += "\n" + "\n".join(repair_line(r) for r in results.repairs)
    return table


def repair_line(r: RepairRecord) -> str:
    """One repair in words, for the summary."""
    head = f"repair {r.vertex_id} #{r.attempt} ({r.reason}): "
    if r.kind is None:
        return head + f"no easier task in the plan; {r.vertex_id} handed on as it is"
    if r.replacement is None:
        return head + f"{r.kind} not trained; {r.vertex_id} handed on as it is"
    task = ", ".join(f"{k}={v:g}" for k, v in r.initial)
    learned = "reached" if r.replacement_reached else "missed"
    retry = ""
    if r.retry is not None:
        retry = f", retry {r.retry} {'reached' if r.retry_reached else 'missed'} its threshold"
    return head + f"{r.kind} {r.replacement} ({task}) {learned} its threshold{retry}; handed on {r.handed_on}"


UNBOUNDED = 100_000  # columns: wider than any table, for measuring one's natural width


def print_summary(table: Table, file: IO[str] | None = None) -> None:
    """Print the summary table to `file` (default stdout). Where that is not a terminal (a log file, CI),
    rich would fit it to 80 columns and cut headers and cells to "…": there it gets its natural width."""
    console = Console(file=file)
    if not console.is_terminal:
        natural = Measurement.get(console, console.options.update_width(UNBOUNDED), table).maximum
        console = Console(file=file, width=max(console.width, natural))
    console.print(table)
