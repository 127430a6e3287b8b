"""The shared argument checks of the vectorised environments."""

import numpy as np
import pytest

from runtime.envs.batch import checked_actions, checked_mask


def test_mask_gives_indices_and_needs_one_entry_per_env():
    assert checked_mask(np.array([True, False, True]), 3).tolist() == [0, 2]
    with pytest.raises(ValueError, match=r"mask must have shape \(3,\), got \(2,\)"):
        checked_mask(np.array([True, False]), 3)


def test_actions_are_checked_for_shape_range_and_reset():
    started = np.ones(2, dtype=bool)
    assert checked_actions([0, 4], 5, started).dtype == np.int64
    with pytest.raises(ValueError, match="shape"):
        checked_actions([0, 1, 2], 5, started)
    with pytest.raises(ValueError, match=r"in 0\.\.4"):
        checked_actions([0, 5], 5, started)
    with pytest.raises(RuntimeError, match="reset"):
        checked_actions([0, 1], 5, np.array([True, False]))
