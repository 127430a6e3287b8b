"""Batched learners across seeds: K independent DQN learners updated in one call, against K single updates.

    .venv/bin/python bench/batched_update.py [--repeats 7] [--updates 768] [--ks 1,2,4,8,16,32]
                                             [--batches 128,64,32] [--check-only]

`runtime.batched.batched_update` (the runtime's one implementation, which `agcl bench --batch-seeds`
trains with) is `runtime.dqn.TDLearner.update` (Double-DQN targets, mean Huber loss, the Linear/ReLU
backward written out, gradient-norm clipping, one Adam step) for K learners whose parameters are stacked
over a leading K dimension: each learner has its own online and target network, its own batch of
transitions, its own gradient norm and clip, its own Adam moments and step count; the matmuls are
`torch.baddbmm` / `torch.bmm` over K. Nothing is shared between learners but the kernel calls.

At each batch size the script first checks it: K = 4, one batched update against 4 `TDLearner.update`
calls on the same inputs (learners at different Adam step counts, half of them clipped in each update, 6
steps with a target sync; the largest |difference| of parameters, target and Adam moments, and whether they
are bitwise equal), then whether learner 0's result depends on the learners batched with it (learner 0
alone at K = 1 against inside K = 8 and the largest K: bitwise equal or not). Then it times µs per
learner-update of the batched update at each K against the project's single `TDLearner.update`, at the
shipped network (the `dqn` defaults: hidden 64, 64; the crafting product env's observation of 42 floats and
its 5 actions) and each batch size: each timing is `--updates` learner-updates (the single learner takes
that many updates, the batched one that many / K batched ones), single and batched alternate A B A B, and
the table gives the medians over `--repeats` pairs of wall and of process CPU time, with the median of the
pair-by-pair speed-ups. Sampling from the replay buffer is outside the timing for both (the inputs are
drawn beforehand, a pool of 4 cycled). One torch thread, the project's pinned kernels (`import runtime`
before torch, then `runtime.kernels.configure()`). About 2.5 minutes on a loaded 2-core machine.
"""

from __future__ import annotations

import argparse
import copy
import datetime
import os
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import runtime  # noqa: E402, F401, I001  (first: it pins the numeric kernels before torch is imported)
from runtime import kernels  # noqa: E402

import torch  # noqa: E402

from runtime.batched import StackedBatch, StackedLearners, batched_update  # noqa: E402
from runtime.dqn import Batch, DQNConfig, TDLearner, mlp  # noqa: E402

OBS_SIZE = 42  # the crafting gridworld × DFA product observation (runtime.train.make_product_env)
NUM_ACTIONS = 5  # its actions
DEFAULTS = DQNConfig()


# --- inputs -------------------------------------------------------------------------------------------


def make_learner(seed: int, hidden: tuple[int, ...], config: DQNConfig) -> TDLearner:
    torch.manual_seed(seed)
    online, target = mlp(OBS_SIZE, hidden, NUM_ACTIONS), mlp(OBS_SIZE, hidden, NUM_ACTIONS)
    return TDLearner(online, target, config)


def make_batch(n: int, seed: int, reward_scale: float = 1.0) -> Batch:
    """Transitions shaped like the gridworld's (0/1 features, a few terminal), rewards N(0, reward_scale²)."""
    g = torch.Generator().manual_seed(seed)
    return Batch(
        states=(torch.rand(2 * n, OBS_SIZE, generator=g) < 0.2).float(),
        action=torch.randint(0, NUM_ACTIONS, (n,), generator=g),
        reward=torch.randn(n, generator=g) * reward_scale,
        terminated=(torch.rand(n, generator=g) < 0.05).float(),
    )


def learner_rows(learner: TDLearner) -> tuple[torch.Tensor, ...]:
    return (learner.online.flat, learner.target.flat, learner.exp_avg, learner.exp_avg_sq)


def stacked_row(stacked: StackedLearners, k: int) -> tuple[torch.Tensor, ...]:
    return (stacked.online[k], stacked.target[k], stacked.exp_avg[k], stacked.exp_avg_sq[k])


def compare(a: Sequence[torch.Tensor], b: Sequence[torch.Tensor]) -> tuple[float, bool]:
    """Largest |a − b| over the paired tensors, and whether every pair is bitwise equal."""
    diff = max(float((x - y).abs().max()) for x, y in zip(a, b, strict=True))
    bitwise = all(torch.equal(x, y) for x, y in zip(a, b, strict=True))
    return diff, bitwise


