"""sample_world: placement rules, their relaxation in small worlds, determinism."""

from __future__ import annotations

import numpy as np
import pytest

from agcl_dsl.layout import WorldSpec
from runtime.envs.world import EMPTY, beam_values, episode_rng, sample_world, wall_code

from .worlds import LAYOUT, TARGET, world_config


def _objects(grid: np.ndarray) -> list[tuple[int, int]]:
    wall = wall_code(len(LAYOUT.object_classes))
    return [(int(y), int(x)) for y, x in zip(*np.nonzero((grid != EMPTY) & (grid != wall)), strict=True)]


@pytest.mark.parametrize("seed", range(5))
def test_target_world_follows_the_strict_placement_rule(seed):
    spec = WorldSpec.from_config(LAYOUT, TARGET)
    world = sample_world(episode_rng(seed, 0), spec)
    grid, wall = world.grid, wall_code(4)
    assert (grid[0] == wall).all() and (grid[-1] == wall).all()
    assert (grid[:, 0] == wall).all() and (grid[:, -1] == wall).all()
    assert (grid[1:-1, 1:-1] != wall).all()
    assert [int((grid == code).sum()) for code in range(1, 5)] == list(spec.counts)
    cells = _objects(grid)
    for y, x in cells:
        assert 2 <= x <= spec.width - 3 and 2 <= y <= spec.height - 3
        assert all(grid[y + dy, x + dx] == EMPTY for dy, dx in ((0, 1), (0, -1), (1, 0), (-1, 0)))
    assert grid[world.y, world.x] == EMPTY and 0 <= world.heading < 4


def test_small_world_relaxes_the_rules_but_places_everything():
    spec = WorldSpec.from_config(LAYOUT, world_config(6, 6, trees=4, rocks=2, crafting_table=1, gems=2))
    for seed in range(5):
        world = sample_world(episode_rng(seed, 3), spec)
        assert [int((world.grid == code).sum()) for code in range(1, 5)] == [4, 2, 1, 2]
        assert world.grid[world.y, world.x] == EMPTY


def test_same_seed_and_stream_give_the_same_world():
    spec = WorldSpec.from_config(LAYOUT, TARGET)
    a, b = (sample_world(episode_rng(11, 2), spec) for _ in range(2))
    assert np.array_equal(a.grid, b.grid) and (a.x, a.y, a.heading) == (b.x, b.y, b.heading)
    c = sample_world(episode_rng(11, 3), spec)
    assert not (np.array_equal(a.grid, c.grid) and (a.x, a.y, a.heading) == (c.x, c.y, c.heading))


def test_beam_values_inverse_and_paper():
    inverse = beam_values("inverse", 3, 4)
    assert inverse.shape == (8, 5) and inverse[0, 0] == 0.0
    assert inverse[0, 2] == pytest.approx(0.5)
    assert inverse[1, 1] == pytest.approx(1 / np.sqrt(2))
    assert inverse[7, 3] == pytest.approx(1 / (3 * np.sqrt(2)))
    paper = beam_values("paper", 3, 4)  # the grid's diagonal is 5
    assert paper[0, 0] == 0.0 and paper[2, 2] == pytest.approx(0.4)
    assert paper[3, 1] == pytest.approx(np.sqrt(2) / 5)
    with pytest.raises(ValueError, match="unknown beam encoding"):
        beam_values("log", 3, 4)


def test_agent_pose_covers_every_free_cell_and_heading():
    spec = WorldSpec.from_config(LAYOUT, world_config(5, 4, trees=2))  # 3x2 interior, 2 trees, 4 free cells
    rng = episode_rng(0, 0)
    poses: dict[tuple, list[tuple[int, int, int]]] = {}
    for _ in range(2000):
        world = sample_world(rng, spec)
        assert world.grid[world.y, world.x] == EMPTY
        poses.setdefault(tuple(_objects(world.grid)), []).append((world.x, world.y, world.heading))
    frequent = [p for p in poses.values() if len(p) >= 100]
    assert frequent
    assert all(len(set(p)) == 4 * 4 for p in frequent)  # every free cell with every heading
