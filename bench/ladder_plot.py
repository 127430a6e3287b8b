"""Interactions to threshold against the rung of the difficulty ladder, one line per method (log scale).

    .venv/bin/python bench/ladder_plot.py DIR/results.json [DIR2 ...] -o docs/results/ladder.png

Reads the `results.json` that `agcl bench scaling` writes (several files are merged, e.g. the reports of
rungs run with different seeds), or a benchmark directory itself: then every run's own
`runs/TASK/METHOD/seed-N/result.json` (runs an older plan key no longer lets the bench report again).
Each point is the median over the seeds of a (rung, method); a rung where some runs were censored is drawn
hollow, since its median is then a lower bound. The rung is the task name's
world side (`pogo_20` → 20), or the one `--side TASK=N` gives it (`--side pogo_stick=12` for the gridworld
experiment, the same task as the 12×12 rung); other tasks are left out.
"""

from __future__ import annotations

import argparse
import json
import re
import statistics
import sys
from collections import defaultdict
from pathlib import Path


def points(docs: list[dict], sides: dict[str, int]) -> dict[str, list[tuple[int, float, bool, int]]]:
    """method → sorted (side, median interactions, any censored, seeds)."""
    runs: dict[tuple[str, int], list[dict]] = defaultdict(list)
    for doc in docs:
        for run in doc["runs"]:
            found = re.search(r"(\d+)$", run["task"])
            side = sides.get(run["task"], int(found.group(1)) if found else None)
            if side is not None:
                runs[(run["method"], side)].append(run)
    out: dict[str, list[tuple[int, float, bool, int]]] = defaultdict(list)
    for (method, side), rs in sorted(runs.items()):
        median = statistics.median(r["time_to_threshold"] for r in rs)
        out[method].append((side, median, any(r["censored"] for r in rs), len(rs)))
    return out


def _report(path: Path) -> dict:
    """A bench report, or the one its directory's per-run files make (censored: not reached)."""
    if not path.is_dir():
        return json.loads(path.read_text())
    runs = []
    for file in sorted(path.glob("runs/*/*/seed-*/result.json")):
        job = json.loads(file.read_text())
        result = job["result"]
        runs.append({**{k: result[k] for k in ("method", "time_to_threshold")}, "task": job["task"]})
        runs[-1]["censored"] = not result["reached"]
    return {"runs": runs}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path, nargs="+")
    parser.add_argument("-o", "--out", type=Path, required=True)
    parser.add_argument("--side", action="append", default=[], metavar="TASK=N", help="a task's world side")
    parser.add_argument("--methods", help="comma-separated methods to draw (default: all)")
    args = parser.parse_args(argv)
    sides = {task: int(n) for task, n in (item.split("=", 1) for item in args.side)}
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = points([_report(p) for p in args.results], sides)
    if args.methods:
        data = {m: pts for m, pts in data.items() if m in args.methods.split(",")}
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for i, (method, pts) in enumerate(sorted(data.items())):
        colour = f"C{i}"
        ax.plot([p[0] for p in pts], [p[1] for p in pts], color=colour, label=method)
        for side, median, censored, seeds in pts:
            ax.scatter(side, median, color=colour, facecolors="none" if censored else colour, zorder=3)
            ax.annotate(f"{seeds}", (side, median), textcoords="offset points", xytext=(4, 4), fontsize=7)
            bound = " (≥, censored runs)" if censored else ""
            print(f"{method:>14} side {side:>3}: median {median:>12,.0f}{bound} over {seeds} seeds")
    ax.set_yscale("log")
    ax.set_xlabel("world side (cells)")
    ax.set_ylabel("median interactions to threshold (sources included)")
    ax.set_title("difficulty ladder (hollow: some runs censored, a lower bound; label: seeds)")
    ax.legend()
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=100)
    return 0


if __name__ == "__main__":
    sys.exit(main())
