"""Two `agcl bench` output folders of the same experiment side by side: CPU s per cell, and whether every run
gave the same numbers (its run file's `result` without its wall and CPU times).

    .venv/bin/python bench/compare_runs.py DIR_A DIR_B [--labels A,B]

Made for `--batch-seeds 1` against `--batch-seeds K` (docs/BENCHMARKS.md, "`agcl bench --batch-seeds`");
exits 1 when some run differs or is missing from DIR_B.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

TIMES = ("wall_time_s", "cpu_time_s")


def untimed(doc: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in doc["result"].items() if k not in TIMES}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("a", type=Path)
    parser.add_argument("b", type=Path)
    parser.add_argument("--labels", default="--batch-seeds 1,--batch-seeds 8")
    args = parser.parse_args(argv)
    label_a, label_b = args.labels.split(",")
    ra, rb = (json.loads((d / "results.json").read_text()) for d in (args.a, args.b))
    for s in ra["summary"]:
        t = next(x for x in rb["summary"] if (x["task"], x["method"]) == (s["task"], s["method"]))
        cpu_a, cpu_b = s["cell_cpu_time_s"], t["cell_cpu_time_s"]
        print(
            f"cell {s['task']}/{s['method']}: CPU s {cpu_a:.1f} ({label_a}) vs {cpu_b:.1f} ({label_b}), "
            f"ratio {cpu_a / cpu_b:.2f}x"
        )
    same = total = 0
    for path in sorted(args.a.glob("runs/*/*/seed-*/result.json")):
        rel = path.relative_to(args.a)
        other = args.b / rel
        total += 1
        if not other.exists():
            print(f"{rel.parent}: missing from {args.b}")
            continue
        x, y = json.loads(path.read_text()), json.loads(other.read_text())
        ok = untimed(x) == untimed(y)
        same += ok
        print(
            f"{rel.parent}: target_interactions {x['result']['target_interactions']} vs "
            f"{y['result']['target_interactions']}, time_to_threshold {x['result']['time_to_threshold']} vs "
            f"{y['result']['time_to_threshold']}, result {'identical' if ok else 'DIFFERENT'}; "
            f"batched updates {y.get('lockstep', {}).get('batched_updates')}"
        )
    print(f"run results identical apart from wall/CPU times: {same} of {total}")
    return 0 if same == total else 1


if __name__ == "__main__":
    sys.exit(main())
