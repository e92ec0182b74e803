"""Training steps of an episode, from the reader (:mod:`miracle_reader.steps`, one source).

State and action of step ``i``, from kept rows ``i`` and ``i + 1``:
``state_i = [x_i, y_i, cos psi_i, sin psi_i, sx_i - x_i, sy_i - y_i, k_i]`` (``k_i`` = stimulus known) and
``action_i = [|xy_{i+1} - xy_i| / dt_i, wrap(psi_{i+1} - psi_i) / dt_i]``.
"""

from __future__ import annotations

from miracle_reader.steps import ACTION_NAMES, STATE_NAMES, StepDataset, Track, step_features

__all__ = ["ACTION_NAMES", "STATE_NAMES", "StepDataset", "Track", "step_features"]
