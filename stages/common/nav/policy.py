"""The exported policy artifact, loaded and planned with numpy alone (no torch, no training code).

Folder layout (schema ``miracle.policy``)::

    POLICY/policy.json   format version, features, grid, actions, planner, training fingerprint, metrics,
                         and ``files``: {name: sha256} of every other file
    POLICY/reward.npz    the networks' weights (plain arrays, loaded with ``allow_pickle=False``)

``W`` is ``(in, out)``: ``h = relu(x @ W + b)`` for hidden layers, linear output.

Planning is finite-horizon soft value iteration in log space on the grid of the room the policy is used in
(``stages.common.nav.mdp``: ``grid.cells`` cells along the room's longer side), with rewards from what the
observer saw: for ``features.kind == "sightings"`` (format 3's default) the in-view sightings themselves
(``stages.common.nav.reward``: networks ``phi``, ``tau``, ``rho``, ``wall``), for the circle
kinds the circle-fit cue (``stages.common.nav.reward_features``: ``reward``, ``reward_cell``, ``exit``). The
feature spec, the view, the cue spec and the seconds per model step travel in ``policy.json``. Move costs
are per metre (``move_cost (8,)``): a move costs that times its length in the room's cells.

    Q_t(s, a)    = r_t(s) + c_a + V_{t+1}(s')    for the 8 moves (walls block)
    Q_t(s, exit) = r_t(s) + e_t(s)               the absorbing end state is worth 0
    V_t(s)       = logsumexp_a Q_t(s, a),        V_H = -inf (every plan ends by the horizon H)

and the policy is ``pi_t(a|s) = exp(Q_t(s, a) - V_t(s))``; temperature 0 takes the argmax (greedy).
A robot knows only what it has seen up to now: :meth:`Policy.decide` (contract C) plans from the
sightings so far, held for every future step, and returns the decision at the robot's cell: ``stop``
when the soft policy's most likely action there is the exit (the learned stop: no hand-written final
approach), ``p_exit``, the most likely path to the exit and its next waypoint. Call it again as more is
seen (training replans every ``sightings.replan_steps`` model steps; a robot may replan more often).
:meth:`Policy.plan` gives the path alone; :meth:`Policy.causal_rollout` replays a whole episode, each
step's decision from the plan in force at that step's wall time, as the training stage's evaluation does.

``reward.npz`` holds one MLP per network of the feature kind (``{name}/W{i}``, ``{name}/b{i}``) and
``move_cost (8,)`` (nats per metre of each move). Format 2 artifacts (cue networks, costs per move) are
refused with a message to re-train and re-export.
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
from stages.common.nav.belief import CueTrack, StimulusTrack, cue_at
from stages.common.nav.mdp import EXIT, MOVES, N_ACTIONS, N_MOVES, Grid
from stages.common.nav.observation import Sightings
from stages.common.nav.reward import epochs, mlp, plan_inputs, reward_maps
from stages.common.nav.reward_features import (
    NETWORKS,
    CueState,
    FeatureSpec,
    cell_inputs,
    cue_inputs,
    cue_state,
    episode_cue,
)

__all__ = [
    "POLICY_FILE",
    "POLICY_FORMAT_VERSION",
    "SIGHT_LAYERS",
    "WEIGHTS_FILE",
    "Decision",
    "Policy",
    "causal_rollout",
    "mlp_forward",
    "read_weights",
    "rollout",
    "soft_value_iteration",
    "unique_states",
    "weights_bytes",
]

#: 2: rewards from the observer's cue per step (feature spec, cue spec, seconds per step in policy.json)
#: 3: the sightings reward (default), grids of ``cells`` per room side, move costs per metre, decide()
POLICY_FORMAT_VERSION = 3
#: Input and output sizes of the sightings networks, from the spec's ``phi_out``.
SIGHT_LAYERS = {"phi": (3, None), "tau": (2, 1), "rho": (None, 2), "wall": (1, 1)}
_MOVE_LENGTH = np.array([np.hypot(dx, dy) for dx, dy in MOVES])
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
    """``(N,)`` output of the one-output MLP ``layers`` (ReLU between layers, linear last) on ``(N, in)``."""
    return np.asarray(mlp(layers, x)[:, 0])


def soft_value_iteration(
    reward: np.ndarray,
    exit_reward: np.ndarray,
    move_cost: np.ndarray,
    next_states: np.ndarray,
    horizon: int,
    *,
    out: tuple[np.ndarray, np.ndarray] | None = None,
    terms: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """``Q (H, S, 9)`` and ``V (H + 1, S)`` of the module doc's recursion (``-inf`` where a wall blocks).

    ``reward`` and ``exit_reward`` are ``(S,)`` (the same at every step) or ``(H, S)`` (one row per step).
    Each step works on ``(9, S)`` rows (reductions across the actions are elementwise over the states);
    the log-sum-exp adds the nine terms in the order numpy's own sum over a row of nine does, so the
    numbers are those of ``np.exp(q - top).sum(axis=1)`` on ``(S, 9)``. ``out``: arrays ``Q (H, S, 9)``
    and ``V (H + 1, S)`` to write the tables into (and return), e.g. those of a plan no longer used: a
    caller that plans again and again then touches no fresh memory (a fresh ``Q`` of 400 cells x 48
    steps costs more in page faults than its arithmetic). ``terms``: arrays ``(H, 9, S)`` and ``(H, S)`` that
    receive each step's ``exp(Q_t(s, a) - shift_t(s))`` (the shift: the row's maximum where finite, else 0)
    and their sums, from which the soft policy follows without another exponential.
    """
    n_states = reward.shape[-1]
    q, v = (
        out
        if out is not None
        else (np.empty((horizon, n_states, N_ACTIONS)), np.empty((horizon + 1, n_states)))
    )
    if q.shape != (horizon, n_states, N_ACTIONS) or v.shape != (horizon + 1, n_states):
        raise ConfigError(f"soft_value_iteration: out has shapes {q.shape}, {v.shape} for {horizon} steps")
    if terms is not None and (
        terms[0].shape != (horizon, N_ACTIONS, n_states) or terms[1].shape != v[1:].shape
    ):
        raise ConfigError(f"soft_value_iteration: terms have shapes {terms[0].shape}, {terms[1].shape}")
    if not _bounded(reward, exit_reward, move_cost, horizon):
        return _soft_value_iteration_any(
            reward, exit_reward, move_cost, next_states, horizon, q_out=q, v=v, terms=terms
        )
    # Every reward and cost finite and far from overflow: every state's best option (the exit at least) is
    # finite at every step, so the shift needs no replacement, and no V is +inf, NaN or -0.0 (V = top +
    # log(sum) with sum >= 1): a blocked move's -inf gathered from a sentinel entry is V + (-inf) exactly
    # and a free move's V + 0.0 is V, the numbers of the general recursion to the bit.
    into = np.where(next_states < 0, n_states, next_states).T  # (8, S); n_states: the -inf sentinel
    cost = np.asarray(move_cost, dtype=np.float64)[:, None]
    fixed = reward.ndim == 1 and exit_reward.ndim == 1
    r_all = np.broadcast_to(reward, (horizon, n_states))
    e_all = np.broadcast_to(exit_reward, (horizon, n_states))
    qt = np.empty((N_ACTIONS, n_states))
    moves = qt[:N_MOVES]
    stay = reward[None, :] + cost if fixed else np.empty((N_MOVES, n_states))
    if fixed:
        np.add(reward, exit_reward, out=qt[EXIT])
    after = np.full(n_states + 1, -np.inf)  # V_{t+1} and the sentinel
    w, top, pairs, quads = (np.empty((n, n_states)) for n in (N_ACTIONS, 1, 4, 2))
    v[horizon] = -np.inf
    for t in range(horizon - 1, -1, -1):
        if not fixed:
            np.add(r_all[t][None, :], cost, out=stay)
            np.add(r_all[t], e_all[t], out=qt[EXIT])
        np.add(after[into], stay, out=moves)
        np.maximum.reduce(qt, axis=0, out=top[0])
        if terms is not None:
            w = terms[0][t]
        np.exp(np.subtract(qt, top, out=w), out=w)
        np.add(w[0:8:2], w[1:8:2], out=pairs)  # (w0 + w1), (w2 + w3), (w4 + w5), (w6 + w7)
        np.add(pairs[0::2], pairs[1::2], out=quads)
        total = v[t] if terms is None else terms[1][t]
        np.add(np.add(quads[0], quads[1], out=total), w[EXIT], out=total)
        np.add(top[0], np.log(total, out=v[t]), out=v[t])
        after[:n_states] = v[t]
        np.copyto(q[t].T, qt)
    return q, v


def _bounded(reward: np.ndarray, exit_reward: np.ndarray, move_cost: np.ndarray, horizon: int) -> bool:
    """Whether every reward and cost is finite and no value of ``horizon`` steps can come near overflow
    (``|V_t| <= max|r + e| + (H - t) (max|r| + max|c| + log 9)``)."""
    parts = (np.asarray(reward), np.asarray(exit_reward), np.asarray(move_cost))
    if not all(np.isfinite(x).all() for x in parts):
        return False
    r, e, c = (float(np.abs(x).max(initial=0.0)) for x in parts)
    return (r + e) + horizon * (r + c + 3.0) < 1e300


def _soft_value_iteration_any(
    reward: np.ndarray,
    exit_reward: np.ndarray,
    move_cost: np.ndarray,
    next_states: np.ndarray,
    horizon: int,
    *,
    q_out: np.ndarray,
    v: np.ndarray,
    terms: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`soft_value_iteration` for any rewards (infinite, NaN or huge ones too), into ``q_out, v``."""
    n_states = reward.shape[-1]
    blocked = next_states < 0
    into = np.ascontiguousarray(np.where(blocked, 0, next_states).T)  # (8, S)
    wall = np.ascontiguousarray(np.where(blocked, -np.inf, 0.0).T)  # adds -inf where a wall blocks
    r_all = np.broadcast_to(reward, (horizon, n_states))
    e_all = np.broadcast_to(exit_reward, (horizon, n_states))
    cost = np.asarray(move_cost, dtype=np.float64)[:, None]
    fixed = reward.ndim == 1 and exit_reward.ndim == 1
    stay_cost, stay_exit = (reward[None, :] + cost, reward + exit_reward) if fixed else (None, None)
    qt = np.empty((N_ACTIONS, n_states))
    v[:] = -np.inf
    w = np.empty((N_ACTIONS, n_states))
    for t in range(horizon - 1, -1, -1):
        nv = np.take(v[t + 1], into)
        nv += wall
        np.add(r_all[t][None, :] + cost if stay_cost is None else stay_cost, nv, out=qt[:N_MOVES])
        qt[EXIT] = r_all[t] + e_all[t] if stay_exit is None else stay_exit
        top = np.maximum.reduce(qt)
        safe = np.where(np.isfinite(top), top, 0.0)  # a state with no finite option keeps V = -inf
        if terms is not None:
            w = terms[0][t]
        np.exp(np.subtract(qt, safe, out=w), out=w)
        total = _action_sum(w)
        if terms is not None:
            terms[1][t] = total
        with np.errstate(divide="ignore"):
            v[t] = safe + np.log(total)
        np.copyto(q_out[t].T, qt)
    return q_out, v


