"""Hold the simulated study against a real DeFINE study, per block: ``python -m stages.simulate.compare``.

Both sides are read as DeFINE wrote them (``trial_results.csv`` and the movement files, plain csv), so the
comparison sees exactly what ingest sees. Per trial: DeFINE's final ``distance`` to the goal, its
``score`` as the sample's (legacy) build computes it, ``1000 exp(-0.01 time - 0.2 distance)`` (it
reproduces the sample's scores; the release build's three scoring methods have other scales), the share of
``still`` samples (movement rows whose speed since the previous row is under 0.05 m/s), the trial's
``time`` (seconds) and DeFINE's ``path_length``. Printed per block as a Markdown table (median and 5-95 %
range of the trials;
for the simulated study also the range of per-participant medians, the spread the real participant is one
draw of); the PNG shows every trial of both. The aim is coverage, not a fit: one real participant is thin
evidence, so the real values should fall inside the simulated spread.

    python -m stages.simulate.compare --sample ../shared/define-sample \
        --png docs/figures/simulate_vs_sample.png
"""

from __future__ import annotations

import argparse
import csv
import io
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from stages.common.define.scoring import legacy_score
from stages.common.io.atomic import atomic_write_bytes
from stages.simulate.config import SimulateConfig
from stages.simulate.run import run

__all__ = ["METRICS", "TrialStats", "block_table", "comparison_png", "main", "read_study"]

#: (key, label) of each compared quantity.
METRICS = (
    ("distance", "final distance to goal (m)"),
    ("score", "score (sample's formula)"),
    ("still", "still samples (share)"),
    ("time", "seconds per trial"),
    ("path", "path length (m)"),
)
STILL_SPEED = 0.05
_SAMPLE_SCORE = {"time_coeff": 0.01, "distance_coeff": 0.2}


@dataclass(frozen=True)
class TrialStats:
    """One trial's numbers; ``who`` names the session folder (never printed)."""

    who: str
    block: str
    distance: float
    score: float
    still: float
    time: float
    path: float


def _still_share(movement: Path) -> float:
    rows = np.loadtxt(movement, delimiter=",", skiprows=1, usecols=(0, 1, 2), ndmin=2)
    if len(rows) < 2:
        return float("nan")
    speed = np.hypot(np.diff(rows[:, 1]), np.diff(rows[:, 2])) / np.maximum(np.diff(rows[:, 0]), 1e-6)
    return float(np.mean(speed < STILL_SPEED))


def read_study(root: Path) -> list[TrialStats]:
    """Every trial of every session under ``root`` (``<experiment>/<ppid>/S<nnn>/trial_results.csv``)."""
    out = []
    for results in sorted(Path(root).glob("*_*/*/S[0-9][0-9][0-9]/trial_results.csv")):
        session = results.parent
        with results.open(newline="") as handle:
            for row in csv.DictReader(handle):
                out.append(
                    TrialStats(
                        who=str(session.relative_to(root)),
                        block="training" if row["block_num"] == "1" else "test",
                        distance=float(row["distance"]),
                        score=legacy_score(float(row["time"]), float(row["distance"]), _SAMPLE_SCORE),
                        still=_still_share(session / row["player_movement_filename"]),
                        time=float(row["time"]),
                        path=float(row["path_length"]),
                    )
                )
    return out


def _fmt(values: np.ndarray) -> str:
    values = values[np.isfinite(values)]
    if not values.size:
        return "-"
    lo, mid, hi = np.percentile(values, [5, 50, 95])
    digits = 0 if abs(mid) >= 100 else 2
    return f"{mid:.{digits}f} ({lo:.{digits}f}-{hi:.{digits}f})"


def _per_person(trials: list[TrialStats], key: str) -> str:
    people = sorted({t.who for t in trials})
    medians = [np.nanmedian([getattr(t, key) for t in trials if t.who == w]) for w in people]
    medians = [m for m in medians if np.isfinite(m)]
    if not medians:
        return "-"
    digits = 0 if abs(float(np.median(medians))) >= 100 else 2
    return f"{min(medians):.{digits}f}-{max(medians):.{digits}f}"


