"""`agcl render` and `runtime.render`: one greedy episode of a trained task drawn as a GIF or a PNG strip, for
the gridworld and a PyBullet world, and every bad input a clear error (exit 2, no traceback)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from agcl.cli import main
from runtime.render import SIZE, draw_grid, write_images
from tests.runtime.compiled import write_plan_with_options

OPTIONS = {"learning_starts": 100, "batch_size": 16, "hidden": "16,16", "num_envs": 4}


@pytest.fixture(scope="module")
def grid_run(tmp_path_factory) -> tuple[Path, Path]:
    """tree_and_rock, its target trained from scratch for a few hundred interactions."""
    root = tmp_path_factory.mktemp("grid")
    plan = write_plan_with_options("tree_and_rock", root / "plan.json", OPTIONS)
    assert main(["run", str(plan), "--out", str(root / "run"), "--budget", "400", "--scratch"]) == 0
    return plan, root / "run"


def test_render_writes_a_gif_of_every_step(grid_run, tmp_path, capsys):
    plan, run = grid_run
    out = tmp_path / "episode.gif"
    assert main(["render", str(plan), "--run", str(run), "--out", str(out), "--max-steps", "12"]) == 0
    with Image.open(out) as gif:
        assert gif.size == (SIZE, SIZE)
        assert gif.n_frames >= 2  # after the reset, then after each step (equal frames may be merged)
    said = capsys.readouterr().out
    assert "one greedy episode of task 'target'" in said and "after 400 interactions" in said


def test_render_writes_a_png_strip_by_default_under_the_run(grid_run, capsys):
    plan, run = grid_run
    assert main(["render", str(plan), "--run", str(run), "--max-steps", "5", "--frames", "3"]) == 0
    assert (run / "render" / "target.gif").stat().st_size > 0
    out = run / "strip.png"
    assert (
        main(["render", str(plan), "--run", str(run), "--out", str(out), "--max-steps", "5", "--frames", "3"])
        == 0
    )
    with Image.open(out) as strip:
        assert strip.size == (3 * SIZE, SIZE)
        pixels = np.asarray(strip.convert("RGB"))
    assert (pixels.reshape(-1, 3) == 0).all(axis=1).any()  # the agent's black triangle is drawn


def test_the_episode_is_the_same_for_the_same_seed(grid_run, tmp_path):
    plan, run = grid_run
    paths = [tmp_path / f"{k}.png" for k in range(2)]
    for path in paths:
        assert main(["render", str(plan), "--run", str(run), "--out", str(path), "--max-steps", "20"]) == 0
    assert paths[0].read_bytes() == paths[1].read_bytes()


def test_epsilon_acts_like_training_and_is_seeded(grid_run, tmp_path, capsys):
    plan, run = grid_run
    paths = [tmp_path / f"{k}.png" for k in range(3)]
    for path, eps in zip(paths, ("1", "1", "0"), strict=True):
        args = [
            "render",
            str(plan),
            "--run",
            str(run),
            "--out",
            str(path),
            "--max-steps",
            "30",
            "--epsilon",
            eps,
        ]
        assert main(args) == 0
    assert paths[0].read_bytes() == paths[1].read_bytes() != paths[2].read_bytes()  # uniform actions, seeded
    assert "ε-greedy (ε = 1) episode" in capsys.readouterr().out


def test_a_pybullet_world_is_drawn_by_tinyrenderer(tmp_path, capsys):
    plan = write_plan_with_options("turtlebot", tmp_path / "plan.json", OPTIONS)
    run = tmp_path / "run"
    assert main(["run", str(plan), "--out", str(run), "--budget", "200", "--scratch"]) == 0
    out = tmp_path / "turtlebot.png"
    capsys.readouterr()
    assert main(["render", str(plan), "--run", str(run), "--out", str(out), "--max-steps", "6"]) == 0
    said = re.search(r"in 6 decisions \((\d+) env steps\)", capsys.readouterr().out)  # action_repeat = 2
    assert said is not None and 6 < int(said.group(1)) <= 12
    with Image.open(out) as strip:
        pixels = np.asarray(strip.convert("RGB")).reshape(-1, 3).astype(int)
    blue = (pixels[:, 2] > 150) & (pixels[:, 0] < 80) & (pixels[:, 1] < 100)  # the robot
    green = (pixels[:, 1] > 90) & (pixels[:, 0] < 80) & (pixels[:, 2] < 80)  # the trees
    assert blue.sum() > 20 and green.sum() > 20


def test_draw_grid_puts_the_agent_where_the_env_says(grid_run):
    from runtime.envs import CraftingLayout, CraftingVecEnv
    from tests.runtime.compiled import compiled_plan

    plan = compiled_plan("tree_and_rock")
    vertex = plan.curriculum.vertex("target")
    env = CraftingVecEnv(CraftingLayout.from_classes(plan.classes), dict(vertex.initial), 1, 0)
    env.reset()
    frame = draw_grid(env, 0)
    assert frame.shape == (SIZE, SIZE, 3) and frame.dtype == np.uint8
    h, w = env.spec.height, env.spec.width
    x, y = int(env._x[0]), int(env._y[0])
    # the axes span the frame's width and 86 % of its height from 8 % of it (the title above)
    top, cell_h, cell_w = 0.08 * SIZE, 0.86 * SIZE / h, SIZE / w
    cell = frame[int(top + y * cell_h) : int(top + (y + 1) * cell_h), int(x * cell_w) : int((x + 1) * cell_w)]
    assert (cell.reshape(-1, 3) < 40).all(axis=1).any()


def test_write_images_refuses_other_formats(tmp_path):
    frame = np.zeros((SIZE, SIZE, 3), dtype=np.uint8)
    with pytest.raises(ValueError, match=".gif or a .png"):
        write_images([frame], tmp_path / "x.jpg")
    with pytest.raises(ValueError, match="no frames"):
        write_images([], tmp_path / "x.gif")


@pytest.mark.parametrize(
    ("args", "said"),
    [
        (["--run", "{missing}"], "is not a run directory"),
        (["--run", "{run}", "--task", "n99"], "the plan has no task 'n99'"),
        (["--run", "{run}", "--task", "{source}"], "has no checkpoint"),
        (["--run", "{run}", "--out", "{tmp}/x.jpg"], "must be a .gif or a .png"),
        (["--run", "{run}", "--max-steps", "0"], "at least 1"),
        (["--run", "{run}", "--epsilon", "1.5"], "must lie in [0, 1]"),
    ],
)
def test_bad_input_is_a_clear_error(grid_run, tmp_path, capsys, args, said):
    plan, run = grid_run
    source = next(
        v["id"] for v in json.loads(plan.read_text())["curriculum"]["vertices"] if not v["is_target"]
    )
    fill = {"missing": str(tmp_path / "nowhere"), "run": str(run), "source": source, "tmp": str(tmp_path)}
    assert main(["render", str(plan), *[a.format(**fill) for a in args]]) == 2
    err = capsys.readouterr().err
    assert said in err and "Traceback" not in err


def test_a_run_of_another_plan_is_refused(grid_run, tmp_path, capsys):
    plan, run = grid_run
    other = write_plan_with_options("tree_and_rock", tmp_path / "other.json", {**OPTIONS, "lr": 0.01})
    assert main(["render", str(other), "--run", str(run)]) == 2
    assert "made with another plan" in capsys.readouterr().err
