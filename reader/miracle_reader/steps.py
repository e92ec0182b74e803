"""Training steps of an episode: (state, action) pairs, and a PyTorch dataset of them.

State and action of step ``i`` (:func:`step_features`), from kept rows ``i`` and ``i + 1``:
``state_i = [x_i, y_i, cos psi_i, sin psi_i, sx_i - x_i, sy_i - y_i, k_i]`` with ``(sx, sy)`` the
reconstructed stimulus and ``k_i = 1`` where it is known (else ``0`` and a zero offset);
``action_i = [v_i, omega_i]`` with ``v_i = |xy_{i+1} - xy_i| / dt_i`` (m/s) and
``omega_i = wrap(psi_{i+1} - psi_i) / dt_i`` (rad/s), ``dt_i = t_{i+1} - t_i``.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

__all__ = ["ACTION_NAMES", "STATE_NAMES", "StepDataset", "Track", "step_features"]

STATE_NAMES = ("x", "y", "cos_yaw", "sin_yaw", "stimulus_dx", "stimulus_dy", "stimulus_known")
ACTION_NAMES = ("speed", "turn_rate")


class Track(Protocol):
    """What :func:`step_features` reads: any episode with these arrays."""

    @property
    def t(self) -> np.ndarray: ...
    @property
    def xy(self) -> np.ndarray: ...
    @property
    def yaw(self) -> np.ndarray: ...
    @property
    def stimulus_xy(self) -> np.ndarray: ...


def _wrap(angle: np.ndarray) -> np.ndarray:
    return np.asarray(np.arctan2(np.sin(angle), np.cos(angle)), dtype=np.float64)


def step_features(episode: Track) -> tuple[np.ndarray, np.ndarray]:
    """``(states (N-1, 7), actions (N-1, 2))`` of an episode's consecutive kept rows (module docstring)."""
    xy, yaw, t = episode.xy, episode.yaw, episode.t
    known = np.all(np.isfinite(episode.stimulus_xy), axis=1)
    offset = np.where(known[:, None], episode.stimulus_xy - xy, 0.0)
    states = np.column_stack([xy, np.cos(yaw), np.sin(yaw), offset, known.astype(float)])[:-1]
    dt = np.diff(t)
    speed = np.linalg.norm(np.diff(xy, axis=0), axis=1) / dt
    turn = _wrap(np.diff(yaw)) / dt
    return states.astype(np.float32), np.column_stack([speed, turn]).astype(np.float32)


class StepDataset:
    """A map-style PyTorch dataset of ``(state, action)`` float32 tensor pairs (what ``DataLoader`` takes).

    ``torch`` is imported here, when the dataset is built, so the rest of the reader works without it.
    ``episode_index[i]`` says which of ``episode_ids`` step ``i`` came from.
    """

    def __init__(self, states: np.ndarray, actions: np.ndarray, episode_index: np.ndarray, ids: list[str]):
        try:
            import torch  # noqa: PLC0415 (lazy: the reader must work without torch)
        except ImportError as err:
            raise ImportError("torch_steps needs PyTorch: pip install 'miracle-reader[torch]'") from err

        if len(states) != len(actions) or len(states) != len(episode_index):
            msg = f"StepDataset: {len(states)} states, {len(actions)} actions, {len(episode_index)} indices"
            raise ValueError(msg)
        self.states = torch.as_tensor(states, dtype=torch.float32)
        self.actions = torch.as_tensor(actions, dtype=torch.float32)
        self.episode_index = torch.as_tensor(episode_index, dtype=torch.int64)
        self.episode_ids = ids
        self.state_names, self.action_names = STATE_NAMES, ACTION_NAMES

    def __len__(self) -> int:
        return int(self.states.shape[0])

    def __getitem__(self, index: int) -> tuple[Any, Any]:
        return self.states[index], self.actions[index]
