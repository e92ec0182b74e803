"""``miracle go1-doc``: docs/GO1.md's measured-result tables, generated from ``validate-go1`` reports.

Reports are named folders holding a ``summary.json`` (``stages/validate_go1/report.py`` writes it):

- ``default`` (required): the default suite: the hidden-goal headline and its paired table (block
  ``default``) and every group (block ``groups``);
- ``zeros`` (required): the ``--ablate-reward zeros`` run (block ``zeros``);
- ``new`` (required): the new rooms: aggregate and paired tables (block ``new``), one row per room (block
  ``new_rooms``);
- ``new_chase`` (optional): a second new-rooms run whose controllers ``new`` lacks (chase) add their rows
  and columns;
- ``humans`` (optional, default ``default``): the human-likeness table and its people line (block
  ``likeness``).

Each table replaces whatever lies between ``<!-- go1:NAME:begin -->`` and ``<!-- go1:NAME:end -->`` in the
doc; the prose around them is never touched, so the same reports give the same bytes. ``check`` writes
nothing and reports whether the doc differs.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pipeline.results import read_json
from schemas.errors import ConfigError, InputError
from stages.common.io.atomic import atomic_write_text

__all__ = ["BLOCKS", "REPORTS", "Go1DocOutcome", "markers", "read_reports", "render_blocks", "update_doc"]

#: report name -> whether it must be given.
REPORTS = {"default": True, "zeros": True, "new": True, "new_chase": False, "humans": False}
BLOCKS = ("default", "groups", "new", "new_rooms", "likeness", "zeros")

Summary = Mapping[str, Any]


def markers(block: str) -> tuple[str, str]:
    return f"<!-- go1:{block}:begin -->", f"<!-- go1:{block}:end -->"


def _num(value: Any, digits: int = 2, sign: str = "") -> str:
    return "-" if value is None else f"{value:{sign}.{digits}f}"


def _ci(ci: Sequence[float] | None, sign: str = "") -> str:
    """``0.25-0.67``; with ``sign="+"`` ``+0.25 to +0.67``; ``-`` when missing."""
    if not ci or len(ci) != 2:
        return "-"
    sep = " to " if sign else "-"
    return f"{ci[0]:{sign}.2f}{sep}{ci[1]:{sign}.2f}"


def _fig(mean: Any, ci: Sequence[float] | None, sign: str = "") -> str:
    if mean is None:
        return "-"
    return f"{mean:{sign}.2f}" + ("" if not ci else f" ({_ci(ci, sign)})")


def _line(cells: Sequence[str]) -> str:
    """``| a | b |``, an empty cell as ``| |``."""
    return "|" + "|".join(f" {c} " if c else " " for c in cells) + "|"


def _table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    return [_line(head), _line(["---"] * len(head)), *(_line(r) for r in rows)]


def _count(a: Mapping[str, Any]) -> str:
    return f"{a.get('successes', '-')}/{a.get('episodes', '-')}"


_AGG_HEAD = [
    "controller",
    "success (95% CI)",
    "SPL (95% CI)",
    "falls",
    "timeouts",
    "wall contacts",
    "time to goal, s",
    "path, m",
    "search / plan / hand approach",
]


def _agg_row(name: str, a: Mapping[str, Any]) -> list[str]:
    ci = a.get("success_ci95")
    fractions = " / ".join(_num(a.get(k)) for k in ("search_fraction", "plan_fraction", "approach_fraction"))
    return [
        name,
        f"{_count(a)} ({_ci(ci)})" if ci else _count(a),
        _fig(a.get("spl"), a.get("spl_ci95")),
        str(a.get("falls", "-")),
        str(a.get("timeouts", "-")),
        str(a.get("wall_contacts", "-")),
        _num(a.get("time_to_goal_s"), 1),
        _num(a.get("path_length_m"), 1),
        fractions,
    ]


def _controllers(h: Mapping[str, Any]) -> dict[str, Mapping[str, Any]]:
    """The headline's aggregates, the policy first."""
    return {"policy": h["policy"], **h.get("baselines", {})}


def _paired_row(name: str, c: Mapping[str, Any] | None) -> list[str]:
    c = c or {}
    return [
        name,
        _fig(c.get("success_difference"), c.get("ci95"), "+"),
        _fig(c.get("spl_difference"), c.get("spl_ci95"), "+"),
    ]


_PAIRED_HEAD = ["policy minus", "success (paired 95% CI)", "SPL (paired 95% CI)"]


def _default(s: Summary) -> list[str]:
    h = s["headline"]
    rows = [_agg_row(n, a) for n, a in _controllers(h).items()]
    pairs = [_paired_row(n, c) for n, c in h.get("comparisons", {}).items()]
    return [*_table(_AGG_HEAD, rows), "", *_table(_PAIRED_HEAD, pairs)]


def _groups(s: Summary) -> list[str]:
    by_group: Mapping[str, Mapping[str, Any]] = s.get("baselines_by_group", {})
    names = ["policy", *by_group]
    rows = []
    for group, policy in s["groups"].items():
        cells = []
        for n in names:
            a = policy if n == "policy" else by_group[n].get(group)
            cells.append("-" if a is None else f"{_count(a)}, SPL {_num(a.get('spl'))}")
        rows.append([group, str(policy.get("episodes", "-")), *cells])
    return _table(["group", "n", *names], rows)


