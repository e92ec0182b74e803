"""The exported policy artifact, loaded and planned with numpy alone (no torch, no training code).

Folder layout (schema ``miracle.policy``)::

    POLICY/policy.json   format version, features, grid, actions, planner, training fingerprint, metrics,
                         and ``files``: {name: sha256} of every other file
    POLICY/reward.npz    the networks' weights (plain arrays, loaded with ``allow_pickle=False``)

``reward.npz`` holds ``reward/W{i}``, ``reward/b{i}`` and ``exit/W{i}``, ``exit/b{i}`` (``W`` is
``(in, out)``: ``h = relu(x @ W + b)`` for hidden layers, linear output) and ``move_cost`` ``(8,)``.

Planning is finite-horizon soft value iteration in log space on the grid of the room the policy is used in
(``stages.common.nav.mdp``), with the stimulus position as the features' reference point:

    Q_t(s, a)    = r(s) + c_a + V_{t+1}(s')      for the 8 moves (walls block)
    Q_t(s, exit) = r(s) + e(s)                   the absorbing end state is worth 0
    V_t(s)       = logsumexp_a Q_t(s, a),        V_H = -inf (every plan ends by the horizon H)

and the policy is ``pi_t(a|s) = exp(Q_t(s, a) - V_t(s))``; temperature 0 takes the argmax (greedy).
"""

from __future__ import annotations

import io
import json
import math
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from schemas import validate
from schemas.errors import ArtifactError, ConfigError, SchemaError
from stages.common.io.hashing import sha256_file
from stages.common.nav.mdp import EXIT, N_ACTIONS, N_MOVES, Grid, exit_features, reward_features

__all__ = [
    "POLICY_FILE",
    "POLICY_FORMAT_VERSION",
    "WEIGHTS_FILE",
    "Policy",
    "mlp_forward",
    "read_weights",
    "rollout",
    "soft_value_iteration",
    "weights_bytes",
]

POLICY_FORMAT_VERSION = 1
POLICY_FILE = "policy.json"
WEIGHTS_FILE = "reward.npz"

Layers = list[tuple[np.ndarray, np.ndarray]]


def weights_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    """An npz of ``arrays`` with a fixed member order and timestamps: the same arrays give the same bytes."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_STORED) as zf:
        for name in sorted(arrays):
            member = io.BytesIO()
            np.lib.format.write_array(member, np.ascontiguousarray(arrays[name]), allow_pickle=False)
            zf.writestr(zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0)), member.getvalue())
    return buf.getvalue()


#: Sizes checked before any array is read: the largest layer train allows (4096 x 4096), and the file.
MAX_ARRAY_ELEMENTS = 4096 * 4096
MAX_WEIGHTS_BYTES = 1 << 30
_HEADER_READERS = {(1, 0): np.lib.format.read_array_header_1_0, (2, 0): np.lib.format.read_array_header_2_0}


def _check_members(path: Path) -> None:
    """Refuse, from the ``.npy`` headers alone, a member that is not a plain numeric array of sane size."""
    if Path(path).stat().st_size > MAX_WEIGHTS_BYTES:
        raise ValueError(f"file larger than {MAX_WEIGHTS_BYTES >> 20} MiB")
    with zipfile.ZipFile(path) as zf:
        for info in zf.infolist():
            with zf.open(info) as member:
                reader = _HEADER_READERS.get(np.lib.format.read_magic(member))
                if reader is None:
                    raise ValueError(f"{info.filename}: unsupported .npy format version")
                shape, _, dtype = reader(member)
            if dtype.hasobject or dtype.kind not in "fiub":
                raise ValueError(f"{info.filename}: dtype {dtype} is not a plain number type")
            if math.prod(shape) > MAX_ARRAY_ELEMENTS:
                raise ValueError(f"{info.filename}: shape {shape} exceeds {MAX_ARRAY_ELEMENTS} elements")


def read_weights(path: Path) -> dict[str, np.ndarray]:
    """The arrays of the npz at ``path`` (never unpickles; shapes, types and sizes checked from the headers
    before anything is loaded); raises ``ArtifactError`` if unreadable or out of bounds."""
    try:
        _check_members(path)
        with np.load(path, allow_pickle=False) as npz:
            return {k: npz[k] for k in npz.files}
    except (OSError, ValueError, zipfile.BadZipFile, MemoryError) as err:
        msg = f"{path}: not a readable npz of plain arrays ({err}); re-create it (pickled arrays are refused)"
        raise ArtifactError(msg) from err


def mlp_forward(layers: Layers, x: np.ndarray) -> np.ndarray:
    """``(N,)`` output of the MLP ``layers`` (ReLU between layers, linear last) on inputs ``(N, in)``."""
    h = np.asarray(x, dtype=np.float64)
    for i, (w, b) in enumerate(layers):
        h = h @ w + b
        if i < len(layers) - 1:
            h = np.maximum(h, 0.0)
    return h[:, 0]


def soft_value_iteration(
    reward: np.ndarray, exit_reward: np.ndarray, move_cost: np.ndarray, next_states: np.ndarray, horizon: int
) -> tuple[np.ndarray, np.ndarray]:
    """``Q (H, S, 9)`` and ``V (H + 1, S)`` of the module doc's recursion (``-inf`` where a wall blocks)."""
    n_states = reward.shape[0]
    blocked = next_states < 0
    q = np.empty((horizon, n_states, N_ACTIONS))
    v = np.full((horizon + 1, n_states), -np.inf)
    for t in range(horizon - 1, -1, -1):
        nv = np.where(blocked, -np.inf, v[t + 1][np.where(blocked, 0, next_states)])
        q[t, :, :N_MOVES] = reward[:, None] + move_cost[None, :] + nv
        q[t, :, EXIT] = reward + exit_reward
        top = q[t].max(axis=1)
        safe = np.where(np.isfinite(top), top, 0.0)  # a state with no finite option keeps V = -inf
        with np.errstate(divide="ignore"):
            v[t] = safe + np.log(np.exp(q[t] - safe[:, None]).sum(axis=1))
    return q, v


