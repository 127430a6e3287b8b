"""DIR/run.json, a run's manifest: which run DIR holds, and the sha256 of every checkpoint written into it.

`agcl run` writes it when a run starts (`write_manifest`): the plan's sha256, the seed, the budget and
`--scratch`, what `--resume DIR` checks. The executor then records each checkpoint's digest under
`checkpoint_sha256` (vertex id → hex sha256 of the file's bytes, `record_checkpoint`) *before* it puts the
file in place, so every checkpoint file in DIR has its digest here, even after a kill between the two
writes; a resume loads a checkpoint only when its bytes hash to the recorded digest (`recorded_digests`).
Both writes are atomic and durable. A run of `execute` without a manifest (a test, a benchmark's job) gets
one holding only the digests. Light (no torch): `agcl run` reads it before it imports the runtime.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from agcl_dsl.files import write_atomic

MANIFEST = "run.json"
DIGESTS = "checkpoint_sha256"


def read_manifest(out_dir: Path) -> dict[str, Any] | None:
    """DIR/run.json as a JSON object, None when it is missing, unreadable or not an object."""
    try:
        data = json.loads((Path(out_dir) / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError, RecursionError):
        return None
    return data if isinstance(data, dict) else None


def write_manifest(out_dir: Path, identity: Mapping[str, Any]) -> None:
    """A new run's manifest: `identity` (what a resume must match) and no checkpoint yet."""
    _write(out_dir, {**identity, DIGESTS: {}})


def record_checkpoint(out_dir: Path, vertex_id: str, digest: str) -> None:
    """Record the sha256 of task `vertex_id`'s checkpoint (before the file is written; raises OSError)."""
    manifest = read_manifest(out_dir) or {}
    manifest[DIGESTS] = {**recorded_digests(out_dir, manifest), vertex_id: digest}
    _write(out_dir, manifest)


def recorded_digests(out_dir: Path, manifest: Mapping[str, Any] | None = None) -> dict[str, str]:
    """vertex id → the sha256 recorded for its checkpoint (entries that are not text are left out)."""
    found = (read_manifest(out_dir) if manifest is None else manifest) or {}
    digests = found.get(DIGESTS)
    if not isinstance(digests, dict):
        return {}
    return {k: v for k, v in digests.items() if isinstance(k, str) and isinstance(v, str)}


def _write(out_dir: Path, manifest: Mapping[str, Any]) -> None:
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    text = json.dumps(manifest, indent=2, sort_keys=True) + "\n"
    write_atomic(Path(out_dir) / MANIFEST, text, durable=True)