def _zeros(s: Summary) -> list[str]:
    return _table(_AGG_HEAD, [_agg_row(n, a) for n, a in _controllers(s["headline"]).items()])


def _bootstrap(values: list[float]) -> list[float]:
    """The report's own interval (``stages.validate_go1.report.bootstrap_ci``), imported when a table needs
    it: `miracle --help` imports this module's command, and the report module loads MuJoCo."""
    from stages.validate_go1.report import bootstrap_ci  # noqa: PLC0415

    return bootstrap_ci(values)


def _extra(new: Summary, chase: Summary | None) -> list[str]:
    """The controllers ``chase`` ran that ``new`` did not."""
    if chase is None:
        return []
    have = set(new["headline"].get("baselines", {}))
    return [n for n in chase["headline"].get("baselines", {}) if n not in have]


def _new(new: Summary, chase: Summary | None) -> list[str]:
    h = new["headline"]
    extra = _extra(new, chase)
    aggs = dict(_controllers(h))
    pairs = dict(h.get("comparisons", {}))
    if chase is not None:
        ch = chase["headline"]
        aggs.update({n: ch["baselines"][n] for n in extra})
        pairs.update({n: ch.get("comparisons", {}).get(n) for n in extra})
    rows = [_paired_row(n, c) for n, c in pairs.items()]
    if "circle_fit" in h.get("baselines", {}):
        solved = [
            sc["policy"]["spl"] - sc["baselines"]["circle_fit"]["spl"]
            for sc in new["scenarios"]
            if sc.get("hidden_goal", True)
            and sc["policy"]["outcome"] == "success"
            and "circle_fit" in sc["baselines"]
        ]
        if solved:
            mean = round(sum(solved) / len(solved), 4)
            label = f"circle_fit, over the {len(solved)} rooms the policy solves"
            rows.append([label, "", _fig(mean, _bootstrap(solved), "+")])
    return [
        *_table(_AGG_HEAD, [_agg_row(n, a) for n, a in aggs.items()]),
        "",
        *_table(_PAIRED_HEAD, rows),
    ]


_OUTCOME = {"success": "S", "timeout": "T", "fall": "F"}


def _cell(r: Mapping[str, Any] | None, distance: bool = False) -> str:
    if r is None:
        return "-"
    mark = _OUTCOME.get(str(r.get("outcome")), str(r.get("outcome", "-")))
    text = f"{mark} {_num(r.get('spl'))}" if mark == "S" else mark
    if distance:
        text += f" ({_num(r.get('final_distance_m'))} m)"
    return text


def _new_rooms(new: Summary, chase: Summary | None) -> list[str]:
    names = list(new["headline"].get("baselines", {}))
    extra = _extra(new, chase)
    other = {sc["name"]: sc for sc in (chase or {}).get("scenarios", [])}
    rows = []
    for sc in new["scenarios"]:
        cells = [_cell(sc["baselines"].get(n)) for n in names]
        cells += [_cell(other.get(sc["name"], {}).get("baselines", {}).get(n)) for n in extra]
        rows.append([sc["name"], str(sc.get("group", "-")), _cell(sc["policy"], distance=True), *cells])
    head = ["scenario", "group", "policy (its end's distance from the goal)", *names, *extra]
    return _table(head, rows)


def _at_end(v: Mapping[str, Any]) -> str:
    """``k of n (p%)``: the trials whose Fréchet distance is attained in the last 10% of the person's
    path; ``-`` for a report from before it was measured."""
    k, n = v.get("frechet_at_end"), v.get("episodes")
    return "-" if k is None or not n else f"{k} of {n} ({100 * k / n:.0f}%)"


