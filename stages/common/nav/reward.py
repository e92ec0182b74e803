"""The learned reward's inputs from the sightings themselves (``--features sightings``; numpy only, shared by
training and the robot). Nothing here fits a circle, averages positions or estimates a goal: the only
stimulus inputs are the in-view sightings' positions relative to each cell and their times; this module
imports nothing from ``stages.common.nav.belief`` (a test holds it to that).

**Plans at decision epochs.** A plan holds one observation state: the in-view sightings up to the wall
time of its model step. Training replans at decision epochs, as a robot does: at step 0 and then every
``replan_steps`` model steps when a new in-view sighting arrived since the last plan (:func:`epochs`).

**One plan's inputs** (:func:`plan_inputs`), per fly shown (in the trial's goal order; the network is
symmetric in the flies and in the sightings, so the order carries nothing):

- the fly's in-view sightings so far, at most ``max_per_fly``: beyond that an even spread over the seen
  ones by index (time-stratified, the first and the latest always kept);
- each sighting's position on a lattice of ``sub`` sub-cells per cell (``sub = 2``: 0.15-0.3 m in 6-12 m
  rooms), so every cell-to-sighting offset is a lattice point and the network ``phi`` runs once per room
  on the lattice (:func:`offset_table`; the robot computes the same numbers);
- each sighting's age at the plan (``now - t_i``) and time since the fly's first sighting
  (``t_i - t_first``), over ``TIME_SCALE_S``;
- the fly's count of in-view samples (``log1p(n) / log1p(1000)``) and whether it has any.

Out-of-view samples are part of the stream (``stages.common.nav.observation``) but their positions never
reach the network: the in-view flag masks them (a decision, docs/TRAINING.md: a person who looked away did
not see where the fly was).

**The network** (weights from ``stages.train.sightmodel``; :func:`reward_maps` is the numpy forward):
per fly ``f`` and cell ``s``, ``h_f(s)`` = the weighted mean and the weighted standard deviation of
``phi(s - p_i)`` over the fly's kept sightings, weights ``w = softmax_i(tau(age_i, since_i))`` (a learned,
time-dependent pooling: uniform weights give the mean of ``phi``, a peaked ``tau`` the first or the latest
sighting; the mean and standard deviation aggregators are those of principal neighbourhood aggregation,
Corso et al. 2020: with them "every sighting at the same distance from here" is a direct input, which a
mean alone would have to learn as a difference of squares), then ``[r_f(s), e_f(s)] = rho(h_f(s),
count_f)``; flies combine by ``logsumexp_f`` (symmetric); ``r(s) = logsumexp_f r_f(s) + wall(d_wall(s))``,
``e(s) = logsumexp_f e_f(s)``. Offsets, distances and the wall distance are in metres over
``FEATURE_SCALE_M``, so one network serves rooms of any size.

**What does not depend on the sightings** (:func:`static_maps`: ``phi`` over the room's offset table and
the wall term of every cell) is computed once per room grid and per network weights and kept (at most
``STATIC_ENTRIES`` of them, the least recently used dropped first). The key is the weights' contents (a
digest of every array's bytes), not their objects, so weights changed in place are never served stale.
A robot replanning in one room pays for them once per episode, not once per plan.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from schemas.errors import ConfigError
from stages.common.nav.mdp import FEATURE_SCALE_M, Grid
from stages.common.nav.observation import Sightings, ViewSpec

__all__ = [
    "STATIC_ENTRIES",
    "STD_EPS",
    "TIME_SCALE_S",
    "PlanInputs",
    "SightingSpec",
    "cell_index",
    "epochs",
    "mlp",
    "offset_table",
    "plan_inputs",
    "reward_maps",
    "sighting_index",
    "static_maps",
    "wall_inputs",
]

TIME_SCALE_S = 10.0
#: Added under the square root of the pooled variance (keeps its gradient finite at zero spread).
STD_EPS = 1e-6
_COUNT_SCALE = float(np.log1p(1000.0))
#: Rooms x weights whose :func:`static_maps` are kept.
STATIC_ENTRIES = 16

Layers = list[tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class SightingSpec:
    """Sizes of the sightings reward (stored in the policy artifact)."""

    max_per_fly: int = 16
    replan_steps: int = 6
    sub: int = 2
    phi_hidden: tuple[int, ...] = (32,)
    phi_out: int = 16
    tau_hidden: tuple[int, ...] = (16,)
    rho_hidden: tuple[int, ...] = (64, 64)
    view: ViewSpec = field(default_factory=ViewSpec)

    def __post_init__(self) -> None:
        ok = 1 <= self.max_per_fly <= 256 and 1 <= self.replan_steps <= 1000 and 1 <= self.sub <= 8
        if not ok or self.phi_out < 1 or not all(h >= 1 for h in (*self.phi_hidden, *self.rho_hidden)):
            raise ConfigError(f"sightings features: sizes out of range in {self}")

    def to_dict(self) -> dict[str, Any]:
        return {
            "max_per_fly": self.max_per_fly,
            "replan_steps": self.replan_steps,
            "sub": self.sub,
            "phi_hidden": list(self.phi_hidden),
            "phi_out": self.phi_out,
            "tau_hidden": list(self.tau_hidden),
            "rho_hidden": list(self.rho_hidden),
            "view": self.view.to_dict(),
            "time_scale_s": TIME_SCALE_S,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> SightingSpec:
        return cls(
            max_per_fly=int(data["max_per_fly"]),
            replan_steps=int(data["replan_steps"]),
            sub=int(data["sub"]),
            phi_hidden=tuple(int(x) for x in data["phi_hidden"]),
            phi_out=int(data["phi_out"]),
            tau_hidden=tuple(int(x) for x in data["tau_hidden"]),
            rho_hidden=tuple(int(x) for x in data["rho_hidden"]),
            view=ViewSpec.from_dict(data["view"]),
        )


@dataclass(frozen=True)
class PlanInputs:
    """One plan's inputs for ``F`` flies and ``M = max_per_fly`` slots: lattice positions ``q (F, M, 2)``
    int (sub-cells from the room's corner), times ``tf (F, M, 2)``, ``mask (F, M)``, ``count (F, 2)``."""

    q: np.ndarray
    tf: np.ndarray
    mask: np.ndarray
    count: np.ndarray


def epochs(seen_t: np.ndarray, step_times: np.ndarray, replan_steps: int, last: int) -> np.ndarray:
    """``(H,)`` the decision epoch (model step of the plan in force) of each step: a new plan at step 0 and
    at every ``replan_steps``-th step up to ``last`` when an in-view sighting arrived since the last plan."""
    h = len(step_times)
    plan = np.zeros(h, dtype=np.int64)
    current, seen_then = 0, int(np.searchsorted(seen_t, step_times[0], side="right"))
    for t in range(1, h):
        if t <= last and t % replan_steps == 0:
            now = int(np.searchsorted(seen_t, step_times[t], side="right"))
            if now > seen_then:
                current, seen_then = t, now
        plan[t] = current
    return plan


def _kept(n: int, m: int) -> np.ndarray:
    """Indices of at most ``m`` of ``n`` items, evenly spread by index (first and last kept)."""
    if n <= m:
        return np.arange(n)
    return np.unique(np.round(np.linspace(0, n - 1, m)).astype(np.int64))


def plan_inputs(seen: Sightings, now: float, grid: Grid, spec: SightingSpec, n_flies: int) -> PlanInputs:
    """The inputs of the plan made at ``now`` from in-view sightings ``seen`` (module doc)."""
    m = spec.max_per_fly
    q = np.zeros((n_flies, m, 2), dtype=np.int64)
    tf = np.zeros((n_flies, m, 2), dtype=np.float32)
    mask = np.zeros((n_flies, m), dtype=bool)
    count = np.zeros((n_flies, 2), dtype=np.float32)
    upto = seen.until(now)
    w, h = grid.room_size_xy
    size = np.array([w / (grid.nx * spec.sub), h / (grid.ny * spec.sub)])
    limit = np.array([grid.nx * spec.sub - 1, grid.ny * spec.sub - 1])
    for f in range(n_flies):
        rows = np.flatnonzero(upto.fly == f)
        if rows.size == 0:
            continue
        keep = rows[_kept(rows.size, m)]
        k = keep.size
        xy = upto.xy[keep]
        q[f, :k] = np.clip(np.floor((xy + np.array([w / 2, h / 2])) / size), 0, limit).astype(np.int64)
        t_first = upto.t[rows[0]]
        tf[f, :k, 0] = (now - upto.t[keep]) / TIME_SCALE_S
        tf[f, :k, 1] = (upto.t[keep] - t_first) / TIME_SCALE_S
        mask[f, :k] = True
        count[f] = (np.log1p(rows.size) / _COUNT_SCALE, 1.0)
    return PlanInputs(q, tf, mask, count)


def _width(grid: Grid, spec: SightingSpec) -> tuple[int, int, int, int]:
    """Lattice widths along x and y and the offsets of zero along x and y."""
    ox0, oy0 = grid.nx * spec.sub - 1, grid.ny * spec.sub - 1
    return 2 * ox0 + 1, 2 * oy0 + 1, ox0, oy0


def offset_table(grid: Grid, spec: SightingSpec) -> np.ndarray:
    """``(L, 3)`` float32 ``phi`` inputs of every cell-to-sighting offset of the lattice: ``dx, dy, dist``
    in metres over ``FEATURE_SCALE_M`` (cell centre minus the sighting's sub-cell centre)."""
    wx, wy, ox0, oy0 = _width(grid, spec)
    w, h = grid.room_size_xy
    sx, sy = w / (grid.nx * spec.sub), h / (grid.ny * spec.sub)
    oy, ox = np.meshgrid(np.arange(wy) - oy0, np.arange(wx) - ox0, indexing="ij")
    half = spec.sub / 2 - 0.5
    dx = (ox.ravel() + half) * sx / FEATURE_SCALE_M
    dy = (oy.ravel() + half) * sy / FEATURE_SCALE_M
    return np.stack([dx, dy, np.hypot(dx, dy)], axis=-1).astype(np.float32)


def cell_index(grid: Grid, spec: SightingSpec) -> np.ndarray:
    """``(S,)`` each cell's part of a lattice row (the row is ``cell_index[s] + sighting_index``)."""
    wx, _, _, _ = _width(grid, spec)
    iy, ix = np.divmod(np.arange(grid.n_states), grid.nx)
    return np.asarray(spec.sub * iy * wx + spec.sub * ix, dtype=np.int64)


def sighting_index(q: np.ndarray, grid: Grid, spec: SightingSpec) -> np.ndarray:
    """``(...)`` each sighting's part of a lattice row, from its lattice position ``q (..., 2)``."""
    wx, _, ox0, oy0 = _width(grid, spec)
    return np.asarray((oy0 - q[..., 1]) * wx + (ox0 - q[..., 0]), dtype=np.int64)


def wall_inputs(grid: Grid) -> np.ndarray:
    """``(S, 1)`` float32 distance from each cell centre to the nearest wall over ``FEATURE_SCALE_M``."""
    w, h = grid.room_size_xy
    c = grid.centres()
    near = np.minimum.reduce([c[:, 0] + w / 2, w / 2 - c[:, 0], c[:, 1] + h / 2, h / 2 - c[:, 1]])
    return (near / FEATURE_SCALE_M)[:, None].astype(np.float32)


def mlp(layers: Layers, x: np.ndarray) -> np.ndarray:
    """``(N, out)`` output of ``layers`` (ReLU between layers, linear last) on ``x (N, in)``."""
    h = np.asarray(x, dtype=np.float64)
    for i, (w, b) in enumerate(layers):
        h = h @ w + b
        if i < len(layers) - 1:
            h = np.maximum(h, 0.0)
    return h


def _lse(x: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """``logsumexp`` over axis 0 of ``x (F, S)`` where ``mask (F,)``."""
    x = x[mask]
    top = x.max(axis=0)
    return np.asarray(top + np.log(np.exp(x - top).sum(axis=0)))


def _digest(layers: Layers) -> bytes:
    """A digest of ``layers``' shapes, types and bytes: equal weights give equal digests."""
    h = hashlib.blake2b(digest_size=16)
    for pair in layers:
        for array in pair:
            a = np.ascontiguousarray(array)
            h.update(f"{a.dtype.str}{a.shape};".encode())
            h.update(a.tobytes())
    return h.digest()


_STATIC: OrderedDict[tuple[object, ...], tuple[np.ndarray, np.ndarray, np.ndarray]] = OrderedDict()


def static_maps(
    nets: dict[str, Layers], grid: Grid, spec: SightingSpec, *, cache: bool = True
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """What :func:`reward_maps` reads that does not depend on the sightings: ``phi`` over the lattice's
    offset table ``(L, P)``, :func:`cell_index` ``(S,)`` and the wall term ``(S,)`` (read-only arrays).
    With ``cache`` they are computed once per grid, lattice and ``phi``/``wall`` weights (module doc)."""
    key = (grid.room_size_xy, grid.cell_size_m, spec.sub, _digest(nets["phi"]), _digest(nets["wall"]))
    got = _STATIC.get(key) if cache else None
    if got is None:
        got = (
            mlp(nets["phi"], offset_table(grid, spec)),  # (L, P)
            cell_index(grid, spec),
            mlp(nets["wall"], wall_inputs(grid))[:, 0],
        )
        for a in got:
            a.flags.writeable = False
        if cache:
            _STATIC[key] = got
            while len(_STATIC) > STATIC_ENTRIES:
                _STATIC.popitem(last=False)
    elif cache:
        _STATIC.move_to_end(key)
    return got


def reward_maps(
    nets: dict[str, Layers],
    grid: Grid,
    spec: SightingSpec,
    plans: Sequence[PlanInputs],
    *,
    cache: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """``r, e (K, S)`` of ``plans`` on ``grid`` from the networks ``phi``, ``tau``, ``rho``, ``wall``
    (``cache``: take :func:`static_maps` from its store)."""
    table, cells, wall = static_maps(nets, grid, spec, cache=cache)
    rs, es = [], []
    for p in plans:
        n_f = p.mask.shape[0]
        shown = np.ones(n_f, dtype=bool)
        logits = mlp(nets["tau"], p.tf.reshape(-1, 2))[:, 0].reshape(p.mask.shape)
        logits = np.where(p.mask, logits, -np.inf)
        top = np.where(p.mask.any(axis=1), logits.max(axis=1), 0.0)
        wts = np.where(p.mask, np.exp(logits - top[:, None]), 0.0)
        wts = wts / np.maximum(wts.sum(axis=1, keepdims=True), 1e-300)  # (F, M); all zero for no sighting
        rows = sighting_index(p.q, grid, spec)[:, :, None] + cells[None, None, :]  # (F, M, S)
        feats = table[rows]
        mean = np.einsum("fm,fmsp->fsp", wts, feats)  # (F, S, P)
        var = np.einsum("fm,fmsp->fsp", wts, feats * feats) - mean * mean
        pooled = np.concatenate([mean, np.sqrt(np.clip(var, 0.0, None) + STD_EPS)], axis=-1)
        x = np.concatenate([pooled, np.broadcast_to(p.count[:, None, :], (*pooled.shape[:2], 2))], axis=-1)
        out = mlp(nets["rho"], x.reshape(-1, x.shape[-1])).reshape(n_f, grid.n_states, 2)
        rs.append(_lse(out[..., 0], shown) + wall)
        es.append(_lse(out[..., 1], shown))
    return np.stack(rs), np.stack(es)
