"""``miracle results``: the README's result tables, generated from the runs' JSON so they cannot drift.

Sources (each optional; a missing file leaves its table out and is named in the block's first line):
``OUT/run/metrics.json`` (training, cross-validated), ``OUT/go1/summary.json`` (Go1 validation),
``OUT/dataset/manifest.json`` (the dataset and its tiers), ``OUT/study/summary.json`` (``make study``) and
``OUT/bench/bench.json`` (``make bench``). The tables replace whatever lies between the marker lines
:data:`BEGIN` and :data:`END` in README.md; the text around them is never touched, so a rerun on the same
JSON gives the same bytes. ``check`` mode writes nothing and fails when README.md differs from the JSON.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from schemas.errors import ConfigError, InputError
from stages.common.io.atomic import atomic_write_text

__all__ = ["BEGIN", "END", "SOURCES", "ResultsOutcome", "render", "replace_block", "update_readme"]

BEGIN, END = "<!-- results:begin -->", "<!-- results:end -->"
#: name -> path under OUT, in the order the tables appear.
SOURCES = {
    "dataset": "dataset/manifest.json",
    "train": "run/metrics.json",
    "study": "study/summary.json",
    "go1": "go1/summary.json",
    "bench": "bench/bench.json",
}


def _num(value: Any, digits: int = 2) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def _fig(fig: Mapping[str, Any] | None, digits: int = 2, sign: str = "") -> str:
    """``0.86 [0.72, 0.97]`` (``sign="+"``: ``+0.05 [-0.01, +0.13]``), ``-`` where undefined."""
    if not fig or fig.get("mean") is None:
        return "-"
    ci = fig.get("ci95")
    text = f"{fig['mean']:{sign}.{digits}f}"
    return text if not ci else f"{text} [{ci[0]:{sign}.{digits}f}, {ci[1]:{sign}.{digits}f}]"


def _table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(head) + " |", "| " + " | ".join("---" for _ in head) + " |"]
    return lines + ["| " + " | ".join(r) + " |" for r in rows]


_CV = (("success", 2), ("final_distance_m", 2), ("dtw_to_human_m", 2), ("nll_per_move", 3))
_CV_HEAD = ["success", "final distance m", "DTW to human m", "NLL/move"]


def _train(m: Mapping[str, Any]) -> list[str]:
    cv = m["cv"]
    reps = cv.get("repeats", {}).get("count", 1)
    lines = [
        f"Training (`out/run/metrics.json`, features `{m['settings']['features']}`): {cv['folds']} folds x "
        f"{reps} repeat(s) over {cv['participants']} participants, {cv['episodes']} held-out episodes per "
        "repeat; mean over repeats, 95% interval over participants.",
        "",
    ]
    rows = [[name, *(_fig(figs.get(k), d) for k, d in _CV)] for name, figs in cv["models"].items()]
    lines += [*_table(["model", *_CV_HEAD], rows), ""]
    pairs = [[name, *(_fig(figs.get(k), d, "+") for k, d in _CV)] for name, figs in cv["paired"].items()]
    return lines + _table(["paired (same episodes)", *_CV_HEAD], pairs)


_STUDY = (("nll_per_move", 3), ("success", 2), ("strategy_success", 2), ("dtw_to_human_m", 2))
_STUDY_HEAD = ["NLL/move", "success", "strategy success", "DTW to human m"]


def _study(s: Mapping[str, Any]) -> list[str]:
    st = s.get("settings", {})
    run = ", ".join(
        f"{label} {st[key]}"
        for key, label in (
            ("participants", "participants"),
            ("trials", "trials per block"),
            ("repeats", "repeats"),
            ("folds", "folds"),
            ("epochs", "at most epochs per stage"),
            ("bc_epochs", "BC epochs"),
        )
        if key in st
    )
    lines = [
        f"Study (`out/study/summary.json`, `make study`; {run}): layouts never seen in training; mean over "
        "CV repeats, 95% interval over participants.",
        "",
    ]
    rows = []
    for pop, p in s["populations"].items():
        for name, figs in p["models"].items():
            label = f"{name} (best rule)" if name == p.get("best_rule") else name
            rows.append([pop, label, *(_fig(figs.get(k), d) for k, d in _STUDY)])
    lines += [*_table(["population", "model", *_STUDY_HEAD], rows), ""]
    pairs = [
        [pop, name, *(_fig(figs.get(k), d, "+") for k, d in _STUDY)]
        for pop, p in s["populations"].items()
        for name, figs in p["paired"].items()
    ]
    lines += _table(["population", "paired", *_STUDY_HEAD], pairs)
    for pop, rec in (s.get("real") or {}).items():
        rows = [[m, *(_fig(f.get(k), d) for k, d in _STUDY)] for m, f in rec["models"].items()]
        lines += [
            "",
            f"The real DeFINE participant ({rec['episodes']} episodes) scored by the `{pop}` run:",
            "",
        ]
        lines += _table(["model", *_STUDY_HEAD], rows)
    return lines


def _agg_row(name: str, a: Mapping[str, Any]) -> list[str]:
    return [
        name,
        f"{a.get('successes', '-')}/{a.get('episodes', '-')}",
        _num(a.get("spl")),
        str(a.get("falls", "-")),
        str(a.get("wall_contacts", "-")),
    ]


def _go1(s: Mapping[str, Any]) -> list[str]:
    h = s["headline"]
    lines = [f"Go1 validation (`out/go1/summary.json`): {h['scenarios']}.", ""]
    rows = [_agg_row("policy", h["policy"])] + [_agg_row(n, a) for n, a in h["baselines"].items()]
    lines += [*_table(["controller", "success", "SPL", "falls", "wall contacts"], rows), ""]
    pairs = [
        [
            f"policy - {n}",
            f"{c['success_difference']:+.2f} [{c['ci95'][0]:+.2f}, {c['ci95'][1]:+.2f}]",
            f"{c['spl_difference']:+.2f} [{c['spl_ci95'][0]:+.2f}, {c['spl_ci95'][1]:+.2f}]",
        ]
        for n, c in h["comparisons"].items()
    ]
    lines += _table(["paired (same scenarios)", "success", "SPL"], pairs)
    like = s.get("likeness") or {}
    if like:
        rows = [
            [
                n,
                str(v["episodes"]),
                _fig({"mean": v["dtw_m"], "ci95": v["dtw_ci95"]}),
                _fig({"mean": v["frechet_m"], "ci95": v["frechet_ci95"]}),
            ]
            for n, v in like.items()
        ]
        lines += ["", *_table(["controller", "human trials", "DTW to human m", "Frechet m"], rows)]
    return lines


def _dataset(m: Mapping[str, Any]) -> list[str]:
    episodes = m["episodes"]
    people = len({e["participant"] for e in episodes})
    tiers = m.get("tiers") or {}
    lines = [f"Dataset (`out/dataset/manifest.json`): {len(episodes)} episodes of {people} participants."]
    if tiers.get("summary"):
        lines += [f"Tiers: {tiers.get('description', tiers.get('method', ''))}.", ""]
        rows = [
            [
                str(r["tier"]),
                str(r["episodes"]),
                f"{r['trials'][0]}-{r['trials'][1]}",
                _num(r.get("mean_path_length_m")),
                _num(r.get("mean_final_distance_m")),
                _num(r.get("mean_score"), 0),
            ]
            for r in tiers["summary"]
        ]
        lines += _table(["tier", "episodes", "trials", "path m", "final distance m", "score"], rows)
    return lines


def _bench(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    body = [
        [
            str(r["bench"]),
            f"{r['metric']} [{r['unit']}]",
            f"{r['ours']:.4g}",
            f"{r['peer']:.4g} ({r['peer_name']})",
            f"{r['ratio']:.2f}x",
            "-" if r.get("target") is None else f">= {r['target']:g}",
            {True: "yes", False: "**no**"}.get(r.get("meets_target"), "-"),  # type: ignore[arg-type]
            str(r.get("note") or "-").replace("|", "/"),
        ]
        for r in rows
    ]
    return [
        "Benchmarks (`out/bench/bench.json`, `make bench`; ratio above 1: ours does better than the peer):",
        "",
        *_table(["bench", "metric", "ours", "peer", "ratio", "target", "met", "note"], body),
    ]


_RENDER: dict[str, Callable[[Any], list[str]]] = {
    "dataset": _dataset,
    "train": _train,
    "study": _study,
    "go1": _go1,
    "bench": _bench,
}


def render(sources: Mapping[str, Any]) -> str:
    """The block between the markers: one table group per source given (``SOURCES`` order)."""
    present = [n for n in SOURCES if sources.get(n) is not None]
    missing = [SOURCES[n] for n in SOURCES if sources.get(n) is None]
    head = "Generated by `make results` from the runs' JSON; do not edit by hand."
    if missing:
        head += f" Not run: {', '.join(f'`out/{p}`' for p in missing)}."
    parts = [head]
    for name in present:
        try:
            parts.append("\n".join(_RENDER[name](sources[name])))
        except (KeyError, TypeError, IndexError) as err:
            msg = (
                f"out/{SOURCES[name]}: not the expected layout (missing {err}); rerun the step that writes it"
            )
            raise InputError(msg) from err
    return "\n\n".join(parts)


def replace_block(text: str, block: str, where: str = "README.md") -> str:
    """``text`` with everything between the marker lines replaced by ``block``."""
    if text.count(BEGIN) != 1 or text.count(END) != 1 or text.index(BEGIN) > text.index(END):
        msg = f"{where}: needs one `{BEGIN}` line and then one `{END}` line where the result tables go"
        raise ConfigError(msg)
    before, rest = text.split(BEGIN, 1)
    _, after = rest.split(END, 1)
    return f"{before}{BEGIN}\n{block}\n{END}{after}"


def read_json(path: Path, *, missing: str, broken: str) -> Any:
    """``path`` parsed; a one-line :class:`InputError` naming it otherwise (``missing``: what to do when
    there is no such file, ``broken``: when it is not JSON)."""
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError as err:
        raise InputError(f"{path}: no such file; {missing}") from err
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(f"{path}: cannot be read ({err})") from err
    except json.JSONDecodeError as err:
        raise InputError(f"{path}: not JSON ({err.msg} at line {err.lineno}); {broken}") from err


def read_sources(out: Path) -> dict[str, Any]:
    """Every source file under ``out`` that exists, parsed."""
    return {
        name: read_json(out / rel, missing="rerun its step", broken="rerun its step")
        for name, rel in SOURCES.items()
        if (out / rel).is_file()
    }


@dataclass(frozen=True)
class ResultsOutcome:
    readme: Path
    changed: bool
    sources: tuple[str, ...]


def update_readme(readme: Path, out: Path, *, check: bool = False) -> ResultsOutcome:
    """Regenerate ``readme``'s block from ``out``'s JSON; with ``check`` only compare (module doc)."""
    if not readme.is_file():
        raise ConfigError(f"{readme}: no such file; give the README with --readme")
    sources = read_sources(out)
    text = readme.read_text(encoding="utf-8")
    new = replace_block(text, render(sources), str(readme))
    changed = new != text
    if changed and not check:
        atomic_write_text(readme, new)
    return ResultsOutcome(readme, changed, tuple(sources))