def _likeness(s: Summary) -> list[str]:
    like: Mapping[str, Any] = s.get("likeness") or {}
    if not like:
        return ["No human trials in this report (`likeness` is empty)."]
    paired: Mapping[str, Any] = s.get("likeness_paired") or {}
    human = s.get("groups", {}).get("human")
    by_group = s.get("baselines_by_group", {})
    ends = any("frechet_at_end" in v for v in like.values())  # reports from before it lack them
    rows = []
    for n in sorted(like, key=lambda c: c != "policy"):  # the policy first, then the report's order
        v = like[n]
        a = human if n == "policy" else by_group.get(n, {}).get("human")
        label = n if a is None else f"{n} ({_count(a)})"
        p = paired.get(n) or {}
        rows.append(
            [
                label,
                _fig(v.get("dtw_m"), v.get("dtw_ci95")),
                _fig(v.get("frechet_m"), v.get("frechet_ci95")),
                "" if n == "policy" else _fig(p.get("dtw_difference_m"), p.get("dtw_ci95"), "+"),
                "" if n == "policy" else _fig(p.get("frechet_difference_m"), p.get("frechet_ci95"), "+"),
                *([_at_end(v), _fig(v.get("end_gap_m"), v.get("end_gap_ci95"))] if ends else []),
            ]
        )
    head = ["", "DTW", "Fréchet", "policy minus it, DTW", "policy minus it, Fréchet"]
    if ends:
        head += ["Fréchet attained at the end", "end gap"]
    lines = [*_table(head, rows), ""]
    pp: Mapping[str, Any] = s.get("likeness_people") or {}
    text = (
        f"`likeness_people`: {pp.get('trials', '-')} trials, {pp.get('participants', '-')} people, "
        f"{pp.get('layouts', '-')} layouts, {pp.get('with_peer', '-')} trials with a peer"
    )
    spread = pp.get("people")
    if spread:
        text += (
            f"; the people's own spread DTW {_fig(spread.get('dtw_m'), spread.get('dtw_ci95'))}, Fréchet "
            f"{_fig(spread.get('frechet_m'), spread.get('frechet_ci95'))}"
        )
        if "frechet_at_end" in spread:
            text += (
                f", attained at the end in {_at_end(spread)}, end gap "
                f"{_fig(spread.get('end_gap_m'), spread.get('end_gap_ci95'))}"
            )
        gap = paired.get("people")
        if gap:
            text += (
                f"; the policy minus it DTW {_fig(gap.get('dtw_difference_m'), gap.get('dtw_ci95'), '+')}, "
                f"Fréchet {_fig(gap.get('frechet_difference_m'), gap.get('frechet_ci95'), '+')}"
            )
    else:
        text += "; the people's spread: not measured"
    return [*lines, text + "."]


def render_blocks(reports: Mapping[str, Summary], where: Mapping[str, str] | None = None) -> dict[str, str]:
    """Each block's text from the reports (module doc); a report of the wrong layout is an ``InputError``
    naming ``where[name]`` (its file)."""
    for name, required in REPORTS.items():
        if required and name not in reports:
            raise ConfigError(f"go1-doc: needs --report {name}=DIR (a validate-go1 report folder)")
    new, chase = reports["new"], reports.get("new_chase")
    humans = reports.get("humans", reports["default"])
    makers: dict[str, tuple[str, Callable[[], list[str]]]] = {
        "default": ("default", lambda: _default(reports["default"])),
        "groups": ("default", lambda: _groups(reports["default"])),
        "new": ("new", lambda: _new(new, chase)),
        "new_rooms": ("new", lambda: _new_rooms(new, chase)),
        "likeness": ("humans" if "humans" in reports else "default", lambda: _likeness(humans)),
        "zeros": ("zeros", lambda: _zeros(reports["zeros"])),
    }
    out: dict[str, str] = {}
    for block, (source, make) in makers.items():
        try:
            out[block] = "\n".join(make())
        except (KeyError, TypeError, IndexError, AttributeError, ValueError) as err:
            path = (where or {}).get(source, f"report {source}'s summary.json")
            msg = f"{path}: not the expected layout ({type(err).__name__}: {err}); rerun validate-go1"
            raise InputError(msg) from err
    return out


def replace_blocks(text: str, blocks: Mapping[str, str], where: str) -> str:
    """``text`` with each block's marker pair's contents replaced."""
    for block, body in blocks.items():
        begin, end = markers(block)
        if text.count(begin) != 1 or text.count(end) != 1 or text.index(begin) > text.index(end):
            raise ConfigError(f"{where}: needs one `{begin}` line and then one `{end}` line")
        before, rest = text.split(begin, 1)
        _, after = rest.split(end, 1)
        text = f"{before}{begin}\n{body}\n{end}{after}"
    return text


def read_reports(folders: Mapping[str, Path]) -> dict[str, Summary]:
    """Each named folder's ``summary.json``, parsed (one-line errors naming the file)."""
    found: dict[str, Summary] = {}
    for name, folder in folders.items():
        if name not in REPORTS:
            raise ConfigError(f"go1-doc: unknown report name {name!r} (known: {', '.join(REPORTS)})")
        path = folder / "summary.json"
        data = read_json(
            path, missing="give a validate-go1 report folder", broken="rerun that validate-go1 report"
        )
        if not isinstance(data, dict) or not isinstance(data.get("headline"), dict):
            raise InputError(f"{path}: not a validate-go1 summary (no `headline` object)")
        found[name] = data
    return found


@dataclass(frozen=True)
class Go1DocOutcome:
    doc: Path
    changed: bool
    reports: tuple[str, ...]


def update_doc(doc: Path, folders: Mapping[str, Path], *, check: bool = False) -> Go1DocOutcome:
    """Regenerate ``doc``'s blocks from the report folders; with ``check`` only compare (module doc)."""
    if not doc.is_file():
        raise ConfigError(f"{doc}: no such file; give the doc with --doc")
    reports = read_reports(folders)
    text = doc.read_text(encoding="utf-8")
    where = {n: str(folders[n] / "summary.json") for n in reports}
    if "humans" not in where and "default" in where:
        where["humans"] = where["default"]
    new = replace_blocks(text, render_blocks(reports, where), str(doc))
    changed = new != text
    if changed and not check:
        atomic_write_text(doc, new)
    return Go1DocOutcome(doc, changed, tuple(reports))
