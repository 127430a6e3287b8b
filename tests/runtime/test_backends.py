"""The executor's backend: a killed worker process interrupts the run."""

from __future__ import annotations

import os
import signal
import threading
import time

import pytest

from agcl_dsl.plan import PlanThreshold
from runtime.backends import TaskBackend
from runtime.dqn import DQNConfig
from runtime.pool import LocalPool
from runtime.schedule import stages, task_seed, task_specs
from runtime.train import TaskJob
from runtime.workers import RunInterrupted
from tests.runtime.compiled import compiled_plan

TINY = DQNConfig(learning_starts=200, batch_size=32, hidden=(16, 16), num_envs=8)


def test_a_killed_worker_process_interrupts_the_run():
    plan = compiled_plan("tree_and_rock")
    specs = task_specs(plan)
    never = PlanThreshold("success", 2.0, 40)  # unreachable: the jobs run until they are killed
    jobs = [
        TaskJob(specs[vid], TINY, never, 10_000_000, task_seed(0, vid), None) for vid in stages(plan)[0][:2]
    ]
    assert len(jobs) == 2

    pool = LocalPool(2)

    def kill_a_worker() -> None:
        deadline = time.monotonic() + 60
        while pool._pool is None or not pool._pool._processes:
            if time.monotonic() > deadline:
                return
            time.sleep(0.05)
        time.sleep(1.0)
        os.kill(next(iter(pool._pool._processes)), signal.SIGKILL)

    with TaskBackend(pool) as backend:
        killer = threading.Thread(target=kill_a_worker)
        killer.start()
        with pytest.raises(RunInterrupted, match="worker process died"):
            list(backend.run(jobs, lambda *_: None))
        killer.join()