def _action_sum(w: np.ndarray) -> np.ndarray:
    """``(S,)`` the sum of ``w (9, S)``'s rows, added as numpy's pairwise sum adds a row of nine."""
    if len(w) != 9:
        return np.asarray(w.sum(axis=0))
    return np.asarray(((w[0] + w[1]) + (w[2] + w[3])) + ((w[4] + w[5]) + (w[6] + w[7])) + w[8])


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
    _require_rng(temperature, rng)
    s, path = int(start), [int(start)]
    for t in range(q.shape[0]):
        a = _choose(q[t, s], temperature, rng)
        if a == EXIT:
            break
        s = int(next_states[s, a])
        path.append(s)
    return np.asarray(path, dtype=np.int64)


def _fail(folder: Path, problem: str) -> ArtifactError:
    return ArtifactError(f"{folder}: {problem}; re-export it with `miracle export RUN --out {folder}`")


def _layers(weights: Any, prefix: str, n_inputs: int, folder: Path, n_out: int = 1) -> Layers:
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
    if not layers or expected_in != n_out:
        raise _fail(
            folder, f"{WEIGHTS_FILE} holds no complete {prefix!r} network ending in {n_out} output(s)"
        )
    return layers


def _require_rng(temperature: float, rng: np.random.Generator | None) -> None:
    if temperature > 0 and rng is None:
        raise ConfigError("rollout: temperature > 0 samples actions; pass rng=np.random.default_rng(seed)")


