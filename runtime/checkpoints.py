"""A run's checkpoints: DIR/checkpoints/<task>.pt (network, result and replay states of a finished task),
written atomically and durably (temp file + os.replace) with its sha256 recorded in DIR/run.json first
(`runtime.manifest`), and read back only when its bytes hash to it; and the error of a run whose
checkpoints do not fit its curriculum.
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
import re
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import torch

from agcl_dsl.diagnostics import UserError
from agcl_dsl.files import write_atomic
from runtime.manifest import MANIFEST, record_checkpoint, recorded_digests
from runtime.train import CurvePoint, SourceUse, TaskOutcome, TaskResult

CHECKPOINT_DIR = "checkpoints"


class CurriculumError(UserError):
    """A run whose curriculum cannot go on (checkpoints that do not fit it)."""

    default_code = "E212"
    default_path = "$.curriculum"


def checkpoint_path(out_dir: Path, vertex_id: str) -> Path:
    safe = re.sub(r"[^A-Za-z0-9_.-]", "_", vertex_id)
    return out_dir / CHECKPOINT_DIR / f"{safe}.pt"


def torch_bytes(obj: Any) -> bytes:
    buf = io.BytesIO()
    torch.save(obj, buf)
    return buf.getvalue()


def atomic_torch_save(obj: Any, path: Path) -> None:
    """torch.save to `path` atomically and durably (`agcl_dsl.files.write_atomic`, the umask's mode)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(path, torch_bytes(obj), durable=True)


def save_checkpoint(out_dir: Path, outcome: TaskOutcome) -> None:
    """DIR/checkpoints/<vertex>.pt, its sha256 recorded in DIR/run.json before the file is put in place."""
    result = dataclasses.asdict(outcome.result)
    states = None if outcome.states is None else torch.tensor(outcome.states)  # a copy: Ray's are read-only
    data = torch_bytes({"result": result, "network": outcome.network, "states": states})
    record_checkpoint(out_dir, result["vertex_id"], hashlib.sha256(data).hexdigest())
    path = checkpoint_path(out_dir, result["vertex_id"])
    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(path, data, durable=True)


class UnverifiedCheckpoint(Exception):
    """A checkpoint whose bytes do not hash to the sha256 recorded for it, or without one (`str`: what is
    wrong with it, as the warning says it)."""


def verified_bytes(path: Path, digest: str | None) -> bytes:
    """The file's bytes when they hash to `digest`; UnverifiedCheckpoint otherwise."""
    data = path.read_bytes()
    if digest is None:
        raise UnverifiedCheckpoint(f"is not verified ({MANIFEST} records no sha256 for it)")
    if hashlib.sha256(data).hexdigest() != digest:
        raise UnverifiedCheckpoint(
            f"is damaged (its sha256 is not the one {MANIFEST} recorded when it was written)"
        )
    return data


def load_checkpoint(path: Path, data: bytes | None = None) -> TaskOutcome:
    """The outcome a checkpoint holds (read from `data`, the file's bytes, when given)."""
    saved = torch.load(path if data is None else io.BytesIO(data), weights_only=True)
    res = dict(saved["result"])
    res["curve"] = tuple(CurvePoint(**p) for p in res["curve"])
    res["sources"] = tuple(SourceUse(**u) for u in res.get("sources", ()))
    states = saved.get("states")
    return TaskOutcome(TaskResult(**res), saved["network"], None if states is None else states.numpy())


def load_finished(
    out_dir: Path, vertex_ids: Sequence[str], warn: Callable[[str], None] | None = None
) -> dict[str, TaskOutcome]:
    """The checkpointed tasks among `vertex_ids`. A checkpoint whose bytes do not hash to the sha256 that
    DIR/run.json recorded for it (a flipped byte, overwritten weights, truncated, random bytes, another
    task's file), that cannot be read or that holds another task is reported through `warn`, removed, and
    retrained."""
    found = {}
    digests = recorded_digests(out_dir)
    for vid in vertex_ids:
        path = checkpoint_path(out_dir, vid)
        if not path.exists():
            continue
        try:
            outcome = load_checkpoint(path, verified_bytes(path, digests.get(vid)))
            if outcome.result.vertex_id != vid or not isinstance(outcome.network, dict):
                raise ValueError(f"it holds task {outcome.result.vertex_id!r}")
        except Exception as exc:  # any way a damaged file fails to load (pickle, zip, EOF, wrong fields)
            if warn is not None:
                warn(f"checkpoint {path} {_problem(exc)}; task {vid!r} is retrained")
            path.unlink(missing_ok=True)
            continue
        found[vid] = outcome
    return found


def _problem(exc: Exception) -> str:
    """What is wrong with a checkpoint that `exc` kept from loading, as the warning says it."""
    if isinstance(exc, UnverifiedCheckpoint):
        return str(exc)
    return f"is damaged ({type(exc).__name__}: {(str(exc).strip().splitlines() or [''])[0][:120]})"
