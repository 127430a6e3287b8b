"""Every pair of methods of each task of an `agcl bench` directory: KM medians, their ratio and the log-rank
p, read from the run files (DIR/runs/<task>/<method>/seed-<s>/result.json), several directories pooled per
task.

`agcl bench` compares the best AGCL variant with the best other method; this prints every pair, for the
tables of docs/RESULTS.md. Usage: `python bench/pairwise.py DIR [DIR ...]`.
"""

from __future__ import annotations

import argparse
import itertools
import json
from pathlib import Path

from agcl.bench.report import ratio_text
from agcl.bench.survival import kaplan_meier, logrank, median_ratio


def load(dirs: list[Path]) -> dict[str, dict[str, list[tuple[int, bool]]]]:
    """task → label → [(time to threshold, censored)], a label being the method, with the directory's name
    after it when several directories are given."""
    out: dict[str, dict[str, list[tuple[int, bool]]]] = {}
    for d in dirs:
        for path in sorted(d.glob("runs/*/*/seed-*/result.json")):
            doc = json.loads(path.read_text())
            r = doc["result"]
            label = doc["method"] + (f" ({d.name})" if len(dirs) > 1 else "")
            out.setdefault(doc["task"], {}).setdefault(label, []).append(
                (r["time_to_threshold"], not r["reached"])
            )
    return out


HEADER = ("A", "B", "A: KM median (reached)", "B: KM median (reached)", "B's median / A's [CI]", "log-rank p")


def fmt(x: float | None) -> str:
    return "not reached" if x is None else f"{x:,.0f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dirs", nargs="+", type=Path)
    args = ap.parse_args()
    for task, methods in load(args.dirs).items():
        print(f"## {task}\n")
        print("| " + " | ".join(HEADER) + " |")
        print("|---|---|---|---|---|---|")
        for a, b in itertools.combinations(methods, 2):
            (ta, ca), (tb, cb) = zip(*methods[a], strict=True), zip(*methods[b], strict=True)
            ka, kb = kaplan_meier(ta, ca), kaplan_meier(tb, cb)
            p = logrank(ta, ca, tb, cb).p
            cells = [a, b, f"{fmt(ka.median)} ({ka.events}/{ka.n})", f"{fmt(kb.median)} ({kb.events}/{kb.n})"]
            cells.append(ratio_text(median_ratio(ka, kb, max(ta), max(tb))))
            print("| " + " | ".join([*cells, "undefined" if p is None else f"{p:.3g}"]) + " |")
        print()


if __name__ == "__main__":
    main()