def rollout(
    q: np.ndarray,
    next_states: np.ndarray,
    start: int,
    temperature: float = 0.0,
    rng: np.random.Generator | None = None,
) -> np.ndarray:
    """States visited from ``start`` until the policy exits (at the latest at the horizon).

    Temperature 0 is greedy (ties to the lowest action index); otherwise actions are drawn from
    ``softmax(Q_t(s, .) / temperature)`` with ``rng``.
    """
    if temperature > 0 and rng is None:
        msg = "rollout: temperature > 0 samples actions; pass rng=np.random.default_rng(seed)"
        raise ConfigError(msg)
    s, path = int(start), [int(start)]
    for t in range(q.shape[0]):
        if temperature == 0:
            a = int(np.argmax(q[t, s]))
        else:
            z = q[t, s] / temperature
            p = np.exp(z - z.max())
            a = int(rng.choice(N_ACTIONS, p=p / p.sum()))  # type: ignore[union-attr]
        if a == EXIT:
            break
        s = int(next_states[s, a])
        path.append(s)
    return np.asarray(path, dtype=np.int64)


def _fail(folder: Path, problem: str) -> ArtifactError:
    return ArtifactError(f"{folder}: {problem}; re-export it with `miracle export RUN --out {folder}`")


def _layers(weights: Any, prefix: str, n_inputs: int, folder: Path) -> Layers:
    layers: Layers = []
    expected_in = n_inputs
    while f"{prefix}/W{len(layers)}" in weights:
        i = len(layers)
        w, b = weights[f"{prefix}/W{i}"], weights[f"{prefix}/b{i}"]
        if w.ndim != 2 or w.shape[0] != expected_in or b.shape != (w.shape[1],):
            msg = f"{WEIGHTS_FILE} {prefix}/W{i} has shape {w.shape}, bias {b.shape}"
            msg += f"; expected ({expected_in}, k)"
            raise _fail(folder, msg)
        layers.append((w.astype(np.float64), b.astype(np.float64)))
        expected_in = w.shape[1]
    if not layers or expected_in != 1:
        raise _fail(folder, f"{WEIGHTS_FILE} holds no complete {prefix!r} network ending in one output")
    return layers


