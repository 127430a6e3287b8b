"""`agcl bench`'s progress on the terminal (rich): a count of finished runs, and one bar per running job
(its interactions so far against its budget, the task it is on and that task's rolling success)."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any


class BenchDisplay:
    def __init__(self, progress: Any, budgets: dict[tuple[str, str, int], int]):
        self.progress = progress
        self.budgets = budgets
        self.overall: Any = None
        self.bars: dict[tuple[str, str, int], Any] = {}
        self.spent: dict[tuple[str, str, int], dict[str, int]] = {}

    def begin(self, total: int, done: int) -> None:
        info = f"{done} already done" if done else ""
        self.overall = self.progress.add_task("finished runs", total=total, completed=done, info=info)

    def message(self, message: tuple[Any, str | None, int, float]) -> None:
        key, task_id, interactions, success = message
        if key not in self.bars:
            name = f"{key[0]} {key[1]} seed {key[2]}"
            self.bars[key] = self.progress.add_task(name, total=max(1, self.budgets.get(key, 1)), info="")
            self.spent[key] = {}
        if task_id is None:  # the job has just begun
            return
        self.spent[key][task_id] = interactions
        self.progress.update(
            self.bars[key], completed=sum(self.spent[key].values()), info=f"{task_id} success {success:.2f}"
        )

    def finish(self, key: tuple[str, str, int]) -> None:
        if key in self.bars:
            self.progress.remove_task(self.bars.pop(key))
        if self.overall is not None:
            self.progress.advance(self.overall)


@contextlib.contextmanager
def bench_display(console: Any, budgets: dict[tuple[str, str, int], int]) -> Iterator[BenchDisplay]:
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    columns = (
        TextColumn("{task.description:>32}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[info]}"),
        TimeElapsedColumn(),
    )
    with Progress(*columns, console=console) as progress:
        yield BenchDisplay(progress, budgets)
