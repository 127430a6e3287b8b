"""Whole-process `agclc compile` time for every shipped example, optionally side by side with another commit.

Each run is a fresh interpreter, `python -m solver.cli compile EXAMPLE -o PLAN` (what the `agclc` script
runs), timed from spawn to exit, so imports count. With `--baseline COMMIT` that commit is checked out in a
temporary directory (`git archive`) and run the same way on the same example files (this tree's), alternating
A B A B; the plans of the two sides are compared (equal, or the plan fields that differ). Medians of
`--repeats` runs; the load average is printed before and after, since the machine is shared.

    PYTHONPATH=$PWD .venv/bin/python bench/compile_times.py --repeats 5 --baseline 0f08636
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def examples() -> list[Path]:
    return sorted(ROOT.glob("examples/*.agcl")) + sorted(ROOT.glob("examples/ladder/*.agcl"))


class CompileFailed(Exception):
    """The compile exited non-zero (e.g. an older baseline that does not know a newer example's setting)."""


def run_once(tree: Path, example: Path, plan: Path) -> float:
    """Seconds from spawn to exit of one `compile` in a fresh interpreter rooted at `tree`."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    cmd = [sys.executable, "-m", "solver.cli", "compile", str(example), "-o", str(plan)]
    start = time.perf_counter()
    done = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        first = next((line for line in done.stderr.splitlines() if "error[" in line), done.stderr.strip())
        raise CompileFailed(f"exit {done.returncode}: {first.split('error', 1)[-1]}")
    return elapsed


def plan_difference(a: Path, b: Path) -> str:
    """'same', or the dotted plan fields whose values differ."""
    if a.read_bytes() == b.read_bytes():
        return "same"
    out: list[str] = []

    def walk(x, y, where: str) -> None:
        if isinstance(x, dict) and isinstance(y, dict) and x.keys() == y.keys():
            for k in x:
                walk(x[k], y[k], f"{where}.{k}" if where else k)
        elif x != y:
            out.append(where or "(whole plan)")

    walk(json.loads(a.read_text()), json.loads(b.read_text()), "")
    return "differs: " + ", ".join(out) if out else "same content (formatting differs)"


def checkout(commit: str, into: Path) -> Path:
    """The commit's files in a temporary directory (`git archive`: no worktree is registered)."""
    path = into / "baseline"
    path.mkdir()
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", commit], check=True, capture_output=True)
    subprocess.run(["tar", "-x", "-C", str(path)], input=archive.stdout, check=True)
    return path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--baseline", help="a git commit to time side by side (A B A B)")
    ap.add_argument("--only", nargs="*", help="example file names (stems) to time; default all")
    args = ap.parse_args(argv)
    chosen = [e for e in examples() if not args.only or e.stem in args.only]
    head = subprocess.run(
        ["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True, text=True
    )
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"this tree: {ROOT} (HEAD {head.stdout.strip()}, uncommitted changes included)")
    with tempfile.TemporaryDirectory() as tmp:
        tmpdir = Path(tmp)
        trees = {"this": ROOT}
        if args.baseline:
            trees["baseline"] = checkout(args.baseline, tmpdir)
            print(f"baseline: {args.baseline}")
        cols = "".join(f"{name + ' median':>17}{'min':>8}{'max':>8}" for name in trees)
        extra = f"{'speed-up':>10}  plan" if args.baseline else ""
        print(f"{'example':<28}{cols}{extra}")
        for example in chosen:
            times: dict[str, list[float]] = {name: [] for name in trees}
            plans = {name: tmpdir / f"{name}.json" for name in trees}
            failed: dict[str, str] = {}
            for _ in range(args.repeats):
                for name, tree in trees.items():  # A B A B
                    if name in failed:
                        continue
                    try:
                        times[name].append(run_once(tree, example, plans[name]))
                    except CompileFailed as e:
                        if name == "this":
                            raise SystemExit(f"{tree}: compile {example.name} failed ({e})") from None
                        failed[name] = str(e)
            row = f"{str(example.relative_to(ROOT / 'examples')):<28}"
            for name in trees:
                t = times[name]
                cell = f"{statistics.median(t):>15.2f} s{min(t):>8.2f}{max(t):>8.2f}" if t else ""
                row += cell or f"{'—':>17}{'':>16}"
            if "baseline" in failed:
                row += f"{'—':>10}  the baseline cannot compile it ({failed['baseline']})"
            elif args.baseline:
                ratio = statistics.median(times["baseline"]) / statistics.median(times["this"])
                row += f"{ratio:>9.1f}×  {plan_difference(plans['baseline'], plans['this'])}"
            print(row, flush=True)
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
