"""The executor: resume from checkpoints matches an uninterrupted run, distilled networks included."""

from __future__ import annotations

import dataclasses

import pytest
import torch

import runtime.backends
from runtime.checkpoints import checkpoint_path
from runtime.dqn import DQNConfig
from runtime.executor import RunSettings, execute
from runtime.manifest import MANIFEST
from runtime.train import train_task
from tests.runtime.compiled import compiled_plan

TINY = DQNConfig(learning_starts=200, batch_size=32, hidden=(16, 16), num_envs=8)


@pytest.mark.parametrize("config", [TINY, dataclasses.replace(TINY, n_step=3)], ids=["1-step", "3-step"])
def test_resume_skips_finished_tasks_and_matches_an_uninterrupted_run(tmp_path, monkeypatch, config):
    plan = compiled_plan("tree_and_rock")
    settings = RunSettings(budget=3_000, seed=1, workers=1)
    full = execute(plan, tmp_path / "full", settings, config)
    first = full.order[0][0]
    assert execute(plan, tmp_path / "full", settings, config).resumed == ()  # no resume: checkpoints ignored
    # a partial run: only the first task is finished (its checkpoint is what the crash left behind)
    partial_dir = tmp_path / "partial"
    partial_dir.mkdir()
    path = checkpoint_path(tmp_path / "full", first)
    checkpoint_path(partial_dir, first).parent.mkdir(parents=True)
    checkpoint_path(partial_dir, first).write_bytes(path.read_bytes())
    _copy_manifest(tmp_path / "full", partial_dir)  # with the digests of the checkpoints written
    trained: list[str] = []

    def recording_train_task(job, progress=None):
        trained.append(job.spec.vertex_id)
        return train_task(job, progress)

    monkeypatch.setattr(runtime.backends, "train_task", recording_train_task)
    resumed = execute(plan, partial_dir, settings, config, resume=True)
    assert resumed.resumed == (first,)
    assert first not in trained and len(trained) == len(full.outcomes) - 1
    for vid, outcome in full.outcomes.items():
        assert resumed.outcomes[vid].result.numbers() == outcome.result.numbers()


def _copy_manifest(src, dst) -> None:
    (dst / MANIFEST).write_bytes((src / MANIFEST).read_bytes())


def test_resume_gives_the_same_distilled_networks(tmp_path, monkeypatch):
    plan = compiled_plan("tree_and_rock")  # n1, n2 -> n3 -> target
    config = dataclasses.replace(TINY, drop_failed_sources=False, distill_steps=20)
    settings = RunSettings(budget=3_000, seed=1, workers=1)
    full = execute(plan, tmp_path / "full", settings, config)
    assert full.outcomes["n3"].result.init == "distilled"
    partial = tmp_path / "partial"
    for vid in ("n1", "n2"):  # the first stage finished before the crash
        checkpoint_path(partial, vid).parent.mkdir(parents=True, exist_ok=True)
        checkpoint_path(partial, vid).write_bytes(checkpoint_path(tmp_path / "full", vid).read_bytes())
    _copy_manifest(tmp_path / "full", partial)
    resumed = execute(plan, partial, settings, config, resume=True)
    assert resumed.resumed == ("n1", "n2")
    for vid, outcome in full.outcomes.items():
        assert resumed.outcomes[vid].result.numbers() == outcome.result.numbers()
        for key, value in outcome.network["weights"].items():
            assert torch.equal(resumed.outcomes[vid].network["weights"][key], value), (vid, key)