@dataclass(frozen=True)
class CheckResult:
    max_abs_diff: float
    bitwise: bool
    steps: int
    clipped: int  # learner-updates of the batched learners whose gradient norm was clipped
    learner_updates: int


# max_grad_norm between the gradient norms of the two reward scales below (~0.06-0.09 against ~0.10-0.17 at
# the shipped network), so that in one batched update some learners are clipped and the others are not
CHECK_CONFIG = DQNConfig(max_grad_norm=0.095)
SMALL, LARGE = 0.1, 50.0  # reward scales of the even and odd learners (LARGE: Huber's linear part)


def check_against_single(
    k: int = 4,
    steps: int = 6,
    batch_size: int = 128,
    hidden: tuple[int, ...] = DEFAULTS.hidden,
    config: DQNConfig = CHECK_CONFIG,
    sync_every: int = 3,
) -> CheckResult:
    """K learners (different networks; learner j has already taken j updates, so their Adam step counts
    differ; odd learners get large rewards, so that their gradient norms are clipped and the even ones'
    are not) updated `steps` times by `TDLearner.update` one by one and by `batched_update` together, on the
    same batches, with a target sync every `sync_every` steps; parameters, target and both Adam moments
    are compared after every step."""
    singles = [make_learner(100 + j, hidden, config) for j in range(k)]
    for j, learner in enumerate(singles):
        for s in range(j):
            learner.update(make_batch(batch_size, 10_000 + 100 * j + s, SMALL))
    copies = [copy.deepcopy(lr) for lr in singles]
    stacked = StackedLearners(singles)  # the originals' state moves into the stack
    singles = copies
    worst, bitwise, clipped = 0.0, True, 0
    for step in range(steps):
        batches = [make_batch(batch_size, 1000 * step + j, LARGE if j % 2 else SMALL) for j in range(k)]
        for learner, b in zip(singles, batches, strict=True):
            learner.update(b)
        clipped += int((batched_update(stacked, StackedBatch.stack(batches)) > config.max_grad_norm).sum())
        if (step + 1) % sync_every == 0:
            for learner in singles:
                learner.sync_target()
            stacked.sync_target()
        for j, learner in enumerate(singles):
            diff, same = compare(learner_rows(learner), stacked_row(stacked, j))
            worst, bitwise = max(worst, diff), bitwise and same
    assert stacked.steps == [lr.steps for lr in singles]
    return CheckResult(worst, bitwise, steps, clipped, k * steps)


def check_independence(
    k: int = 8,
    steps: int = 6,
    batch_size: int = 128,
    hidden: tuple[int, ...] = DEFAULTS.hidden,
    config: DQNConfig = CHECK_CONFIG,
) -> CheckResult:
    """Learner 0 batched alone (K = 1) against learner 0 batched with k − 1 other learners (other networks,
    other batches, half of them clipped): its parameters, target and moments after each step."""
    alone = StackedLearners([make_learner(200, hidden, config)])
    together = StackedLearners([make_learner(200 + j, hidden, config) for j in range(k)])
    worst, bitwise, clipped = 0.0, True, 0
    for step in range(steps):
        mine = make_batch(batch_size, 5000 + step, SMALL)
        theirs = [
            make_batch(batch_size, 7000 + 100 * step + j, LARGE if j % 2 else SMALL) for j in range(1, k)
        ]
        batched_update(alone, StackedBatch.stack([mine]))
        clipped += int(
            (batched_update(together, StackedBatch.stack([mine, *theirs])) > config.max_grad_norm).sum()
        )
        diff, same = compare(stacked_row(alone, 0), stacked_row(together, 0))
        worst, bitwise = max(worst, diff), bitwise and same
    return CheckResult(worst, bitwise, steps, clipped, k * steps)


# --- timing -------------------------------------------------------------------------------------------

POOL = 4  # distinct input batches cycled through in a timing


@dataclass(frozen=True)
class Timing:
    wall_us: float  # per learner-update
    cpu_us: float  # this process's CPU time per learner-update


