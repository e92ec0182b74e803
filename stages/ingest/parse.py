"""Robust reading of DeFINE's files: movement CSVs, ``trial_results.csv``, settings JSON, ``log.csv``.

Text is decoded as UTF-8 with a BOM stripped and undecodable bytes replaced (they then fail to parse and
the row is dropped, never silently kept); CRLF and lone CR become LF. A movement row is kept only if it has
the header's field count, finite numbers, |position| <= 1000 m and a time later than the last kept row;
every other row is counted under its reason (docs/FORMAT.md, "Row cleaning").
"""

from __future__ import annotations

import csv
import json
import math
import re
from collections import Counter
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "HEADERS",
    "Movement",
    "RejectedFile",
    "count_log_lines",
    "decode_text",
    "parse_movement",
    "parse_settings",
    "parse_trial_results",
]

#: DeFINE's movement headers: older builds, and the release build.
HEADERS: dict[tuple[str, ...], str] = {
    ("time", "pos_x", "pos_z", "rot_y"): "define-4col",
    ("time", "pos_x", "pos_z", "rot_y", "Sound On", "Lights On"): "define-6col",
}
MAX_POSITION_M = 1000.0
MAX_FILE_BYTES = 256 * 2**20
_TEXT_OK = re.compile(r"[A-Za-z0-9_.+-]*")
_LOG_TYPES = ("Log", "Warning", "Error", "Exception", "Assert")


class RejectedFile(Exception):  # noqa: N818 - a control-flow signal carrying the rejection reason
    """The whole file cannot become an episode; ``reason`` says why (no personal data in it)."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


def decode_text(data: bytes) -> str:
    """UTF-8 text of ``data``: BOM stripped, bad bytes replaced, line endings normalised to LF."""
    text = data.decode("utf-8", errors="replace").removeprefix("\ufeff")
    if "\r" in text:
        text = text.replace("\r\n", "\n").replace("\r", "\n")
    return text


@dataclass(frozen=True)
class Movement:
    """The kept rows of one movement file. ``t_raw`` is DeFINE's ``Time.time`` (s since app start);
    ``texts`` the kept rows' fields as trimmed text, in header order."""

    source_format: str
    columns: tuple[str, ...]
    source_rows: int
    t_raw: np.ndarray
    x: np.ndarray
    z: np.ndarray
    rot_y: np.ndarray
    texts: tuple[tuple[str, ...], ...]
    row_index: np.ndarray
    repaired: tuple[tuple[str, ...], ...]
    dropped: dict[str, int]
    repaired_counts: dict[str, int]


def _number(text: str) -> float | None:
    """``float(text)`` for plain decimal numbers (``nan``/``inf`` included); None for anything else."""
    if "_" in text or not text.isascii():
        return None
    try:
        return float(text)
    except ValueError:
        return None


def _split_lines(text: str) -> tuple[list[str], bool]:
    lines = text.split("\n")
    terminated = lines[-1] == ""
    if terminated:
        lines.pop()
    return lines, terminated


