"""Robust reading of DeFINE's session files: ``trial_results.csv``, settings JSON, ``log.csv``.

Text is decoded as UTF-8 with a BOM stripped and undecodable bytes replaced (they then fail to parse and
are dropped, never silently kept); CRLF and lone CR become LF. Movement files: :mod:`stages.ingest.movement`.
"""

from __future__ import annotations

import csv
import json
import re
from collections import Counter
from typing import Any

__all__ = [
    "MAX_FILE_BYTES",
    "RejectedFile",
    "count_log_lines",
    "decode_text",
    "parse_settings",
    "parse_trial_results",
]

MAX_FILE_BYTES = 256 * 2**20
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
    or None when the file is absent, has no usable header or no data line (an aborted session). A file
    with data lines none of which parses (a field holding a line break splits every row) gives ``{}``: a
    finished session whose results are unknown, so every trial is rejected with that reason, never read as
    an aborted session with unresolved goals."""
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
    data_lines = False
    try:
        for row in reader:
            data_lines = data_lines or any(v.strip() for v in row)
            if len(row) != len(header):
                continue
            record = dict(zip(header, (v.strip() for v in row), strict=True))
            trial = record["trial_num"]
            if trial.isascii() and trial.isdigit() and int(trial) not in results:
                results[int(trial)] = record
    except csv.Error:
        data_lines = True
    return results if results or data_lines else None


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