def block_table(real: list[TrialStats], simulated: list[TrialStats]) -> str:
    """Markdown: per block and metric, real median (5-95 %), simulated median (5-95 %), simulated
    per-participant medians (min-max)."""
    lines = [
        "| block | quantity | real: median (5-95 %) | simulated: median (5-95 %) "
        "| simulated participants' medians |",
        "| --- | --- | --- | --- | --- |",
    ]
    for block in ("training", "test"):
        r = [t for t in real if t.block == block]
        s = [t for t in simulated if t.block == block]
        for key, label in METRICS:
            rv = np.array([getattr(t, key) for t in r], dtype=float)
            sv = np.array([getattr(t, key) for t in s], dtype=float)
            lines.append(f"| {block} | {label} | {_fmt(rv)} | {_fmt(sv)} | {_per_person(s, key)} |")
    return "\n".join(lines) + "\n"


def comparison_png(real: list[TrialStats], simulated: list[TrialStats]) -> bytes:
    """One panel per quantity: simulated trials as a box and dots per block, the real trials as red marks."""
    import matplotlib as mpl  # noqa: PLC0415 (plotting only when asked)

    mpl.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    rng = np.random.default_rng(0)
    fig, axes = plt.subplots(1, len(METRICS), figsize=(3.2 * len(METRICS), 3.6))
    for ax, (key, label) in zip(axes, METRICS, strict=True):
        for i, block in enumerate(("training", "test")):
            sv = np.array([getattr(t, key) for t in simulated if t.block == block], dtype=float)
            rv = np.array([getattr(t, key) for t in real if t.block == block], dtype=float)
            sv, rv = sv[np.isfinite(sv)], rv[np.isfinite(rv)]
            if sv.size:
                ax.boxplot(sv, positions=[i], widths=0.5, showfliers=False)
                ax.scatter(i + rng.uniform(-0.2, 0.2, sv.size), sv, s=4, alpha=0.3, color="tab:blue")
            if rv.size:
                ax.scatter(np.full(rv.size, i + 0.33), rv, s=28, marker="D", color="tab:red", zorder=3)
        ax.set_xticks([0, 1], ["training", "test"])
        ax.set_title(label, fontsize=9)
    axes[0].scatter([], [], s=10, color="tab:blue", label="simulated trials")
    axes[0].scatter([], [], s=28, marker="D", color="tab:red", label="real DeFINE sample")
    axes[0].legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()


def main(argv: list[str] | None = None) -> int:
    """Simulate the default study, read it and the sample, print the table, write the PNG."""
    parser = argparse.ArgumentParser(
        prog="python -m stages.simulate.compare", description=__doc__.split("\n")[0]
    )
    parser.add_argument("--sample", type=Path, default=Path("../shared/define-sample"))
    parser.add_argument("--participants", type=int, default=15)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--png", type=Path, default=None, help="write the figure here")
    args = parser.parse_args(argv)
    if not args.sample.is_dir():
        parser.error(f"--sample {args.sample}: not a folder (the real DeFINE study to compare with)")
    real = read_study(args.sample)
    with tempfile.TemporaryDirectory() as tmp:
        config = SimulateConfig(
            out=Path(tmp) / "raw",
            truth_out=Path(tmp) / "truth.json",
            participants=args.participants,
            seed=args.seed,
            progress=False,
        )
        run(config)
        simulated = read_study(config.out)
    out = sys.stdout
    out.write(
        f"real: {len(real)} trials; simulated: {len(simulated)} trials "
        f"(miracle simulate --participants {args.participants} --seed {args.seed})\n\n"
    )
    out.write(block_table(real, simulated))
    if args.png is not None:
        atomic_write_bytes(args.png, comparison_png(real, simulated))
        out.write(f"\nfigure: {args.png}\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