def _timed(run: Callable[[int], None], calls: int, learner_updates: int) -> Timing:
    wall, cpu = time.perf_counter(), time.process_time()
    for i in range(calls):
        run(i)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    return Timing(wall / learner_updates * 1e6, cpu / learner_updates * 1e6)


def time_single(batch_size: int, updates: int, hidden: tuple[int, ...]) -> Timing:
    """Per update of one `TDLearner`, `updates` updates."""
    learner = make_learner(0, hidden, DEFAULTS)
    batches = [make_batch(batch_size, i) for i in range(POOL)]
    learner.update(batches[0])  # warm
    return _timed(lambda i: learner.update(batches[i % POOL]), updates, updates)


def time_batched(k: int, batch_size: int, updates: int, hidden: tuple[int, ...]) -> Timing:
    """Per learner-update of `batched_update` on K learners, updates // K batched updates."""
    stacked = StackedLearners([make_learner(j, hidden, DEFAULTS) for j in range(k)])
    batches = [
        StackedBatch.stack([make_batch(batch_size, 100 * i + j) for j in range(k)]) for i in range(POOL)
    ]
    batched_update(stacked, batches[0])  # warm
    calls = max(1, updates // k)
    return _timed(lambda i: batched_update(stacked, batches[i % POOL]), calls, calls * k)


def commit() -> str:
    try:
        out = subprocess.run(
            ["git", "-C", str(Path(__file__).resolve().parent), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--updates", type=int, default=768, help="learner-updates per timing")
    parser.add_argument("--ks", default="1,2,4,8,16,32")
    parser.add_argument("--batches", default=f"{DEFAULTS.batch_size},64,32")
    parser.add_argument("--check-only", action="store_true")
    args = parser.parse_args(argv)
    kernels.configure()
    hidden = DEFAULTS.hidden
    ks = [int(v) for v in args.ks.split(",")]
    sizes = [int(v) for v in args.batches.split(",")]
    state = kernels.state()
    print(
        f"{datetime.date.today()} commit {commit()}; torch {torch.__version__}, {torch.get_num_threads()} "
        f"thread, kernels {state.mode} (pinned {state.pinned}, {state.torch_cpu_capability}); "
        f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}"
    )
    print(f"network {OBS_SIZE} -> {' -> '.join(map(str, hidden))} -> {NUM_ACTIONS}")
    big = max(8, *ks)
    for n in sizes:
        checks = [("K=4 batched vs 4 TDLearner.update", check_against_single(batch_size=n))]
        checks += [
            (f"learner 0 alone (K=1) vs inside K={k}", check_independence(k, batch_size=n)) for k in (8, big)
        ]
        for what, result in checks:
            r = result
            print(
                f"check batch {n}, {what}, {r.steps} steps ({r.clipped} of {r.learner_updates} "
                f"learner-updates clipped): max |diff| {r.max_abs_diff:.3g}, bitwise equal: {r.bitwise}"
            )
    if args.check_only:
        return 0
    print(
        f"µs per learner-update ({args.updates} per timing; single (A) and batched (B) alternating A B A B; "
        f"medians of {args.repeats} pairs; speed-up = single / batched, the median of the pairs' ratios)"
    )
    print(
        f"{'batch':>5} {'K':>3} | {'single':>7} {'batched':>7} {'speed-up':>8} {'(min-max)':>11} | "
        f"{'single':>7} {'batched':>7} {'speed-up':>8}"
    )
    print(f"{'':>9} | {'wall µs':>36} | {'CPU µs':>24}")
    for n in sizes:
        for k in ks:
            a, b = [], []
            for _ in range(args.repeats):
                a.append(time_single(n, args.updates, hidden))
                b.append(time_batched(k, n, args.updates, hidden))
            wall = [x.wall_us / y.wall_us for x, y in zip(a, b, strict=True)]
            cpu = [x.cpu_us / y.cpu_us for x, y in zip(a, b, strict=True)]
            med = statistics.median
            print(
                f"{n:>5} {k:>3} | {med(t.wall_us for t in a):>7.1f} {med(t.wall_us for t in b):>7.1f} "
                f"{med(wall):>7.2f}x {f'({min(wall):.2f}-{max(wall):.2f})':>11} | "
                f"{med(t.cpu_us for t in a):>7.1f} {med(t.cpu_us for t in b):>7.1f} {med(cpu):>7.2f}x",
                flush=True,
            )
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
