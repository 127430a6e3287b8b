"""Argument checks shared by the vectorised environments: sub-env count, reset masks, action batches."""

from __future__ import annotations

import numpy as np


def checked_num_envs(num_envs: int) -> int:
    if num_envs < 1:
        raise ValueError(f"num_envs must be >= 1, got {num_envs}")
    return int(num_envs)


def checked_mask(mask: np.ndarray, num_envs: int) -> np.ndarray:
    """The indices of the masked sub-envs; the mask must have one entry per sub-env."""
    mask = np.asarray(mask, dtype=bool)
    if mask.shape != (num_envs,):
        raise ValueError(f"mask must have shape ({num_envs},), got {mask.shape}")
    return np.flatnonzero(mask)


def checked_actions(actions: np.ndarray, num_actions: int, started: np.ndarray) -> np.ndarray:
    """One integer action per sub-env in 0..num_actions−1, every sub-env reset at least once."""
    a = np.asarray(actions).astype(np.int64, copy=False)
    if a.shape != started.shape:
        raise ValueError(f"actions must have shape {started.shape}, got {a.shape}")
    if a.size and (a.min() < 0 or a.max() >= num_actions):
        raise ValueError(f"actions must be in 0..{num_actions - 1}")
    if not started.all():
        raise RuntimeError("reset() the envs before stepping them")
    return a
