"""Movement files ``player_movement_T<ttt>.csv``: rows kept, dropped or repaired, each counted by reason.

A row is kept only if it has the header's field count, plain finite numbers, text fields within
``[A-Za-z0-9_.+-]``, |position| <= 1000 m, 0 <= time <= 1e9 s, and a time later than the last kept row
(docs/FORMAT.md, "Row cleaning"). Clean files, which are nearly all of them, take a vectorised path; any
file that is not perfectly clean is parsed row by row, and both paths give identical results (tested).
"""

from __future__ import annotations

import math
import re
from collections import Counter
from dataclasses import dataclass

import numpy as np

from stages.ingest.parse import MAX_FILE_BYTES, RejectedFile, decode_text

__all__ = ["HEADERS", "MAX_POSITION_M", "Movement", "parse_movement"]

#: DeFINE's movement headers: older builds, and the release build.
HEADERS: dict[tuple[str, ...], str] = {
    ("time", "pos_x", "pos_z", "rot_y"): "define-4col",
    ("time", "pos_x", "pos_z", "rot_y", "Sound On", "Lights On"): "define-6col",
}
MAX_POSITION_M = 1000.0
#: Latest usable ``time`` (s): nanoseconds from the episode start must fit MCAP's (and numpy's) int64.
MAX_TIME_S = 1e9
_TEXT_OK = re.compile(r"[A-Za-z0-9_.+-]*")
#: A body the fast path may take: digits, signs, points, commas, newlines, and letters for text columns.
_FAST_BODY = re.compile(r"[0-9A-Za-z.+\-,\n]*")
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")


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
    """``float(text)`` of a plain decimal number or ``nan``/``inf`` (no ``_``, no spaces); else None."""
    if not (_NUMBER.fullmatch(text) or text.lstrip("+-").isalpha()):
        return None
    try:
        return float(text)
    except ValueError:
        return None


def _header(data: bytes) -> tuple[tuple[str, ...], list[str], bool]:
    if len(data) > MAX_FILE_BYTES:
        raise RejectedFile(f"movement file larger than {MAX_FILE_BYTES // 2**20} MiB")
    lines = decode_text(data).split("\n")
    terminated = lines[-1] == ""
    if terminated:
        lines.pop()
    if not lines or not lines[0].strip():
        raise RejectedFile("empty movement file")
    columns = tuple(c.strip() for c in lines[0].split(","))
    if columns not in HEADERS:
        raise RejectedFile(
            "movement file header is not DeFINE's (time,pos_x,pos_z,rot_y[,Sound On,Lights On])"
        )
    return columns, lines[1:], terminated


def _movement(
    columns: tuple[str, ...],
    n_source: int,
    values: np.ndarray,
    *,
    texts: list[tuple[str, ...]],
    rows: list[int],
    repaired: list[tuple[str, ...]],
    dropped: Counter[str],
) -> Movement:
    if len(texts) < 2:
        raise RejectedFile(f"fewer than 2 usable rows ({n_source} data lines)")
    fixes: Counter[str] = Counter(f for row in repaired for f in row)
    return Movement(
        source_format=HEADERS[columns],
        columns=columns,
        source_rows=n_source,
        t_raw=values[:, 0].copy(),
        x=values[:, 1].copy(),
        z=values[:, 2].copy(),
        rot_y=values[:, 3].copy(),
        texts=tuple(texts),
        row_index=np.array(rows, dtype=np.int64),
        repaired=tuple(repaired),
        dropped=dict(sorted(dropped.items())),
        repaired_counts=dict(sorted(fixes.items())),
    )


def _fast(columns: tuple[str, ...], body: list[str]) -> Movement | None:
    """The vectorised path, or None when the file is not perfectly clean."""
    n_cols = len(columns)
    if len(body) < 2 or not _FAST_BODY.fullmatch("\n".join(body)):
        return None
    flat = ",".join(body).split(",")
    if len(flat) != n_cols * len(body):
        return None
    texts = list(zip(*[iter(flat)] * n_cols, strict=True))
    try:  # the body holds no "_" or whitespace, so numpy's parser accepts exactly what _number does
        values = np.array([t[:4] for t in texts], dtype=np.float64)
    except ValueError:
        return None
    t, pos, rot = values[:, 0], values[:, 1:3], values[:, 3]
    if (
        not np.all(np.isfinite(values))
        or np.any(t < 0)
        or np.any(t > MAX_TIME_S)
        or np.any(np.abs(pos) > MAX_POSITION_M)
        or np.any((rot < 0) | (rot >= 360))
        or np.any(np.diff(t) <= 0)
    ):
        return None
    n = len(body)
    return _movement(
        columns, n, values, texts=texts, rows=list(range(n)), repaired=[()] * n, dropped=Counter()
    )


def _slow(columns: tuple[str, ...], body: list[str], terminated: bool) -> Movement:
    """Row by row, counting every dropped and repaired row."""
    n_cols = len(columns)
    dropped: Counter[str] = Counter()
    kept: list[tuple[float, float, float, float]] = []
    texts: list[tuple[str, ...]] = []
    rows: list[int] = []
    repaired: list[tuple[str, ...]] = []
    last_t = -math.inf
    for i, line in enumerate(body):
        parts = line.split(",")
        if len(parts) != n_cols:
            if not line.strip():
                dropped["blank"] += 1
            elif i == len(body) - 1 and not terminated and len(parts) < n_cols:
                dropped["truncated"] += 1
            else:
                dropped["wrong_field_count"] += 1
            continue
        stripped = tuple(p.strip() for p in parts)
        fixes = ["whitespace_trimmed"] if stripped != tuple(parts) else []
        numbers = [_number(s) for s in stripped[:4]]
        if any(v is None for v in numbers) or not all(_TEXT_OK.fullmatch(s) for s in stripped[4:]):
            dropped["unparsable"] += 1
            continue
        t, x, z, r = (float(v) for v in numbers)  # type: ignore[arg-type]
        if not all(math.isfinite(v) for v in (t, x, z, r)):
            dropped["non_finite"] += 1
        elif not 0 <= t <= MAX_TIME_S or abs(x) > MAX_POSITION_M or abs(z) > MAX_POSITION_M or abs(r) > 1e6:
            dropped["out_of_range"] += 1
        elif t <= last_t:
            dropped["duplicate_time" if t == last_t else "out_of_order"] += 1
        else:
            if not 0.0 <= r < 360.0:
                r %= 360.0
                fixes.append("rot_y_wrapped")
            last_t = t
            kept.append((t, x, z, r))
            texts.append(stripped)
            rows.append(i)
            repaired.append(tuple(fixes))
    values = np.array(kept, dtype=np.float64).reshape(-1, 4)
    return _movement(columns, len(body), values, texts=texts, rows=rows, repaired=repaired, dropped=dropped)


def parse_movement(data: bytes) -> Movement:
    """Parse a movement file (see the module docstring); raise :class:`RejectedFile` if nothing is usable."""
    columns, body, terminated = _header(data)
    return _fast(columns, body) or _slow(columns, body, terminated)