def parse_movement(data: bytes) -> Movement:
    """Parse a ``player_movement_T<ttt>.csv`` file (see the module docstring); raise :class:`RejectedFile`."""
    if len(data) > MAX_FILE_BYTES:
        raise RejectedFile(f"movement file larger than {MAX_FILE_BYTES // 2**20} MiB")
    lines, terminated = _split_lines(decode_text(data))
    if not lines or not lines[0].strip():
        raise RejectedFile("empty movement file")
    columns = tuple(c.strip() for c in lines[0].split(","))
    if columns not in HEADERS:
        raise RejectedFile(
            "movement file header is not DeFINE's (time,pos_x,pos_z,rot_y[,Sound On,Lights On])"
        )
    n_cols = len(columns)
    dropped: Counter[str] = Counter()
    fixes: Counter[str] = Counter()
    kept_t: list[float] = []
    kept_x: list[float] = []
    kept_z: list[float] = []
    kept_r: list[float] = []
    texts: list[tuple[str, ...]] = []
    rows: list[int] = []
    repaired: list[tuple[str, ...]] = []
    last_t = -math.inf
    body = lines[1:]
    last = len(body) - 1
    for i, line in enumerate(body):
        parts = line.split(",")
        if len(parts) != n_cols:
            if not line.strip():
                dropped["blank"] += 1
            elif i == last and not terminated and len(parts) < n_cols:
                dropped["truncated"] += 1
            else:
                dropped["wrong_field_count"] += 1
            continue
        row_fixes: list[str] = []
        stripped = [p.strip() for p in parts]
        if stripped != parts:
            row_fixes.append("whitespace_trimmed")
        t, x, z, r = (_number(s) for s in stripped[:4])
        if t is None or x is None or z is None or r is None:
            dropped["unparsable"] += 1
            continue
        if n_cols > 4 and not all(_TEXT_OK.fullmatch(s) for s in stripped[4:]):
            dropped["unparsable"] += 1
            continue
        if not (math.isfinite(t) and math.isfinite(x) and math.isfinite(z) and math.isfinite(r)):
            dropped["non_finite"] += 1
            continue
        if t < 0 or abs(x) > MAX_POSITION_M or abs(z) > MAX_POSITION_M or abs(r) > 1e6:
            dropped["out_of_range"] += 1
            continue
        if t <= last_t:
            dropped["duplicate_time" if t == last_t else "out_of_order"] += 1
            continue
        if not 0.0 <= r < 360.0:
            r %= 360.0
            row_fixes.append("rot_y_wrapped")
        last_t = t
        kept_t.append(t)
        kept_x.append(x)
        kept_z.append(z)
        kept_r.append(r)
        texts.append(tuple(stripped))
        rows.append(i)
        repaired.append(tuple(row_fixes))
        fixes.update(row_fixes)
    if len(kept_t) < 2:
        raise RejectedFile(f"fewer than 2 usable rows ({len(body)} data lines)")
    return Movement(
        source_format=HEADERS[columns],
        columns=columns,
        source_rows=len(body),
        t_raw=np.array(kept_t),
        x=np.array(kept_x),
        z=np.array(kept_z),
        rot_y=np.array(kept_r),
        texts=tuple(texts),
        row_index=np.array(rows, dtype=np.int64),
        repaired=tuple(repaired),
        dropped=dict(sorted(dropped.items())),
        repaired_counts=dict(sorted(fixes.items())),
    )


def parse_settings(data: bytes | None) -> dict[str, Any] | None:
    """A settings JSON object, or None if absent or unreadable (DeFINE's ``0.3f`` typo is read as 0.3)."""
    if data is None or len(data) > MAX_FILE_BYTES:
        return None
    text = decode_text(data)
    for candidate in (text, re.sub(r"(?<=[0-9])f(?=\s*[,}\]])", "", text)):
        try:
            value = json.loads(candidate)
        except (ValueError, RecursionError):
            continue
        return value if isinstance(value, dict) else None
    return None


def parse_trial_results(data: bytes | None) -> dict[int, dict[str, str]] | None:
    """``trial_num -> row`` of ``trial_results.csv`` (rows with a bad field count or trial number skipped),
    or None when the file is absent or has no usable header (an aborted session)."""
    if data is None or len(data) > MAX_FILE_BYTES:
        return None
    reader = csv.reader(decode_text(data).split("\n"))
    try:
        header = [h.strip() for h in next(reader)]
    except (StopIteration, csv.Error):
        return None
    if "trial_num" not in header:
        return None
    results: dict[int, dict[str, str]] = {}
    try:
        for row in reader:
            if len(row) != len(header):
                continue
            record = dict(zip(header, (v.strip() for v in row), strict=True))
            trial = record["trial_num"]
            if trial.isdigit() and int(trial) not in results:
                results[int(trial)] = record
    except csv.Error:
        pass
    return results or None


def count_log_lines(data: bytes | None) -> dict[str, int]:
    """Line counts of ``log.csv`` by ``log_type`` (DeFINE's five, ``other``, ``unparsable``); nothing else
    of the file is kept: its messages hold absolute paths and user names."""
    counts: Counter[str] = Counter()
    if data is None:
        return {}
    try:
        rows = list(csv.reader(decode_text(data[:MAX_FILE_BYTES]).split("\n")))
    except csv.Error:
        return {"unparsable": 1}
    for row in rows[1:]:
        if not row:
            continue
        if len(row) < 3:
            counts["unparsable"] += 1
        else:
            counts[row[1].strip() if row[1].strip() in _LOG_TYPES else "other"] += 1
    return dict(sorted(counts.items()))