def _choose(q_row: np.ndarray, temperature: float, rng: np.random.Generator | None) -> int:
    if temperature == 0:
        return int(np.argmax(q_row))
    z = q_row / temperature
    p = np.exp(z - z.max())
    return int(rng.choice(N_ACTIONS, p=p / p.sum()))  # type: ignore[union-attr]


def causal_rollout(
    q_of: Any,
    keys: np.ndarray,
    next_states: np.ndarray,
    start: int,
    *,
    temperature: float = 0.0,
    rng: np.random.Generator | None = None,
) -> np.ndarray:
    """States from ``start`` where step ``t`` decides with ``q_of(keys[t])[t]``: the Q of a plan that holds
    the cue of step ``t`` for every later step (what an observer knows at ``t``), at the plan's step ``t``.

    ``q_of`` maps a cue key to its ``Q (H, S, 9)`` (callers cache it); ``keys (H,)`` one per step.
    """
    _require_rng(temperature, rng)
    s, path = int(start), [int(start)]
    for t in range(len(keys)):
        a = _choose(q_of(int(keys[t]))[t, s], temperature, rng)
        if a == EXIT:
            break
        s = int(next_states[s, a])
        path.append(s)
    return np.asarray(path, dtype=np.int64)


def unique_states(state: CueState) -> tuple[CueState, np.ndarray]:
    """The distinct snapped cues of ``state`` (first-seen order) and the key ``(T,)`` of each step."""
    rows = np.concatenate([state.u, state.bin[:, None]], axis=1)
    _, first, inverse = np.unique(rows, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    picks = first[order]
    return CueState(state.u[picks], state.bin[picks]), rank[inverse.reshape(-1)]


@dataclass(frozen=True)
class Decision:
    """The learned policy's decision at the robot's cell (contract C): ``stop`` (its most likely action
    there is the exit), ``p_exit`` (the exit's probability), ``waypoints (K, 2)`` (the most likely path to
    the exit, cell centres in metres, from the robot's cell) and ``next_xy`` (the next waypoint; None
    when stopping)."""

    stop: bool
    p_exit: float
    waypoints: np.ndarray
    next_xy: np.ndarray | None


Observation = Sightings | CueTrack | StimulusTrack | np.ndarray


@dataclass(frozen=True)
class Policy:
    """A loaded policy: its networks (by name), move costs per metre, the feature spec and the MDP
    settings."""

    meta: dict[str, Any]
    networks: dict[str, Layers]
    move_cost: np.ndarray  # (8,) nats per metre of each move

    @classmethod
    def load(cls, folder: Path) -> Policy:
        """Load and check ``folder``; a wrong version, missing file, hash mismatch or bad shape is refused."""
        folder = Path(folder)
        meta = _read_meta(folder)
        weights = read_weights(folder / WEIGHTS_FILE)
        move_cost = weights.get("move_cost", np.zeros(0))
        if move_cost.shape != (N_MOVES,):
            raise _fail(
                folder, f"{WEIGHTS_FILE} move_cost has shape {move_cost.shape}, expected ({N_MOVES},)"
            )
        try:
            spec = FeatureSpec.from_dict(meta["features"])
        except (KeyError, TypeError, ValueError, ConfigError) as err:
            raise _fail(folder, f"{POLICY_FILE} features are not a valid feature spec ({err})") from err
        if spec.kind == "sightings":
            p = spec.sightings.phi_out
            sizes = {n: (i or 2 * p + 2, o or p) for n, (i, o) in SIGHT_LAYERS.items()}
            networks = {n: _layers(weights, n, i, folder, o) for n, (i, o) in sizes.items()}
        else:
            networks = {
                name: _layers(weights, name, len(spec.inputs(name)), folder)
                for name in NETWORKS
                if spec.inputs(name)
            }
        used = {"move_cost"} | {
            f"{n}/{k}{i}" for n, ls in networks.items() for i in range(len(ls)) for k in "Wb"
        }
        extra = sorted(set(weights) - used)
        if extra:  # an array no network reads is not this artifact's (a swapped or tampered file)
            raise _fail(folder, f"{WEIGHTS_FILE} holds arrays a {spec.kind} policy does not use: {extra[:3]}")
        return cls(meta=meta, networks=networks, move_cost=move_cost.astype(np.float64))

    @property
    def features(self) -> FeatureSpec:
        return FeatureSpec.from_dict(self.meta["features"])

    @property
    def feature_kind(self) -> str:
        return str(self.meta["features"]["kind"])

    @property
    def seconds_per_step(self) -> float:
        """Wall seconds per model step (move), from the stay model of the training data."""
        return float(self.meta["features"]["seconds_per_step"])

    @property
    def horizon(self) -> int:
        return int(self.meta["mdp"]["horizon"])

    def grid(self, room_size_xy: tuple[float, float]) -> Grid:
        """The planning grid for a room of ``room_size_xy`` metres: the trained number of cells along its
        longer side."""
        return Grid.for_room(
            (float(room_size_xy[0]), float(room_size_xy[1])), int(self.meta["grid"]["cells"])
        )

    def move_costs(self, grid: Grid) -> np.ndarray:
        """``(8,)`` nats per move on ``grid`` (the costs per metre times each move's length)."""
        return np.asarray(self.move_cost * grid.cell_size_m * _MOVE_LENGTH)

    def _sight_rewards(self, grid: Grid, seen: Sightings, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``r, e (T, S)`` of plans made at ``times`` from the in-view sightings ``seen``."""
        spec = self.features.sightings
        plans = [plan_inputs(seen, float(t), grid, spec, seen.n_flies) for t in times]
        return reward_maps(self.networks, grid, spec, plans)

    def _circle_track(self, obs: Observation) -> CueTrack | StimulusTrack | np.ndarray:
        """What the circle kinds read: sightings become the first fly's in-view samples."""
        if isinstance(obs, Sightings):
            seen = obs.seen()
            first = seen.fly == 0
            return StimulusTrack(seen.t[first], seen.xy[first])
        return obs

    def observation_rewards(
        self, grid: Grid, obs: Observation, now: float | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """``r, e (S,)`` of a plan made at ``now`` from ``obs`` (sightings for the sightings kind; for the
        circle kinds also a cue track, a stimulus track or a point, as :meth:`cue_of` takes)."""
        if self.feature_kind == "sightings":
            if not isinstance(obs, Sightings):
                raise ConfigError(
                    "policy: a sightings policy reads Sightings (stages.common.nav.observation)"
                )
            seen = obs.seen()
            t = float(now) if now is not None else (float(obs.t[-1]) if len(obs) else 0.0)
            r, e = self._sight_rewards(grid, seen, np.array([t]))
            return r[0], e[0]
        state = cue_state(grid, self.cue_of(self._circle_track(obs), now), self.features)
        r, e = self.rewards(grid, CueState(state.u[-1:], state.bin[-1:]))
        return r[0], e[0]

    def decide(
        self,
        room_size_xy: tuple[float, float],
        xy: np.ndarray,
        sightings: Observation,
        now: float,
        blocked: np.ndarray | None = None,
    ) -> Decision:
        """The decision at ``xy`` (metres) at time ``now`` from what was seen up to then (module doc).
        ``blocked``: cells the robot may not enter (``(S,)`` or ``(ny, nx)`` bool), never planned into."""
        grid = self.grid(room_size_xy)
        r, e = self.observation_rewards(grid, sightings, now)
        nxt = grid.next_states()
        if blocked is not None:
            cells = np.asarray(blocked, dtype=bool).reshape(-1)
            if cells.shape != (grid.n_states,):
                raise ConfigError(f"decide: blocked has {cells.size} cells, the grid {grid.n_states}")
            nxt = np.where((nxt >= 0) & cells[np.maximum(nxt, 0)], -1, nxt)
        q, v = soft_value_iteration(r, e, self.move_costs(grid), nxt, self.horizon)
        s = int(grid.state_of(np.asarray(xy, dtype=np.float64).reshape(2)))
        p = np.exp(q[0, s] - v[0, s])
        path = grid.centres()[rollout(q, nxt, s)]
        stop = int(np.argmax(q[0, s])) == EXIT
        return Decision(
            stop=stop,
            p_exit=float(p[EXIT]),
            waypoints=path,
            next_xy=None if stop else path[min(1, len(path) - 1)],
        )

    def cue_of(self, cue: CueTrack | StimulusTrack | np.ndarray, now: float | None = None) -> CueTrack:
        """A :class:`CueTrack` from what the caller has: a cue track as is; a stimulus track's cue at
        ``now`` (default: its last sample); a point ``(2,)`` as a fully trusted centre (top spread bin)."""
        if isinstance(cue, CueTrack):
            return cue
        if isinstance(cue, StimulusTrack):
            t = float(cue.t[-1]) if now is None and len(cue) else float(now or 0.0)
            return cue_at(cue, t, self.features.cue)
        point = np.asarray(cue, dtype=np.float64).reshape(1, 2)
        spread = self.features.spread_edges_m[-1]
        return CueTrack(np.zeros(1), np.repeat(point[:, None, :], 3, axis=1), np.array([[0.0, spread, 1.0]]))

    def rewards(self, grid: Grid, state: CueState) -> tuple[np.ndarray, np.ndarray]:
        """``r, e (T, S)``: state and exit reward of every cell at each of ``state``'s snapped cues."""
        spec = self.features
        out = {}
        for name, layers in self.networks.items():
            if spec.is_cue_network(name):
                x = cue_inputs(grid, state, spec)
                out[name] = mlp_forward(layers, x.reshape(-1, x.shape[-1])).reshape(x.shape[:2])
            else:
                out[name] = np.broadcast_to(
                    mlp_forward(layers, cell_inputs(grid, spec.inputs(name))), (len(state.bin), grid.n_states)
                )
        r = out.get("reward", 0.0) + out.get("reward_cell", 0.0)
        return np.asarray(r), np.asarray(out["exit"])

    def reward_map(
        self, room_size_xy: tuple[float, float], cue: Observation, now: float | None = None
    ) -> np.ndarray:
        """``(ny, nx)`` reward of ending the episode in each cell, ``r(s) + e(s)``, from what was seen by
        ``now`` (a cue track: its first row)."""
        grid = self.grid(room_size_xy)
        if isinstance(cue, CueTrack):
            state = cue_state(grid, cue, self.features)
            r1, e1 = self.rewards(grid, CueState(state.u[:1], state.bin[:1]))
            return (r1[0] + e1[0]).reshape(grid.ny, grid.nx)
        r, e = self.observation_rewards(grid, cue, now)
        return (r + e).reshape(grid.ny, grid.nx)

    def plan(
        self,
        room_size_xy: tuple[float, float],
        start_xy: np.ndarray,
        cue: Observation,
        *,
        now: float | None = None,
        temperature: float = 0.0,
        rng: np.random.Generator | None = None,
        max_steps: int | None = None,
    ) -> np.ndarray:
        """``(K, 2)`` cell-centre waypoints (room frame, metres) from the start cell until the policy exits.

        ``cue``: a :class:`StimulusTrack` of what the robot saw (its cue at ``now``, default the last
        sample), a one-row :class:`CueTrack`, or a point ``(2,)`` taken as a known centre (circle kinds);
        :class:`Sightings` (every kind: the sightings kind reads them, the circle kinds the first fly's
        in-view samples); what was seen is held
        for every step of the plan (replan when more is seen). A :class:`CueTrack` with one row per step
        gives the time-varying reward of training instead. ``max_steps`` is the horizon in moves (default:
        the policy's trained horizon).
        """
        grid = self.grid(room_size_xy)
        horizon = self.horizon if max_steps is None else int(max_steps)
        if horizon < 1:
            raise ConfigError(f"plan: max_steps must be at least 1, got {max_steps}")
        if isinstance(cue, CueTrack) and self.feature_kind != "sightings":
            state = cue_state(grid, cue, self.features)
            r, e = self.rewards(grid, state)
            if len(state.bin) >= horizon:
                r, e = r[:horizon], e[:horizon]
            else:
                r, e = r[-1], e[-1]
        else:
            r, e = self.observation_rewards(grid, cue, now)
        nxt = grid.next_states()
        q, _ = soft_value_iteration(r, e, self.move_costs(grid), nxt, horizon)
        start = int(grid.state_of(np.asarray(start_xy, dtype=np.float64).reshape(2)))
        return grid.centres()[rollout(q, nxt, start, temperature, rng)]

    def causal_rollout(
        self,
        grid: Grid,
        start: int,
        track: StimulusTrack | Sightings,
        t0: float,
        *,
        temperature: float = 0.0,
        rng: np.random.Generator | None = None,
        replan_until: int | None = None,
    ) -> np.ndarray:
        """States of a replay from ``start`` (state index) where each step decides from the plan in force
        at its wall time (``t0 + t * seconds_per_step``): the circle cue of that step, or for the
        sightings kind the plan of its decision epoch (every ``replan_steps`` steps when a new in-view
        sighting arrived, as training; no new plan after step ``replan_until``, default the horizon's last:
        a logged episode ends, and nothing is seen after it), held for every later step
        (:func:`causal_rollout`)."""
        spec = self.features
        times = spec.step_times(t0, self.horizon)
        if spec.kind == "sightings":
            if not isinstance(track, Sightings):
                raise ConfigError("causal_rollout: a sightings policy replays Sightings")
            seen = track.seen()
            until = self.horizon - 1 if replan_until is None else int(replan_until)
            steps = epochs(seen.t, times, spec.sightings.replan_steps, until)
            uniq, keys = np.unique(steps, return_inverse=True)
            r, e = self._sight_rewards(grid, seen, times[uniq])
        else:
            obs = self._circle_track(track)
            cue = episode_cue(obs, times, spec)  # type: ignore[arg-type]
            distinct, keys = unique_states(cue_state(grid, cue, spec))
            r, e = self.rewards(grid, distinct)
        nxt = grid.next_states()
        costs = self.move_costs(grid)
        cache: dict[int, np.ndarray] = {}

        def q_of(k: int) -> np.ndarray:
            if k not in cache:
                cache[k] = soft_value_iteration(r[k], e[k], costs, nxt, self.horizon)[0]
            return cache[k]

        return causal_rollout(q_of, keys, nxt, start, temperature=temperature, rng=rng)


def _read_meta(folder: Path) -> dict[str, Any]:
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
        if isinstance(version, int) and version < POLICY_FORMAT_VERSION:
            msg += " (an older policy: re-train with `miracle train` and re-export)"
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
            raise _fail(folder, f"{name} does not match its sha256 in {POLICY_FILE} (modified or corrupt)")
    if WEIGHTS_FILE not in meta["files"]:
        raise _fail(folder, f"{POLICY_FILE} does not list {WEIGHTS_FILE}")
    return meta
