"""Where the fold IRL models lose or win against behaviour cloning, decision by decision.

    python scripts/irl_bc_decisions.py RUN DATASET --out DIR [--folds 0,1,2,3,4] [--split test|validation]

For each cross-validation fold ``K`` of the training run ``RUN`` (``miracle train DATASET --out RUN``; repeat
0, the main curriculum order) the jobs are planned as training plans them (``stages.train.run.plan_jobs``:
the same people, episodes and episode order), the fold's IRL model is read from its last checkpoint and BC
is retrained for the fold exactly as ``stages/train/jobs.py`` trains it (same data, settings and seed: its
best epoch should equal ``metrics.json``'s ``folds[K].bc_best_epoch``, its held-out NLL ``scores.json``'s).
Every decision (each move and the exit) of the fold's scored held-out episodes (``test``) and of its
validation people's (``validation``) gets the log-probabilities of all nine actions under both models.

Writes ``DIR/bc_fold-K.npz`` (the retrained BC) and ``DIR/decisions_fold-K.npz`` (the decisions, both
splits), reused when present and made from the same run, data and fold; then ``DIR/table.txt`` and
``DIR/table.json``: the NLL per decision of IRL and BC and IRL - BC by decision kind (move / exit), phase
(before / after the first sighting), progress, heading persistence, model step, episode length, end-to-goal
distance and wall distance, each with a 95% interval that resamples the split's people
(``stages.train.stats.ratio_ci``) and its share of the total IRL - BC per decision. Run it niced with
``OMP_NUM_THREADS=1``: each fold's BC takes a few CPU minutes.
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
from collections.abc import Sequence
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from schemas.errors import MiracleError
from stages.common.io.atomic import atomic_open, atomic_write_json, atomic_write_text
from stages.common.io.hashing import sha256_file
from stages.common.nav.mdp import EXIT, Grid
from stages.common.nav.policy import read_weights
from stages.train.bc import BCModel, bc_arrays, load_bc
from stages.train.config import TrainConfig
from stages.train.curriculum import curriculum_stages
from stages.train.data import seconds_per_step
from stages.train.demos import Demo
from stages.train.evaluate import CausalPlans, causal_plans
from stages.train.jobs import FoldJob, job_bc, new_model
from stages.train.kinds import encode_for
from stages.train.loading import load_demos
from stages.train.run import plan_jobs
from stages.train.stats import ratio_ci

FORMAT = 1  # bump when the cached files' content changes
SPLITS = ("test", "validation")
COLUMNS = ("t", "n_moves", "act", "prev", "seen_now", "d_end", "d_goal", "d_wall", "episode", "person")


class InputError(MiracleError):
    """A bad input: the message names the file and the problem."""


def warn(msg: str) -> None:
    tqdm.write(f"irl_bc_decisions: warning: {msg}", file=sys.stderr)


def _json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"{path}: missing") from None
    except (OSError, ValueError) as err:
        raise InputError(f"{path}: unreadable ({err})") from None


def run_config(run: Path, dataset: Path) -> TrainConfig:
    """The run's training config (``RUN/run_record.json``) on ``dataset``, its output folder ``run``."""
    where = run / "run_record.json"
    record = _json(where)
    given = record.get("config") if isinstance(record, dict) else None
    if not isinstance(given, dict):
        raise InputError(f"{where}: no training config (not a `miracle train` run?)")
    known = {f.name for f in fields(TrainConfig)}
    dropped = sorted(set(given) - known)
    if dropped:
        warn(f"{where}: settings this code does not know, ignored: {dropped}")
    c = {k: v for k, v in given.items() if k in known}
    c |= {"dataset": dataset, "out": run, "hidden": tuple(c.get("hidden", ())), "progress": False}
    c |= {"workers": 1}
    try:
        return TrainConfig(**c)
    except (TypeError, ValueError) as err:
        raise InputError(f"{where}: config does not build ({err})") from None


