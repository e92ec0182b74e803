"""Peer side of ``bench_train``: the ``imitation`` package's tabular MCE IRL on our demos.

Runs in ``.venv-bench`` only (imitation is never a dependency of the project), standalone: it reads the
demos ``bench_train`` wrote (npz) and prints one JSON line ``{"epoch_s", "heldout_nll_per_move"}``.
imitation's ``mce_partition_fh`` / ``mce_occupancy_measures`` need one tabular MDP per reward map, so
each episode gets its own (same transitions, its own features); the loss and step are
``MCEIRL._train_step``'s, ``(D_cum - D_demo) . r`` with Adam, applied once per minibatch of episodes.
"""

from __future__ import annotations

import json
import sys
import time
from types import SimpleNamespace

import numpy as np
import torch
from imitation.algorithms.mce_irl import mce_occupancy_measures, mce_partition_fh

N_ACTIONS, EXIT = 9, 8


def _transitions(nxt: np.ndarray) -> np.ndarray:
    n = nxt.shape[0]
    t = np.zeros((n + 1, N_ACTIONS, n + 1))
    for s in range(n):
        for a in range(EXIT):
            t[s, a, nxt[s, a] if nxt[s, a] >= 0 else s] = 1.0  # a wall keeps the agent in place
        t[s, EXIT, n] = 1.0
    t[n, :, n] = 1.0
    return t


def _demo_om(states: np.ndarray, horizon: int, n: int) -> np.ndarray:
    path = states[states >= 0]
    om = np.zeros(n + 1)
    np.add.at(om, path, 1.0)
    om[n] += horizon + 1 - len(path)  # the absorbing state for the rest of the horizon
    return om


def main(path: str) -> None:
    torch.set_num_threads(1)
    torch.manual_seed(0)
    z = np.load(path)
    feats, nxt, states, actions = z["feats"], z["next_states"], z["states"], z["actions"]
    n_train, horizon, epochs, batch = (int(z[k]) for k in ("n_train", "horizon", "epochs", "batch"))
    n = nxt.shape[0]
    trans = _transitions(nxt)
    obs = torch.as_tensor(np.concatenate([feats, np.zeros((len(feats), 1, feats.shape[2]))], axis=1)).float()
    net = torch.nn.Sequential(
        torch.nn.Linear(feats.shape[2], 128),
        torch.nn.ReLU(),
        torch.nn.Linear(128, 128),
        torch.nn.ReLU(),
        torch.nn.Linear(128, 1),
    )
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)

    def env(i: int) -> SimpleNamespace:
        init = np.zeros(n + 1)
        init[states[i, 0]] = 1.0
        return SimpleNamespace(
            horizon=horizon,
            state_dim=n + 1,
            action_dim=N_ACTIONS,
            transition_matrix=trans,
            initial_state_dist=init,
        )

    def reward(i: int) -> torch.Tensor:
        r = net(obs[i])[:, 0]
        return torch.cat([r[:n], torch.zeros(1)])  # the absorbing state is worth 0

    oms = [_demo_om(states[i], horizon, n) for i in range(len(feats))]
    rng = np.random.default_rng(0)
    start = time.process_time()
    for _ in range(epochs):
        order = rng.permutation(n_train)
        for lo in range(0, n_train, batch):
            loss = torch.zeros(())
            for i in order[lo : lo + batch]:
                r = reward(int(i))
                _, d_cum = mce_occupancy_measures(env(int(i)), reward=r.detach().numpy().astype(np.float64))
                loss = loss + torch.dot(torch.as_tensor(d_cum - oms[i]).float(), r)
            opt.zero_grad()
            loss.backward()
            opt.step()
    epoch_s = (time.process_time() - start) / epochs
    total = count = 0.0
    with torch.no_grad():
        for i in range(n_train, len(feats)):
            _, _, pi = mce_partition_fh(env(i), reward=reward(i).numpy().astype(np.float64))
            k = int((actions[i] >= 0).sum())
            total -= float(np.log(pi[np.arange(k), states[i, :k], actions[i, :k]]).sum())
            count += k
    print(json.dumps({"epoch_s": epoch_s, "heldout_nll_per_move": total / count}))


if __name__ == "__main__":
    main(sys.argv[1])
