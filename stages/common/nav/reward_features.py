"""Reward inputs from the observer's cue, per model step (numpy only: training and the robot share it).

The reward at model step ``t`` for cell ``s`` is a function of ``s`` relative to the cue
(``stages.common.nav.belief``) at the wall time of step ``t``, nothing later and nothing from the goal. Model
steps are cell changes; the stay model maps them to wall time: step ``t`` happens ``t * seconds_per_step``
after the start, with ``seconds_per_step = dt / (1 - p_stay)`` (the mean time per move in the training
demonstrations). The same mapping serves the demonstration likelihood, the expected visitations and the
robot's plans.

The cue's reference point is ``centre`` (the circle fit of what was seen, the running mean while the arc
is too short). It is snapped to the cell that contains it (so every cell-to-cue offset is a whole number
of cells: training evaluates the networks once per batch on that lattice of offsets and gathers per step
and cell; the robot computes the same numbers directly). An end point is a cell centre, so the cell of the
cue is all a plan can use of its position; a finer lattice would put cue points on cell borders, where
they say nothing about which cell to end in. The cue's ``spread_m`` is put into bins (default two: under
or over 0.15 m, where ``CueSpec`` starts trusting the circle fit; the input is the bin's lower edge).
Every change of cell or bin is a new plan, so the bins are few. Before the first sample is seen the cue
is the room's centre cell in bin 0.

Networks and their inputs (``kind``; the default kind, ``sightings``, reads the sightings themselves and
has none of these inputs: ``stages.common.nav.reward``, whose sizes travel in ``sightings``):

- ``circle`` (formerly ``relative``; the ablation row): ``reward`` (cue offset ``dx, dy, dist`` over
  ``FEATURE_SCALE_M`` and the
  spread) + ``reward_cell`` (distance to the nearest wall); ``exit`` (the cue inputs);
- ``full``: as ``circle`` with the absolute position in ``reward_cell``;
- ``position``: the paper's, no stimulus at all: ``reward`` and ``exit`` of ``x, y`` (static).

``stimulus``: ``causal`` (the default, the cue at each step) or ``centre`` (an oracle reference: the
circle centre of the whole episode's track, given from the first step, i.e. about the goal).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from schemas.errors import ConfigError
from stages.common.nav.belief import CueSpec, CueTrack, StimulusTrack, cue_track
from stages.common.nav.mdp import FEATURE_SCALE_M, Grid, canonical_kind
from stages.common.nav.reward import SightingSpec

__all__ = [
    "CELL_INPUTS",
    "CUE_INPUTS",
    "NETWORKS",
    "STIMULUS_MODES",
    "CueState",
    "FeatureSpec",
    "cell_inputs",
    "cue_inputs",
    "cue_state",
    "episode_cue",
    "lattice_index",
    "lattice_inputs",
    "lattice_shape",
]

CUE_INPUTS = ("dx_cue", "dy_cue", "dist_cue", "spread_cue")
CELL_INPUTS = ("x_over_half_width", "y_over_half_depth", "dist_wall")
#: ``r = reward + reward_cell`` (a missing network adds nothing), ``e = exit``.
NETWORKS = ("reward", "reward_cell", "exit")
STIMULUS_MODES = ("causal", "centre")
_KIND_INPUTS: dict[str, dict[str, tuple[str, ...]]] = {
    "sightings": {},
    "circle": {"reward": CUE_INPUTS, "reward_cell": ("dist_wall",), "exit": CUE_INPUTS},
    "full": {"reward": CUE_INPUTS, "reward_cell": CELL_INPUTS, "exit": CUE_INPUTS},
    "position": {"reward": CELL_INPUTS[:2], "exit": CELL_INPUTS[:2]},
}


@dataclass(frozen=True)
class FeatureSpec:
    """Everything that turns a stimulus track into reward inputs (stored in the policy artifact)."""

    kind: str = "sightings"
    stimulus: str = "causal"
    seconds_per_step: float = 0.4
    spread_edges_m: tuple[float, ...] = (0.15,)
    cue: CueSpec = field(default_factory=CueSpec)
    sightings: SightingSpec = field(default_factory=SightingSpec)

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", canonical_kind(self.kind))
        if self.stimulus not in STIMULUS_MODES:
            raise ConfigError(f"features: stimulus {self.stimulus!r}; use one of {', '.join(STIMULUS_MODES)}")
        if not self.seconds_per_step > 0:
            raise ConfigError(f"features: seconds_per_step {self.seconds_per_step} must be positive")
        edges = self.spread_edges_m
        if any(b <= a for a, b in zip((0.0, *edges), edges, strict=False)):
            raise ConfigError(f"features: spread edges {edges} must be positive and increasing")

    def inputs(self, network: str) -> tuple[str, ...]:
        """Input names of ``network`` (empty: the kind has no such network)."""
        return _KIND_INPUTS[self.kind].get(network, ())

    def is_cue_network(self, network: str) -> bool:
        return bool(self.inputs(network)) and self.inputs(network)[0] in CUE_INPUTS

    @property
    def n_bins(self) -> int:
        return len(self.spread_edges_m) + 1

    def step_times(self, t0: float, horizon: int) -> np.ndarray:
        """Wall time of each of ``horizon`` model steps starting at ``t0`` (the stay model's mapping)."""
        return t0 + self.seconds_per_step * np.arange(horizon)

    def to_dict(self) -> dict[str, Any]:
        out = asdict(self)
        out["spread_edges_m"] = list(self.spread_edges_m)
        out["cue"] = self.cue.to_dict()
        out["sightings"] = self.sightings.to_dict()
        out["cue_point"] = "centre"
        out["scale_m"] = FEATURE_SCALE_M
        out["lattice"] = "cue snapped to its cell; spread_cue = lower edge of its spread bin"
        out["networks"] = {n: list(self.inputs(n)) for n in NETWORKS if self.inputs(n)}
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> FeatureSpec:
        return cls(
            kind=str(data["kind"]),
            stimulus=str(data["stimulus"]),
            seconds_per_step=float(data["seconds_per_step"]),
            spread_edges_m=tuple(float(x) for x in data["spread_edges_m"]),
            cue=CueSpec.from_dict(data["cue"]),
            sightings=SightingSpec.from_dict(data["sightings"]) if "sightings" in data else SightingSpec(),
        )


@dataclass(frozen=True)
class CueState:
    """The snapped cue per step: its cell ``u (T, 2)`` (``ix, iy``) and spread ``bin (T,)``."""

    u: np.ndarray
    bin: np.ndarray


def _cell(grid: Grid) -> np.ndarray:
    w, h = grid.room_size_xy
    return np.array([w / grid.nx, h / grid.ny])


def cue_state(grid: Grid, cue: CueTrack, spec: FeatureSpec) -> CueState:
    """The cue of ``cue`` (its ``centre`` point and spread) snapped to the lattice, per query time."""
    p = cue.point("centre")
    seen = np.all(np.isfinite(p), axis=1)
    u = grid.cell_xy(np.where(seen[:, None], p, 0.0))  # before the first sample: the room centre
    spread = np.where(seen, cue.scalar("spread_m"), 0.0)
    return CueState(u=u, bin=np.searchsorted(np.asarray(spec.spread_edges_m), spread, side="right"))


def _offset_inputs(
    ox: np.ndarray, oy: np.ndarray, b: np.ndarray, grid: Grid, spec: FeatureSpec
) -> np.ndarray:
    """Cue inputs (..., 4) float32 for offsets of ``ox, oy`` cells and spread bins ``b``."""
    step = _cell(grid)
    dx, dy = ox * step[0] / FEATURE_SCALE_M, oy * step[1] / FEATURE_SCALE_M
    lower = np.array([0.0, *spec.spread_edges_m])[b]
    return np.stack([dx, dy, np.hypot(dx, dy), lower * np.ones_like(dx)], axis=-1).astype(np.float32)


def _cell_u(grid: Grid) -> tuple[np.ndarray, np.ndarray]:
    """Cell index ``(S,)`` of every state along x and y."""
    iy, ix = np.divmod(np.arange(grid.n_states), grid.nx)
    return ix, iy


def cue_inputs(grid: Grid, state: CueState, spec: FeatureSpec) -> np.ndarray:
    """``(T, S, 4)`` cue inputs of every cell at each step of ``state`` (what the robot computes)."""
    cx, cy = _cell_u(grid)
    ox = cx[None, :] - state.u[:, :1]
    oy = cy[None, :] - state.u[:, 1:]
    return _offset_inputs(ox, oy, np.broadcast_to(state.bin[:, None], ox.shape), grid, spec)


def lattice_shape(grid: Grid, spec: FeatureSpec) -> tuple[int, int, int]:
    """``(bins, offsets along y, offsets along x)``: every offset a cell can have from a snapped cue."""
    return spec.n_bins, 2 * grid.ny - 1, 2 * grid.nx - 1


def lattice_inputs(grid: Grid, spec: FeatureSpec) -> np.ndarray:
    """``(bins * Oy * Ox, 4)`` cue inputs of the whole lattice, in :func:`lattice_index` order."""
    nb, oy_n, ox_n = lattice_shape(grid, spec)
    b, oy, ox = np.meshgrid(np.arange(nb), np.arange(oy_n), np.arange(ox_n), indexing="ij")
    ox, oy = ox - (grid.nx - 1), oy - (grid.ny - 1)
    return _offset_inputs(ox.ravel(), oy.ravel(), b.ravel(), grid, spec)


def lattice_index(grid: Grid, state: CueState, spec: FeatureSpec) -> np.ndarray:
    """``(T, S)`` row of :func:`lattice_inputs` holding each cell's inputs at each step."""
    _, oy_n, ox_n = lattice_shape(grid, spec)
    cx, cy = _cell_u(grid)
    ox = cx[None, :] - state.u[:, :1] + (grid.nx - 1)
    oy = cy[None, :] - state.u[:, 1:] + (grid.ny - 1)
    return (state.bin[:, None] * oy_n + oy) * ox_n + ox


def cell_inputs(grid: Grid, names: tuple[str, ...]) -> np.ndarray:
    """``(S, len(names))`` float32 per-cell inputs (:data:`CELL_INPUTS`)."""
    w, h = grid.room_size_xy
    c = grid.centres()
    near = np.minimum.reduce([c[:, 0] + w / 2, w / 2 - c[:, 0], c[:, 1] + h / 2, h / 2 - c[:, 1]])
    table = {
        "x_over_half_width": c[:, 0] / (w / 2),
        "y_over_half_depth": c[:, 1] / (h / 2),
        "dist_wall": near / FEATURE_SCALE_M,
    }
    return np.stack([table[n] for n in names], axis=-1).astype(np.float32)


def episode_cue(track: StimulusTrack, times: np.ndarray, spec: FeatureSpec) -> CueTrack:
    """The cue at ``times``: causal (:func:`cue_track`), or for ``stimulus="centre"`` the whole track's
    final cue held from the first step (the oracle reference row)."""
    if spec.stimulus == "causal" or len(track) == 0:
        return cue_track(track, times, spec.cue)
    last = cue_track(track, track.t[-1:], spec.cue)
    n = len(np.asarray(times).reshape(-1))
    return CueTrack(
        times=np.asarray(times, dtype=np.float64).reshape(-1),
        points=np.repeat(last.points, n, axis=0),
        scalars=np.repeat(last.scalars, n, axis=0),
    )