@dataclass(frozen=True)
class Fold:
    """One fold's job with what the script adds: the spec with its seconds per step, the run's record."""

    k: int
    job: FoldJob
    spec: Any
    record: dict[str, Any]

    @property
    def plan(self) -> str:
        """What the fold's models are made from (the prefix of the fold's checkpoint fingerprints)."""
        return f"{self.job.fingerprint}:{self.job.label}:{self.spec.seconds_per_step:.9f}"

    def split(self, name: str) -> list[Demo]:
        """The split's scored episodes (within the horizon), in the job's order."""
        demos = self.job.test if name == "test" else self.job.validation
        return [d for d in demos if d.n_moves < self.job.fit.horizon]


def plan_folds(config: TrainConfig, dataset: Path, metrics: dict[str, Any], wanted: list[int]) -> list[Fold]:
    """The run's repeat-0 folds of the main order, checked against ``metrics.json``."""
    demos, grid, _ = load_demos(
        dataset,
        cells=config.grid_cells,
        view=config.feature_spec().sightings.view,
        dt=config.dt,
        workers=1,
        progress=True,
    )
    manifest_sha = sha256_file(dataset / "manifest.json")
    if manifest_sha != metrics.get("dataset", {}).get("manifest_sha256"):
        warn(f"{dataset / 'manifest.json'}: not the manifest the run trained on")
    jobs = {j.label: j for j in plan_jobs(config, demos, grid, manifest_sha)}
    tested = metrics["cv"]["repeats"]["test_participants"][0]
    out = []
    for k in wanted:
        job = jobs.get(f"{config.curriculum}/fold-{k}")
        if job is None:
            raise InputError(f"--folds: the run has no fold {k} (folds 0-{config.folds - 1})")
        if sorted({d.participant for d in job.test}) != sorted(tested[k]):
            raise InputError(f"metrics.json: fold {k}'s test people differ from this plan's")
        record = next(f for f in metrics["folds"] if f["fold"] == k and f["order"] == config.curriculum)
        spec = replace(job.spec, seconds_per_step=seconds_per_step(job.train, job.dt))
        if abs(spec.seconds_per_step - record["seconds_per_step"]) > 1e-6:
            warn(f"fold {k}: seconds per step {spec.seconds_per_step} != the run's")
        out.append(Fold(k, job, spec, record))
    return out


def irl_model(fold: Fold) -> tuple[Any, Path]:
    """The fold's IRL model from its last curriculum stage's checkpoint, and the checkpoint."""
    job = fold.job
    train = [d for d in job.train if d.n_moves < job.fit.horizon]
    last = len(curriculum_stages(job.order, [d.tier for d in train if d.tier is not None]))
    path = job.folder / f"stage_{last}.npz"
    if not path.is_file():
        raise InputError(f"{path}: missing (the run's fold {fold.k} did not finish?)")
    meta = _json(path.with_suffix(".json"))
    if not str(meta.get("fingerprint", "")).startswith(fold.plan + ":"):
        warn(f"{path}: trained from another config, data or code than this plan")
    model = new_model(fold.spec, job.init, job.hidden)
    model.load_arrays(read_weights(path), str(path))
    return model, path


def _meta(path: Path) -> dict[str, Any] | None:
    try:
        with np.load(path, allow_pickle=False) as z:
            return dict(json.loads(z["meta"].tobytes().decode()))
    except (OSError, KeyError, ValueError):
        return None