@dataclass(frozen=True)
class Policy:
    """A loaded policy: reward and exit networks, move costs, and the MDP settings they were trained on."""

    meta: dict[str, Any]
    reward_layers: Layers
    exit_layers: Layers
    move_cost: np.ndarray

    @classmethod
    def load(cls, folder: Path) -> Policy:
        """Load and check ``folder``; a wrong version, missing file, hash mismatch or bad shape is refused."""
        folder = Path(folder)
        spec = folder / POLICY_FILE
        if not spec.is_file():
            raise _fail(folder, f"no {POLICY_FILE} (not a policy artifact)")
        try:
            meta = json.loads(spec.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as err:
            raise _fail(folder, f"{POLICY_FILE} is not readable JSON ({err})") from err
        version = meta.get("format_version") if isinstance(meta, dict) else None
        if version != POLICY_FORMAT_VERSION:
            msg = f"{POLICY_FILE} has format_version {version!r}, this code reads {POLICY_FORMAT_VERSION}"
            raise _fail(folder, msg)
        try:
            validate("miracle.policy", meta, str(spec))
        except SchemaError as err:
            raise ArtifactError(f"{err}; re-export the policy") from err
        for name, digest in meta["files"].items():
            path = folder / name
            if Path(name).name != name or name in {".", ".."}:  # never read outside the artifact
                raise _fail(folder, f"{POLICY_FILE} lists {name!r}, which is not a file of this folder")
            if not path.is_file():
                raise _fail(folder, f"{name} listed in {POLICY_FILE} is missing")
            if sha256_file(path) != digest:
                raise _fail(
                    folder, f"{name} does not match its sha256 in {POLICY_FILE} (modified or corrupt)"
                )
        if WEIGHTS_FILE not in meta["files"]:
            raise _fail(folder, f"{POLICY_FILE} does not list {WEIGHTS_FILE}")
        weights = read_weights(folder / WEIGHTS_FILE)
        feats = meta["features"]
        move_cost = weights.get("move_cost", np.zeros(0))
        if move_cost.shape != (N_MOVES,):
            raise _fail(
                folder, f"{WEIGHTS_FILE} move_cost has shape {move_cost.shape}, expected ({N_MOVES},)"
            )
        return cls(
            meta=meta,
            reward_layers=_layers(weights, "reward", len(feats["reward_inputs"]), folder),
            exit_layers=_layers(weights, "exit", len(feats["exit_inputs"]), folder),
            move_cost=move_cost.astype(np.float64),
        )

    @property
    def feature_kind(self) -> str:
        return str(self.meta["features"]["kind"])

    @property
    def horizon(self) -> int:
        return int(self.meta["mdp"]["horizon"])

    def grid(self, room_size_xy: tuple[float, float]) -> Grid:
        """The planning grid for a room of ``room_size_xy`` metres at the trained cell size."""
        return Grid((float(room_size_xy[0]), float(room_size_xy[1])), float(self.meta["grid"]["cell_size_m"]))

    def rewards(self, grid: Grid, stimulus_xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """State reward ``r (S,)`` and exit reward ``e (S,)`` for a stimulus at ``stimulus_xy``."""
        stim = np.asarray(stimulus_xy, dtype=np.float64).reshape(2)
        r = mlp_forward(self.reward_layers, reward_features(grid, stim, self.feature_kind))
        e = mlp_forward(self.exit_layers, exit_features(grid, stim, self.feature_kind))
        return r, e

    def reward_map(self, room_size_xy: tuple[float, float], stimulus_xy: np.ndarray) -> np.ndarray:
        """``(ny, nx)`` reward of ending the episode in each cell, ``r(s) + e(s)`` (row = y index)."""
        grid = self.grid(room_size_xy)
        r, e = self.rewards(grid, stimulus_xy)
        return (r + e).reshape(grid.ny, grid.nx)

    def plan(
        self,
        room_size_xy: tuple[float, float],
        start_xy: np.ndarray,
        stimulus_xy: np.ndarray,
        *,
        temperature: float = 0.0,
        rng: np.random.Generator | None = None,
        max_steps: int | None = None,
    ) -> np.ndarray:
        """``(K, 2)`` cell-centre waypoints (room frame, metres) from the start cell until the policy exits.

        ``max_steps`` is the planning horizon in moves (default: the policy's trained horizon).
        """
        grid = self.grid(room_size_xy)
        horizon = self.horizon if max_steps is None else int(max_steps)
        if horizon < 1:
            raise ConfigError(f"plan: max_steps must be at least 1, got {max_steps}")
        r, e = self.rewards(grid, stimulus_xy)
        nxt = grid.next_states()
        q, _ = soft_value_iteration(r, e, self.move_cost, nxt, horizon)
        start = int(grid.state_of(np.asarray(start_xy, dtype=np.float64).reshape(2)))
        return grid.centres()[rollout(q, nxt, start, temperature, rng)]
