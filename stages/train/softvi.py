"""Maximum causal entropy IRL maths, batched over episodes in torch (each episode has its own reward map).

For episodes ``b`` with state reward ``r_{t,b}(s)``, exit reward ``e_{t,b}(s)`` (one map per step ``t``:
the reward follows the cue as it was at that step, ``stages.common.nav.reward_features``; a map without a step
axis is the same at every step) and a cost ``c_k`` per move type ``k`` (straight, diagonal; shared), the
finite-horizon soft Bellman recursion (``stages.common.nav.policy``) is

    V_t(s) = r_t(s) + logsumexp( [c_a + V_{t+1}(s + d_a)]_{a in moves}, e_t(s) ),   V_H = -inf,

with walls blocking moves off the grid (``c`` is ``(2,)``, shared, or ``(B, 2)``, one pair per episode or
plan: move costs per metre times each room's cell size), and the policy
``pi_t(a|s) = exp(Q_t(s, a) - V_t(s))``.
The logsumexp over the 8 neighbours is a 3 x 3 convolution in shifted exp space: with the episode's
``m_t = max_s V_{t+1}(s)``, ``w = exp(V_{t+1} - m_t)`` and the kernel ``K[1+dy, 1+dx] = exp(c_a)`` (zero
padding is the wall), ``V_t = r_t + m_t + log(conv(w, K) + exp(e_t - m_t))``. Values are kept as logs and the
shift keeps every exponent <= 0 (states more than ~700 nats below an episode's best are floored, which
changes nothing a forward pass can reach).

Forward pass from ``s_0``: ``D_0 = 1[s = s_0]``; with ``u_t = D_t / Z_t`` (``Z_t`` the convolution sum
above), ``D_{t+1} = w_t * convT(u_t, K)``, exits ``D_t(s) pi_t(exit|s) = u_t exp(e_t - m_t)``.

A demonstration ``s_0 -a_0-> ... s_L`` then exit has exact negative log-likelihood (the per-step terms
telescope) ``NLL = V_0(s_0) - [sum_{t<=L} r_t(s_t) + sum_{t<L} c_{a_t} + e_L(s_L)]``; its gradient is the
visitation difference per step: ``dNLL/dr_t(s) = D_t(s) - 1[s_t = s]``, ``dNLL/de_t(s) = expected - demo
exits at (t, s)``, ``dNLL/dc_k = expected - demo moves of type k`` (for a map without a step axis the steps
are summed). ``surrogate_loss`` has exactly this gradient, so
autograd carries it through the networks while the value iteration runs without autograd.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
import torch.nn.functional as F  # noqa: N812

from stages.common.nav.mdp import MOVE_TYPE, MOVES

__all__ = [
    "SoftVI",
    "Visitations",
    "demo_nll",
    "forward_visitations",
    "soft_values",
    "source_visitations",
    "surrogate_loss",
]

_FLOOR = 1e-300


def _ones() -> torch.Tensor:
    """``(2, 1, 3, 3)``: per move type, ones at each of its moves' offsets (symmetric, so the transposed
    convolution is the same convolution)."""
    k = torch.zeros(2, 1, 3, 3, dtype=torch.float64)
    for (dx, dy), kind in zip(MOVES, MOVE_TYPE.tolist(), strict=True):
        k[kind, 0, 1 + dy, 1 + dx] = 1.0
    return k


_ONES = _ones()


def _exp_cost(type_cost: torch.Tensor) -> torch.Tensor:
    """``(1 or B, 2, 1, 1)`` ``exp(c_k)`` from costs ``(2,)`` (shared) or ``(B, 2)`` (one pair per map)."""
    return torch.exp(type_cost.reshape(-1, 2))[:, :, None, None]


def _neighbours(w: torch.Tensor, ec: torch.Tensor) -> torch.Tensor:
    """``(B, 2, ny, nx)``: per move type, ``sum_a exp(c_a) w(s + d_a)`` over its moves (zero off the grid)."""
    return F.conv2d(w[:, None], _ONES.to(w.dtype), padding=1) * ec


@dataclass(frozen=True)
class SoftVI:
    """Soft values ``v (H+1, B, ny, nx)`` and the per-step pieces the forward pass reuses."""

    v: torch.Tensor
    w: torch.Tensor  # (H, B, ny, nx): exp(V_{t+1} - m_t)
    z: torch.Tensor  # (H, B, ny, nx): conv(w_t, K) + exp(e_t - m_t)
    ee: torch.Tensor  # (H, B, ny, nx): exp(e_t - m_t)
    straight: torch.Tensor  # (H, B, ny, nx): the straight moves' part of conv(w_t, K)
    ec: torch.Tensor  # (1 or B, 2, 1, 1): exp of the move-type costs
    per_step: bool = False  # the rewards had a step axis: visitations are kept per step


def _steps(x: torch.Tensor, horizon: int) -> torch.Tensor:
    """``(H, B, ny, nx)`` view of a map ``(B, ny, nx)`` (the same every step) or ``(H, B, ny, nx)``."""
    if x.dim() == 3:
        return x.unsqueeze(0).expand(horizon, *x.shape)
    if x.dim() != 4 or x.shape[0] != horizon:
        raise ValueError(
            f"softvi: reward maps must be (B, ny, nx) or ({horizon}, B, ny, nx), got {tuple(x.shape)}"
        )
    return x


def soft_values(r: torch.Tensor, e: torch.Tensor, type_cost: torch.Tensor, horizon: int) -> SoftVI:
    """The recursion of the module doc for maps ``r, e`` of ``(B, ny, nx)`` or ``(H, B, ny, nx)``;
    differentiable in all inputs."""
    per_step = r.dim() == 4 or e.dim() == 4
    rs, es = _steps(r, horizon), _steps(e, horizon)
    ec = _exp_cost(type_cost)
    if not (torch.is_grad_enabled() and any(x.requires_grad for x in (r, e, type_cost))):
        return _soft_values_filled(rs, es, ec, per_step)
    # last step: only the exit is left, V_{H-1} = r + e (shift m = max e, no moves)
    last = horizon - 1
    m = es[last].amax(dim=(1, 2), keepdim=True)
    ee = torch.exp(es[last] - m)
    zero = torch.zeros_like(rs[last])
    v = rs[last] + es[last]
    vs, ws, zs, ees, sts = (
        [torch.full_like(zero, float("-inf")), v],
        [zero],
        [ee.clamp_min(_FLOOR)],
        [ee],
        [zero],
    )
    for t in range(horizon - 2, -1, -1):
        m = v.amax(dim=(1, 2), keepdim=True)
        w = torch.exp(v - m)
        parts = _neighbours(w, ec)
        ee = torch.exp(es[t] - m)
        z = (parts[:, 0] + parts[:, 1] + ee).clamp_min(_FLOOR)
        v = rs[t] + m + torch.log(z)
        vs.append(v)
        ws.append(w)
        zs.append(z)
        ees.append(ee)
        sts.append(parts[:, 0])
    rev = lambda xs: torch.stack(xs[::-1])  # noqa: E731
    return SoftVI(rev(vs), rev(ws), rev(zs), rev(ees), rev(sts), ec, per_step)


def _soft_values_filled(rs: torch.Tensor, es: torch.Tensor, ec: torch.Tensor, per_step: bool) -> SoftVI:
    """:func:`soft_values` without autograd, written into preallocated tensors (no stacking)."""
    h = rs.shape[0]
    v = torch.empty((h + 1, *rs.shape[1:]), dtype=rs.dtype)
    w, z, ee, st = (torch.empty_like(rs) for _ in range(4))
    v[h] = float("-inf")
    m = es[h - 1].amax(dim=(1, 2), keepdim=True)
    ee[h - 1] = torch.exp(es[h - 1] - m)
    w[h - 1], st[h - 1] = 0.0, 0.0
    z[h - 1] = ee[h - 1].clamp_min(_FLOOR)
    v[h - 1] = rs[h - 1] + es[h - 1]
    for t in range(h - 2, -1, -1):
        m = v[t + 1].amax(dim=(1, 2), keepdim=True)
        torch.exp(v[t + 1] - m, out=w[t])
        parts = _neighbours(w[t], ec)
        torch.exp(es[t] - m, out=ee[t])
        z[t] = (parts[:, 0] + parts[:, 1] + ee[t]).clamp_min(_FLOOR)
        v[t] = rs[t] + m + torch.log(z[t])
        st[t] = parts[:, 0]
    return SoftVI(v, w, z, ee, st, ec, per_step)


def _inflow(u: torch.Tensor, ec: torch.Tensor) -> torch.Tensor:
    """``(B, ny, nx)`` flow into each cell from its neighbours: the transposed convolution, which for the
    symmetric move kernels is the convolution itself."""
    return _neighbours(u, ec).sum(dim=1)


@dataclass(frozen=True)
class Visitations:
    """Counts per episode: state visits and exits ``(B, ny, nx)`` (summed over steps) or ``(H, B, ny, nx)``
    (per step), and moves per type ``(B, 2)``."""

    states: torch.Tensor
    exits: torch.Tensor
    moves: torch.Tensor


def forward_visitations(sv: SoftVI, e: torch.Tensor, start: torch.Tensor) -> Visitations:  # noqa: ARG001
    """Expected visitations of the soft policy from flat start states ``start (B,)``; no autograd.

    (``e`` is kept for the callers' signature; the exit terms come from ``sv``.)

    Per step when the rewards had a step axis, else summed over steps. Move counts per type come from the
    value iteration's own convolution: the flow out of ``s`` along straight moves at step ``t`` is
    ``u_t(s) * straight_t(s)``.
    """
    with torch.no_grad():
        b, ny, nx = sv.w.shape[1:]
        d = torch.zeros(b, ny * nx, dtype=sv.w.dtype)
        d[torch.arange(b), start] = 1.0
        d = d.reshape(b, ny, nx)
        states, exits = [], []
        straight, moved = torch.zeros_like(d), torch.zeros_like(d)
        for t in range(sv.w.shape[0]):
            u = d / sv.z[t]
            states.append(d)
            exits.append(u * sv.ee[t])
            if t + 1 == sv.w.shape[0]:
                break
            straight += u * sv.straight[t]
            d = _inflow(u, sv.ec) * sv.w[t]
            moved += d
        n_straight = straight.sum(dim=(1, 2))
        moves = torch.stack([n_straight, moved.sum(dim=(1, 2)) - n_straight], dim=1)
        st, ex = torch.stack(states), torch.stack(exits)
        if not sv.per_step:
            st, ex = st.sum(dim=0), ex.sum(dim=0)
    return Visitations(st, ex, moves)


def source_visitations(sv: SoftVI, sources: torch.Tensor) -> Visitations:
    """Visitations summed over steps ``(B, ny, nx)`` of the soft policy with mass injected at every step:
    ``sources (H, B, ny, nx)`` (signed) is added to the state distribution at its step; no autograd.

    The forward pass is linear in the injected mass, so ``+1`` at ``(t, s)`` gives the gradient of
    ``V_t(s)`` in ``r``, ``e`` and the move-type costs (``stages.train.causal`` sums many such terms).
    """
    with torch.no_grad():
        d = sources[0].clone()
        states, exits = torch.zeros_like(d), torch.zeros_like(d)
        straight, moved = torch.zeros_like(d), torch.zeros_like(d)
        for t in range(sv.w.shape[0]):
            u = d / sv.z[t]
            states += d
            exits += u * sv.ee[t]
            if t + 1 == sv.w.shape[0]:
                break
            straight += u * sv.straight[t]
            flow = _inflow(u, sv.ec) * sv.w[t]
            moved += flow
            d = flow + sources[t + 1]
        n_straight = straight.sum(dim=(1, 2))
        moves = torch.stack([n_straight, moved.sum(dim=(1, 2)) - n_straight], dim=1)
    return Visitations(states, exits, moves)


def _total(x: torch.Tensor) -> torch.Tensor:
    """``(B,)`` sum of a ``(B, ny, nx)`` or ``(H, B, ny, nx)`` tensor over everything but the episode."""
    return x.sum(dim=(1, 2)) if x.dim() == 3 else x.sum(dim=(0, 2, 3))


def surrogate_loss(
    r: torch.Tensor, e: torch.Tensor, type_cost: torch.Tensor, expected: Visitations, demo: Visitations
) -> torch.Tensor:
    """Scalar whose gradient in ``r``, ``e``, ``type_cost`` is the summed NLL's (expected - demo counts)."""
    return (
        ((expected.states - demo.states) * r).sum()
        + ((expected.exits - demo.exits) * e).sum()
        + ((expected.moves - demo.moves) * type_cost.reshape(-1, 2)).sum()
    )


def demo_nll(
    r: torch.Tensor,
    e: torch.Tensor,
    type_cost: torch.Tensor,
    sv: SoftVI,
    *,
    start: torch.Tensor,
    demo: Visitations,
) -> torch.Tensor:
    """``(B,)`` exact NLL of each demonstration: ``V_0(s_0)`` minus the demonstration's return."""
    ret = _total(demo.states * r) + _total(demo.exits * e) + (demo.moves * type_cost.reshape(-1, 2)).sum(1)
    return sv.v[0].flatten(1)[torch.arange(start.shape[0]), start] - ret
