"""Pictures of one greedy episode: a task's trained Q-network acting in its env, drawn frame by frame.

`greedy_frames(spec, network, seed)` runs one episode of the task's env × DFA product (one sub-env, stream 0
of `seed`, as `runtime.train.make_product_env` builds it) with the greedy action argmax Q(s, ·), drawing the
world after the reset and after every step, before the product resets a finished episode, so the last frame
is where the episode ended. `write_images(frames, path)` writes them as an animated GIF (`.gif`) or as a PNG
strip of evenly spaced frames, the first and the last included (`.png`), with Pillow. What a frame shows:

- the crafting gridworld: the grid drawn with matplotlib (one colour per class, walls grey), the agent as a
  black triangle pointing where it faces, its inventory in the title;
- the PyBullet worlds, as PyBullet's TinyRenderer draws them headless (`p.ER_TINY_RENDERER` in the sub-env's
  own DIRECT client, no GUI): the Turtlebot arena from above (objects coloured by class, the robot blue, its
  heading a line drawn over the image), the Panda from beside its workspace (cubes red, the goal green).

Each frame's caption: the step, the DFA node and the step's event. Colouring a body (`changeVisualShape`)
changes only what is drawn, never a collision shape or a ray test, so drawing leaves the episode as it was.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from PIL import Image, ImageDraw

from runtime.dqn import network_from_state
from runtime.envs.controllers import base_env
from runtime.envs.robot import CraftingRobotVecEnv
from runtime.envs.vector import CraftingVecEnv
from runtime.envs.world import HEADING_DX, HEADING_DY
from runtime.train import TaskSpec, make_product_env

SIZE = 240  # pixels of a frame's side
CLASS_COLOURS = (  # RGB in [0, 1], one per object class in layout order (cycled)
    (0.13, 0.55, 0.13),
    (0.5, 0.5, 0.55),
    (0.6, 0.35, 0.1),
    (0.85, 0.65, 0.1),
    (0.55, 0.2, 0.7),
    (0.1, 0.6, 0.75),
)
WALL_COLOUR = (0.25, 0.25, 0.25)
ROBOT_COLOUR = (0.1, 0.2, 0.9)
CUBE_COLOUR = (0.9, 0.2, 0.2)
SUFFIXES = (".gif", ".png")


class NotDrawable(ValueError):
    """An env this module has no drawing for (the Turtlebot's kinematic surrogate has no physics client)."""


@dataclass(frozen=True, slots=True)
class Episode:
    frames: tuple[np.ndarray, ...]  # (SIZE, SIZE, 3) uint8 each: after the reset, then after every step
    success: bool
    length: int  # steps (agent decisions)
    env_steps: int  # env steps: the length, or more under action repeat (`runtime.envs.repeat`)


def greedy_frames(
    spec: TaskSpec, network: dict[str, Any], seed: int, max_steps: int | None = None, eps: float = 0.0
) -> Episode:
    """One greedy episode of task `spec` under `network` (a `network_state`), drawn (module docstring);
    `max_steps` stops it earlier than the task's horizon. With `eps` > 0 each action is replaced by a uniform
    one with that probability (ε-greedy, as training acts; drawn from a generator seeded with `seed`)."""
    net = network_from_state(network)
    rng = np.random.default_rng([seed, 2])
    product = make_product_env(spec, 1, seed)
    vec = base_env(product)
    draw = _drawer(vec)
    try:
        obs = product.reset()
        frames, captions = [draw(0)], [f"t=0  node {int(product.dfa_nodes[0])}"]
        length, env_steps, success = 0, 0, False
        while max_steps is None or length < max_steps:
            with torch.no_grad():
                action = net(torch.from_numpy(obs)).argmax(1).numpy()
            if eps > 0 and rng.random() < eps:
                action = rng.integers(product.num_actions, size=1)
            before = int(product.dfa_nodes[0])
            out = _step_before_reset(product, action, lambda: frames.append(draw(0)))
            length += 1
            env_steps += int(out.env_steps)
            event = int(out.event[0])
            node = int(product.table[before, event + 1])
            captions.append(
                f"t={length}  node {node}" + (f"  {vec.event_names[event]}" if event >= 0 else "")
            )
            obs = out.obs
            if out.done[0]:
                success = bool(out.success[0])
                break
    finally:
        close = getattr(vec, "close", None)
        if close is not None:
            close()
    labelled = tuple(_label(f, c) for f, c in zip(frames, captions, strict=True))
    return Episode(labelled, success, length, env_steps)


def _step_before_reset(product: Any, action: np.ndarray, capture: Any) -> Any:
    """`product.step(action)` with `capture()` called once the env has stepped and before the product resets
    a finished episode: for this one call the env's `reset_where` is shadowed by an instance attribute that
    captures first (the product resets only through it)."""
    vec = base_env(product)
    original = vec.reset_where
    captured = False

    def reset_where(mask: np.ndarray) -> np.ndarray:
        nonlocal captured
        if not captured:
            capture()
            captured = True
        return original(mask)

    vec.reset_where = reset_where
    try:
        out = product.step(action)
    finally:
        del vec.reset_where  # the class's method again
    if not captured:
        capture()
    return out


def _label(frame: np.ndarray, text: str) -> np.ndarray:
    """The frame with `text` on a white band at its bottom."""
    image = Image.fromarray(frame)
    pen = ImageDraw.Draw(image)
    pen.rectangle([0, SIZE - 14, SIZE, SIZE], fill=(255, 255, 255))
    pen.text((3, SIZE - 13), text, fill=(0, 0, 0))
    return np.asarray(image)


def _drawer(vec: Any) -> Any:
    """A function sub-env → frame (SIZE × SIZE RGB) of `vec`'s world."""
    if isinstance(vec, CraftingVecEnv):
        return lambda i: draw_grid(vec, i)
    if isinstance(vec, CraftingRobotVecEnv) and hasattr(vec, "_arenas"):
        return lambda i: draw_turtlebot(vec, i)
    from runtime.envs.panda import PandaPickPlaceVecEnv  # PyBullet only when a Panda is drawn

    if isinstance(vec, PandaPickPlaceVecEnv):
        return lambda i: draw_panda(vec, i)
    raise NotDrawable(
        f"no drawing for {type(vec).__name__} (the PyBullet worlds and the gridworld are drawn)"
    )


def draw_grid(vec: CraftingVecEnv, i: int) -> np.ndarray:
    """Sub-env i of the crafting gridworld with matplotlib: classes coloured, walls grey, the agent a
    triangle pointing its heading; the inventory in the title."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure

    layout = vec.layout
    grid = vec._grid[i].astype(np.int64)
    classes = layout.object_classes
    colours = [(1.0, 1.0, 1.0)] + [CLASS_COLOURS[k % len(CLASS_COLOURS)] for k in range(len(classes))]
    colours.append(WALL_COLOUR)
    fig = Figure(figsize=(SIZE / 80, SIZE / 80), dpi=80)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.0, 0.06, 1.0, 0.86))
    ax.imshow(grid, cmap=ListedColormap(colours), vmin=0, vmax=len(colours) - 1, interpolation="nearest")
    x, y, h = int(vec._x[i]), int(vec._y[i]), int(vec._heading[i])
    dx, dy = float(HEADING_DX[h]), float(HEADING_DY[h])
    tip = (x + 0.4 * dx, y + 0.4 * dy)
    base = [
        (x - 0.3 * dx + 0.3 * dy, y - 0.3 * dy - 0.3 * dx),
        (x - 0.3 * dx - 0.3 * dy, y - 0.3 * dy + 0.3 * dx),
    ]
    ax.fill([tip[0], base[0][0], base[1][0]], [tip[1], base[0][1], base[1][1]], color="black")
    ax.set_xticks([])
    ax.set_yticks([])
    inventory = ", ".join(
        f"{name} {int(n)}" for name, n in zip(layout.inventory_classes, vec._inventory[i], strict=True)
    )
    fig.suptitle(f"inventory: {inventory}" if inventory else "", fontsize=6, y=0.99)
    fig.canvas.draw()
    rgba = np.asarray(fig.canvas.buffer_rgba())
    return _fit(rgba[..., :3])


def draw_turtlebot(vec: Any, i: int) -> np.ndarray:
    """Sub-env i of the PyBullet Turtlebot world from above (TinyRenderer), the heading drawn over it."""
    import pybullet as p

    arena, spec = vec._arenas[i], vec.spec
    c = arena.client
    for body, code in zip(arena.objects, vec._codes.tolist(), strict=True):
        colour = CLASS_COLOURS[(code - 1) % len(CLASS_COLOURS)]
        p.changeVisualShape(body, -1, rgbaColor=[*colour, 1.0], physicsClientId=c)
    p.changeVisualShape(arena.robot, -1, rgbaColor=[*ROBOT_COLOUR, 1.0], physicsClientId=c)
    centre = [spec.width / 2, spec.height / 2, 0.0]
    fov = 40.0
    height = 0.55 * max(spec.width, spec.height) / math.tan(math.radians(fov / 2))
    view = p.computeViewMatrix([centre[0], centre[1], height], centre, [0, 1, 0])
    proj = p.computeProjectionMatrixFOV(fov, 1.0, 0.1, height + 1.0)
    frame = _camera(p, c, view, proj)
    x, y, heading = (float(v) for v in (vec._pos[i, 0], vec._pos[i, 1], vec._heading[i]))
    a = _pixel(view, proj, (x, y, 0.1))
    b = _pixel(view, proj, (x + 0.25 * math.cos(heading), y + 0.25 * math.sin(heading), 0.1))
    image = Image.fromarray(frame)
    ImageDraw.Draw(image).line([a, b], fill=(230, 0, 0), width=2)
    inventory = ", ".join(
        f"{name} {int(n)}" for name, n in zip(vec.layout.inventory_classes, vec._inventory[i], strict=True)
    )
    ImageDraw.Draw(image).text((3, 2), f"inventory: {inventory}", fill=(0, 0, 0))
    return np.asarray(image)


def draw_panda(vec: Any, i: int) -> np.ndarray:
    """Sub-env i of the Panda world (TinyRenderer) seen from beside its workspace: arm, cubes and goal."""
    import pybullet as p

    from runtime.envs.panda import BOX_X

    cell = vec._cells[i]
    for body in cell.cubes:
        p.changeVisualShape(body, -1, rgbaColor=[*CUBE_COLOUR, 1.0], physicsClientId=cell.client)
    view = p.computeViewMatrixFromYawPitchRoll([BOX_X, 0.0, 0.2], 1.4, 45, -30, 0, 2)
    proj = p.computeProjectionMatrixFOV(45.0, 1.0, 0.05, 5.0)
    return _camera(p, cell.client, view, proj)


def _camera(p: Any, client: int, view: Sequence[float], proj: Sequence[float]) -> np.ndarray:
    _, _, rgba, _, _ = p.getCameraImage(
        SIZE, SIZE, view, proj, renderer=p.ER_TINY_RENDERER, physicsClientId=client
    )
    return np.ascontiguousarray(np.reshape(np.asarray(rgba, dtype=np.uint8), (SIZE, SIZE, 4))[:, :, :3])


def _pixel(
    view: Sequence[float], proj: Sequence[float], point: tuple[float, float, float]
) -> tuple[int, int]:
    """Where the world `point` lands in a SIZE × SIZE image of the camera (PyBullet's matrices are
    column-major)."""
    v = np.asarray(view, dtype=float).reshape(4, 4).T
    q = np.asarray(proj, dtype=float).reshape(4, 4).T
    clip = q @ v @ np.array([*point, 1.0])
    ndc = clip[:3] / clip[3]
    return int(round((ndc[0] + 1) / 2 * SIZE)), int(round((1 - ndc[1]) / 2 * SIZE))


def _fit(rgb: np.ndarray) -> np.ndarray:
    """`rgb` resized to SIZE × SIZE (uint8)."""
    image = Image.fromarray(np.ascontiguousarray(rgb, dtype=np.uint8))
    if image.size != (SIZE, SIZE):
        image = image.resize((SIZE, SIZE))
    return np.asarray(image)


def write_images(frames: Sequence[np.ndarray], path: Path, strip: int = 8, frame_ms: int = 120) -> Path:
    """An animated GIF of every frame (`.gif`, `frame_ms` each, looping) or a PNG strip of `strip` evenly
    spaced frames, the first and the last included (`.png`); ValueError for another suffix or no frames."""
    if not frames:
        raise ValueError("no frames to write")
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(f"{path.name}: the image must be a .gif or a .png")
    path.parent.mkdir(parents=True, exist_ok=True)
    images = [Image.fromarray(f) for f in frames]
    if suffix == ".gif":
        images[0].save(path, save_all=True, append_images=images[1:], duration=frame_ms, loop=0)
        return path
    picks = sorted({round(k * (len(images) - 1) / max(1, strip - 1)) for k in range(min(strip, len(images)))})
    sheet = Image.new("RGB", (SIZE * len(picks), SIZE), (255, 255, 255))
    for slot, k in enumerate(picks):
        sheet.paste(images[k], (slot * SIZE, 0))
    sheet.save(path)
    return path
