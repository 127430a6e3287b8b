"""bench/event_rates.py: a kept network's event counts in other worlds, the same for the same arguments."""

from __future__ import annotations

import pytest

from bench.event_rates import main, world
from bench.exploration_pilot import pilot
from runtime.schedule import task_specs
from tests.runtime.compiled import compiled_plan, write_plan

SMALL = {"hidden": "16,16", "num_envs": 4, "learning_starts": 100, "batch_size": 16}


def test_world_sets_one_parameter_or_a_whole_class():
    spec = task_specs(compiled_plan("panda"))["n2"]
    moved = dict(world(spec, "world_size=40,objects.count=2").initial)
    assert moved["objects.count"] == 2.0
    assert all(moved[f"world_size.{side}"] == 40.0 for side in ("length", "width", "height"))
    with pytest.raises(SystemExit, match="no parameter 'trees'"):
        world(spec, "trees=1")


def test_the_counts_are_printed_per_world_and_repeat(tmp_path, capsys):
    plan = write_plan("panda", tmp_path / "plan.json")
    pilot(plan, "n1", 400, 0, SMALL, {}, out=tmp_path / "run")
    args = [str(plan), "--checkpoint", str(tmp_path / "run" / "checkpoints" / "n1.pt"), "--task", "n1"]
    args += ["--event", "reach", "--world", "world_size=20,objects.count=1", "--world", "world_size=30"]
    args += ["--episodes", "16"]
    main(args)
    first = capsys.readouterr().out
    main(args)
    assert capsys.readouterr().out == first
    lines = first.splitlines()[1:]
    assert len(lines) == 2 and all("episodes   16" in line and "with reach" in line for line in lines)