def _save(path: Path, arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> None:
    text = json.dumps(meta, sort_keys=True).encode()  # as bytes: read_weights reads numbers only
    members: dict[str, Any] = {**arrays, "meta": np.frombuffer(text, dtype=np.uint8)}
    with atomic_open(path) as f:
        np.savez(f, **members)


def fold_bc(fold: Fold, out: Path) -> tuple[BCModel, int, Path]:
    """The fold's BC as jobs.py trains it (or its saved copy from the same plan) and its best epoch."""
    job, horizon = fold.job, fold.job.fit.horizon
    path = out / f"bc_fold-{fold.k}.npz"
    key = {"format": FORMAT, "plan": fold.plan}
    val = fold.split("validation")
    val_data = encode_for(val, job.grid, fold.spec, horizon) if val else None
    meta = _meta(path) if path.is_file() else None
    if meta is not None and meta.get("key") == key:
        model = load_bc(
            read_weights(path),
            encode_for(fold.split("test"), job.grid, fold.spec, horizon),
            job.hidden,
            str(path),
        )
        return model, int(meta["best_epoch"]), path
    train = [d for d in job.train if d.n_moves < horizon]
    tqdm.write(f"fold {fold.k}: behaviour cloning of {len(train)} episodes, at most {job.bc_epochs} epochs")
    validation = (val, val_data) if val_data is not None else None
    model, epoch = job_bc(job, fold.spec, train, validation, progress=True)
    _save(path, bc_arrays(model), {"key": key, "best_epoch": epoch})
    return model, epoch, path


def _covariates(demos: Sequence[Demo], grid: Grid, sps: float) -> dict[str, list[Any]]:
    """Per decision: step, episode length, action, previous action, whether anything was in view by then,
    distances to the episode's end, to the goal and to the nearest wall, episode and person."""
    cols: dict[str, list[Any]] = {k: [] for k in COLUMNS}
    for d in demos:
        g = d.grid or grid
        centres = g.centres()
        acts = [*d.moves.tolist(), EXIT]
        end = centres[d.states[-1]]
        w, h = g.room_size_xy
        seen = d.sightings.seen().t if d.sightings is not None else np.zeros(0)
        for t, a in enumerate(acts):
            x, y = centres[d.states[t]]
            cols["t"].append(t)
            cols["n_moves"].append(d.n_moves)
            cols["act"].append(a)
            cols["prev"].append(acts[t - 1] if t > 0 else -1)
            cols["seen_now"].append(bool(np.any(seen <= d.t0 + sps * t)))
            cols["d_end"].append(float(np.hypot(x - end[0], y - end[1])))
            goal = d.goal_xy
            cols["d_goal"].append(np.nan if goal is None else float(np.hypot(x - goal[0], y - goal[1])))
            cols["d_wall"].append(float(min(w / 2 - abs(x), h / 2 - abs(y))))  # centres: origin mid-room
            cols["episode"].append(d.episode_id)
            cols["person"].append(d.participant)
    return cols


def _log_probs(
    plans: CausalPlans, *, bc: BCModel, data: Any, demos: Sequence[Demo], rows: Sequence[int], bar: tqdm
) -> tuple[np.ndarray, np.ndarray]:
    """``(D, 9)`` IRL and BC log-probabilities of every decision of ``demos`` (rows ``rows`` of ``data``)."""
    irl, bcs = [], []
    with torch.no_grad():
        for i, d in zip(rows, demos, strict=True):
            n = d.n_moves + 1
            for t in range(n):
                s = int(d.states[t])
                irl.append(plans.q(i, t, s) - plans.v[t, int(plans.keys[i][t]), s])
            st = torch.as_tensor(d.states[:n], dtype=torch.long)
            feats = bc.features(data, torch.full((n,), i), torch.arange(n), st)
            bcs.append(bc.log_probs(feats, st).double().numpy())
            bar.update()
    return np.stack(irl).astype(np.float64), np.concatenate(bcs)


def fold_decisions(fold: Fold, out: Path) -> dict[str, Any]:
    """The fold's decisions of both splits (``DIR/decisions_fold-K.npz``, reused if made from the same)."""
    path = out / f"decisions_fold-{fold.k}.npz"
    bc, epoch, bc_path = fold_bc(fold, out)
    model, checkpoint = irl_model(fold)
    key = {
        "format": FORMAT,
        "plan": fold.plan,
        "checkpoint_sha256": sha256_file(checkpoint),
        "bc_sha256": sha256_file(bc_path),
    }
    meta = _meta(path) if path.is_file() else None
    if meta is not None and meta.get("key") == key:
        with np.load(path, allow_pickle=False) as z:
            return {n: z[n] for n in z.files} | {"bc_best_epoch": epoch}
    job, horizon = fold.job, fold.job.fit.horizon
    arrays: dict[str, np.ndarray] = {}
    splits = {s: fold.split(s) for s in SPLITS}
    with tqdm(total=sum(map(len, splits.values())), desc=f"fold {fold.k}: decisions", unit="ep") as bar:
        for name, demos in splits.items():
            # the test episodes encoded as evaluate.py encodes them (all of job.test), validation as jobs.py
            every = job.test if name == "test" else demos
            rows = [i for i, d in enumerate(every) if d.n_moves < horizon]
            if not demos:
                continue
            data = encode_for(every, job.grid, fold.spec, horizon)
            irl, bcs = _log_probs(
                causal_plans(model, data), bc=bc, data=data, demos=demos, rows=rows, bar=bar
            )
            cols = _covariates(demos, job.grid, fold.spec.seconds_per_step)
            arrays |= {f"{name}/{k}": np.asarray(v) for k, v in cols.items()}
            arrays[f"{name}/irl"], arrays[f"{name}/bc"] = irl, bcs
    _save(path, arrays, {"key": key})
    return arrays | {"bc_best_epoch": epoch}


def check_scores(run: Path, folds: dict[int, dict[str, Any]]) -> list[str]:
    """Lines comparing each fold's test-episode NLL with ``RUN/scores.json`` (what evaluate.py scored)."""
    record = _json(run / "scores.json")
    scored = {
        (r["episode"], m): r["models"][m]["nll"]
        for r in record["episodes"]
        if r["repeat"] == 0 and r["scored_nll"]
        for m in ("irl", "bc")
        if "nll" in r["models"].get(m, {})
    }
    lines = []
    for k, z in folds.items():
        if "test/episode" not in z:
            continue
        ep, act = z["test/episode"], z["test/act"]
        gap = {}
        for m in ("irl", "bc"):
            nll = -z[f"test/{m}"][np.arange(len(act)), act]
            per = {e: float(nll[ep == e].sum()) for e in np.unique(ep)}
            gap[m] = max((abs(v - scored[(e, m)]) for e, v in per.items() if (e, m) in scored), default=None)
        lines.append(
            f"fold {k}: max |episode NLL - scores.json| IRL {gap['irl']:.2e}, BC {gap['bc']:.2e} nats"
            if None not in gap.values()
            else f"fold {k}: scores.json has no NLL of these episodes"
        )
    return lines


# --- the table ---------------------------------------------------------------------------------------


def pooled(folds: dict[int, dict[str, Any]], split: str) -> dict[str, np.ndarray]:
    """The split's decisions of every fold, one array per column (plus ``fold``)."""
    have = {k: z for k, z in folds.items() if f"{split}/t" in z}
    if not have:
        raise InputError(f"--split {split}: no scored episodes in the folds asked for")
    out = {c: np.concatenate([z[f"{split}/{c}"] for z in have.values()]) for c in (*COLUMNS, "irl", "bc")}
    out["fold"] = np.concatenate([np.full(len(z[f"{split}/t"]), k) for k, z in have.items()])
    return out


def _nll(logp: np.ndarray, act: np.ndarray) -> np.ndarray:
    return -logp[np.arange(len(act)), act]


def _stay(logp: np.ndarray) -> np.ndarray:
    """``-log(1 - p(exit))``: the part of a move's NLL that says 'not exiting'."""
    return -np.log1p(-np.exp(logp[:, EXIT]))


def _cell(
    name: str, group: str, sel: np.ndarray, *, a: np.ndarray, b: np.ndarray, person: np.ndarray
) -> dict[str, Any]:
    n = int(sel.sum())
    cell: dict[str, Any] = {"cell": name, "group": group, "n": n}
    if n == 0:
        return cell | {"irl": None, "bc": None, "diff": None, "ci95": None, "share": 0.0}
    diff = a - b
    num: dict[str, float] = {}
    den: dict[str, float] = {}
    for p, x in zip(person[sel], diff[sel], strict=True):
        num[p] = num.get(p, 0.0) + float(x)
        den[p] = den.get(p, 0.0) + 1.0
    ci = ratio_ci(num, den, np.random.default_rng(0))["ci95"]  # one draw per cell: cells do not interact
    return cell | {
        "irl": round(float(a[sel].mean()), 6),
        "bc": round(float(b[sel].mean()), 6),
        "diff": round(float(diff[sel].mean()), 6),
        "ci95": ci,
        "share": round(float(diff[sel].sum() / len(a)), 6),
    }


def _bins(horizon: int) -> tuple[list[tuple[int, int]], list[tuple[int, int]]]:
    """Model-step bins (0-5, 6-11, 12-23, 24-35, 36-47 at horizon 48) and episode-length quarters."""
    steps = [0, horizon // 8, horizon // 4, horizon // 2, 3 * horizon // 4, horizon]
    quarters = [0, horizon // 4, horizon // 2, 3 * horizon // 4, horizon]
    return _pairs(steps), _pairs(quarters)


def _pairs(edges: list[int]) -> list[tuple[int, int]]:
    return [(lo, hi) for lo, hi in itertools.pairwise(edges) if hi > lo]


def table(d: dict[str, np.ndarray], horizon: int) -> dict[str, Any]:
    """Every cell (IRL and BC NLL per decision, IRL - BC with its interval and share) and the extras."""
    act, t, n, person = d["act"], d["t"], d["n_moves"], d["person"]
    a, b = _nll(d["irl"], act), _nll(d["bc"], act)
    move, ex = act != EXIT, act == EXIT
    frac = t / np.maximum(n, 1)  # moves: t in 0..n-1
    same = (act == d["prev"]) & move & (t > 0)
    togo = n - t
    steps, quarters = _bins(horizon)
    goal_bins = ((0, 0.5), (0.5, 1.5), (1.5, 99))
    sel: list[tuple[str, str, np.ndarray]] = [
        ("all decisions", "all", np.ones_like(move)),
        ("move", "kind", move),
        ("exit", "kind", ex),
        ("move, nothing in view yet", "phase", move & ~d["seen_now"]),
        ("move, sightings present", "phase", move & d["seen_now"]),
        ("move, first third", "progress", move & (frac < 1 / 3)),
        ("move, middle third", "progress", move & (frac >= 1 / 3) & (frac < 2 / 3)),
        ("move, last third", "progress", move & (frac >= 2 / 3)),
        ("move, <1 m from end", "progress", move & (d["d_end"] < 1)),
        ("move, 1-3 m from end", "progress", move & (d["d_end"] >= 1) & (d["d_end"] < 3)),
        ("move, >3 m from end", "progress", move & (d["d_end"] >= 3)),
        ("first move (t=0)", "heading", move & (t == 0)),
        ("move repeats previous", "heading", same),
        ("move changes heading", "heading", move & ~same & (t > 0)),
        *[(f"move at t {lo}-{hi - 1}", "step", move & (t >= lo) & (t < hi)) for lo, hi in steps],
        *[
            (
                f"exit, end {lo}-{hi} m from goal",
                "exit by goal",
                ex & (d["d_goal"] >= lo) & (d["d_goal"] < hi),
            )
            for lo, hi in goal_bins
        ],
        *[
            (
                f"move <=3 to go, {lo}-{hi} m from goal",
                "exit by goal",
                move & (togo <= 3) & (d["d_goal"] >= lo) & (d["d_goal"] < hi),
            )
            for lo, hi in goal_bins
        ],
    ]
    for lo, hi in quarters:
        length = (n >= lo) & (n < hi)
        sel += [(f"episode {lo}-{hi - 1} moves", "length", length), ("  its exit", "length", length & ex)]
    sel += [
        ("move <0.5 m from a wall", "wall", move & (d["d_wall"] < 0.5)),
        ("move >=0.5 m from a wall", "wall", move & (d["d_wall"] >= 0.5)),
    ]
    cells = [_cell(name, group, s.astype(bool), a=a, b=b, person=person) for name, group, s in sel]
    late = move & (t >= horizon // 2)
    parts = {}
    for lab, lp in (("irl", d["irl"]), ("bc", d["bc"])):
        stay, nll = _stay(lp), _nll(lp, act)
        parts[lab] = {
            "move_not_exit": round(float(stay[move].mean()), 6),
            "move_direction": round(float((nll - stay)[move].mean()), 6),
            "exit": round(float(nll[ex].mean()), 6),
            "late_move_not_exit": round(float(stay[late].mean()), 6) if late.any() else None,
            "late_move_direction": round(float((nll - stay)[late].mean()), 6) if late.any() else None,
            "late_mean_p_exit": round(float(np.exp(lp[late, EXIT]).mean()), 6) if late.any() else None,
        }
    hazard = []
    for lo, hi in ((0, 1), (1, 2), (2, 4), (4, 8), (8, 16), (16, horizon)):
        s = (togo >= lo) & (togo < hi)
        if s.any():
            hazard.append(
                {"to_go": [lo, hi - 1], "n": int(s.sum())}
                | {m: round(float(np.exp(d[m][s, EXIT]).mean()), 6) for m in ("irl", "bc")}
            )
    q = [0.5, 0.9, 0.99]
    quant = (
        {m: np.round(np.quantile(x[ex], q), 4).tolist() for m, x in (("irl", a), ("bc", b))}
        if ex.any()
        else {}
    )
    return {
        "people": len(set(person.tolist())),
        "episodes": len(set(zip(d["fold"].tolist(), d["episode"].tolist(), strict=True))),
        "cells": cells,
        "nll_parts": parts,
        "late_from_step": horizon // 2,
        "exit_hazard": hazard,
        "exit_nll_quantiles": {"q": q, **quant},
    }


def _row(c: dict[str, Any]) -> str:
    if not c["n"]:
        return f"{c['cell']:<38} {0:>6}"
    lo, hi = c["ci95"]
    return (
        f"{c['cell']:<38} {c['n']:>6} {c['irl']:>7.3f} {c['bc']:>7.3f} {c['diff']:>+8.3f} "
        f"[{lo:+.3f}, {hi:+.3f}] {c['share']:>+8.4f}"
    )


def table_text(tab: dict[str, Any], split: str, epochs: list[str], checks: list[str]) -> str:
    heads = {
        "all": "",
        "kind": "(a) decision kind",
        "phase": "(b) before / after the first sighting (the human's time of the model step)",
        "progress": "(c) progress: share of the episode's moves, distance to the episode's end",
        "heading": "(d) heading persistence",
        "step": "(e) model step t (moves)",
        "exit by goal": "(f) exits and the last moves by the human's end-to-goal distance (wrong stops)",
        "length": "(g) episode length (all decisions of episodes with that many moves)",
        "wall": "(h) distance to the nearest wall (moves)",
    }
    lines = [
        f"split {split}: {tab['people']} people, {tab['episodes']} episodes; NLL in nats per decision",
        f"{'cell':<38} {'n':>6} {'IRL':>7} {'BC':>7} {'IRL-BC':>8} {'95% CI (people)':<18} {'share':>8}",
    ]
    group = None
    for c in tab["cells"]:
        if c["group"] != group and heads[c["group"]]:
            lines.append(heads[c["group"]])
        group = c["group"]
        lines.append(_row(c))
    lines.append("share: the cell's IRL - BC summed, over all decisions (the shares of a partition add up)")
    lines.append("move NLL = 'not exiting' -log(1 - p_exit) + 'which direction | moving':")
    late = tab["late_from_step"]
    for m, p in tab["nll_parts"].items():
        late_txt = (
            f"; moves at t >= {late}: not-exit {p['late_move_not_exit']:.3f} direction "
            f"{p['late_move_direction']:.3f} mean p(exit) {p['late_mean_p_exit']:.3f}"
            if p["late_move_not_exit"] is not None
            else ""
        )
        lines.append(
            f"  {m.upper():<3} not-exit {p['move_not_exit']:.3f} direction {p['move_direction']:.3f} "
            f"exit {p['exit']:.3f}{late_txt}"
        )
    lines.append("exit hazard by moves to go (the human's step counted back from the exit): mean p(exit)")
    for h in tab["exit_hazard"]:
        lo, hi = h["to_go"]
        lines.append(f"  {lo:>2}-{hi:<2} to go: n {h['n']:>5}  IRL {h['irl']:.3f}  BC {h['bc']:.3f}")
    q = tab["exit_nll_quantiles"]
    if "irl" in q:
        lines.append(f"exit NLL quantiles {q['q']}: IRL {q['irl']} BC {q['bc']}")
    return "\n".join([*lines, *epochs, *checks]) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "run", type=Path, help="training run folder (metrics.json, checkpoints/, run_record.json)"
    )
    ap.add_argument("dataset", type=Path, help="the dataset the run trained on")
    ap.add_argument("--out", type=Path, required=True, help="output folder")
    ap.add_argument("--folds", default=None, help="comma-separated fold indices (default: every fold)")
    ap.add_argument("--split", choices=("test", "validation"), default="test")
    args = ap.parse_args(argv)
    torch.set_num_threads(1)
    try:
        if args.out.resolve() == args.run.resolve() or args.run.resolve() in args.out.resolve().parents:
            raise InputError(f"{args.out}: --out must lie outside the run folder")
        metrics = _json(args.run / "metrics.json")
        config = run_config(args.run, args.dataset)
        try:
            wanted = (
                list(range(config.folds)) if args.folds is None else [int(x) for x in args.folds.split(",")]
            )
        except ValueError:
            raise InputError(f"--folds {args.folds!r}: give comma-separated fold numbers") from None
        args.out.mkdir(parents=True, exist_ok=True)
        folds = plan_folds(config, args.dataset, metrics, wanted)
        done = {f.k: fold_decisions(f, args.out) for f in folds}
        epochs = [
            f"fold {f.k}: BC best epoch {done[f.k]['bc_best_epoch']} "
            f"(metrics.json: {f.record['bc_best_epoch']})"
            for f in folds
        ]
        for f in folds:
            if done[f.k]["bc_best_epoch"] != f.record["bc_best_epoch"]:
                warn(f"fold {f.k}: BC best epoch differs from the run's metrics.json")
        tab = table(pooled(done, args.split), config.horizon)
        checks = []
        if args.split == "test":
            checks = check_scores(args.run, done)
            if sorted(wanted) == list(range(config.folds)) and config.repeats == 1:
                cv, first = metrics["cv"]["models"], tab["cells"][0]
                checks.append(
                    f"all decisions: IRL {first['irl']:.6f} BC {first['bc']:.6f} "
                    f"(metrics.json cv nll_per_move: IRL {cv['irl']['nll_per_move']['mean']:.6f} "
                    f"BC {cv.get('bc', {}).get('nll_per_move', {}).get('mean', float('nan')):.6f})"
                )
    except MiracleError as err:  # bad input, the library's errors too: one line naming the file
        print(f"irl_bc_decisions: {err}", file=sys.stderr)
        return 2
    text = table_text(tab, args.split, epochs, checks)
    record = {
        "split": args.split,
        "folds": wanted,
        "dataset_manifest_sha256": metrics.get("dataset", {}).get("manifest_sha256"),
        "bc_best_epoch": {str(f.k): [done[f.k]["bc_best_epoch"], f.record["bc_best_epoch"]] for f in folds},
        **tab,
    }
    stem = "table" if args.split == "test" else "table_validation"
    atomic_write_text(args.out / f"{stem}.txt", text)
    atomic_write_json(args.out / f"{stem}.json", record)
    print(text, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
