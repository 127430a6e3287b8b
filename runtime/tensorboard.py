"""TensorBoard event files of a run (`agcl run --tensorboard`), from the tasks' learning curves.

One TensorBoard run per task under DIR/tensorboard/<vertex id>, with the scalars `success` (rolling, over the
threshold window), `mean_return` and `epsilon` against interactions offset by the tasks before it (the x-axis
of learning_curve.png), so TensorBoard overlays the curriculum and the target as the paper plots them. The
files are written when the run ends (the tasks train in worker processes), into a fresh folder that then
replaces DIR/tensorboard, so a resumed run leaves one complete set.
"""

from __future__ import annotations

import importlib.util
import shutil
from pathlib import Path

from runtime.results_model import Results
from runtime.train import TaskOutcome

FOLDER = "tensorboard"
INSTALL_HINT = "install it with `pip install 'agcl[tensorboard]'` (or `pip install tensorboard`)"


def available() -> bool:
    """Whether the tensorboard package (which torch.utils.tensorboard writes with) is installed."""
    return importlib.util.find_spec("tensorboard") is not None


def write_tensorboard(out_dir: Path, results: Results, outcomes: dict[str, TaskOutcome]) -> Path:
    """Writes DIR/tensorboard from the results document and the tasks' curves; returns that folder."""
    from torch.utils.tensorboard import SummaryWriter

    final, fresh = out_dir / FOLDER, out_dir / f".{FOLDER}.partial"
    shutil.rmtree(fresh, ignore_errors=True)
    for task in results.tasks:
        writer = SummaryWriter(log_dir=str(fresh / task.vertex_id))
        for point in outcomes[task.vertex_id].result.curve:
            step = task.offset + point.interactions
            writer.add_scalar("success", point.success, step)
            writer.add_scalar("mean_return", point.mean_return, step)
            writer.add_scalar("epsilon", point.epsilon, step)
        writer.close()
    shutil.rmtree(final, ignore_errors=True)
    fresh.rename(final)
    return final
