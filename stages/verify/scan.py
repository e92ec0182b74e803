"""Personal-data patterns in decoded text: dates, absolute times, paths, e-mail addresses, DeFINE ids.

:func:`scan_text_for_personal_data` returns one finding per match, naming the kind and the character
offset but never echoing the match (a finding must not leak what it found). The patterns are tuned so
the dataset's own content (pseudonyms, SHA-256 digests, relative paths, numbers) does not match:
compact dates need boundaries free of letters, digits and a decimal point (long fractions pass), paths
need a leading ``/`` not preceded by a word character, ``:`` or ``/`` (so URLs and relative paths pass).
"""

from __future__ import annotations

import re

__all__ = ["PATTERNS", "scan_text_for_personal_data"]

_D = r"(?:0[1-9]|[12]\d|3[01])"
_M = r"(?:0[1-9]|1[0-2])"
_NB = r"(?<![0-9A-Za-z.])"  # not inside a word, a hex digest or a decimal fraction
_NA = r"(?![0-9A-Za-z])"
_ROOTS = r"(?:home|Users|root|tmp|mnt|media|var|opt|srv|etc|data|private|Volumes|work|usr)"

#: (kind, gate, pattern): the cheap ``gate`` (a regex or substrings) must match before ``pattern`` runs.
PATTERNS: tuple[tuple[str, re.Pattern[str] | tuple[str, ...], re.Pattern[str]], ...] = (
    (
        "date (y-m-d)",
        re.compile(r"\d{4}[-/._]\d"),
        re.compile(rf"(?<!\d)(?:19|20)\d\d[-/._]{_M}[-/._]{_D}(?!\d)"),
    ),
    (
        "date (d-m-y)",
        re.compile(r"\d[-/.]\d\d?[-/.]\d{4}"),
        re.compile(r"(?<![\d.])(?:0?[1-9]|[12]\d|3[01])[-/.](?:0?[1-9]|1[0-2])[-/.](?:19|20)\d\d(?![\d.])"),
    ),
    (
        "compact date-time (yymmddHHMMSS)",
        re.compile(r"\d{12}"),
        re.compile(rf"{_NB}\d\d{_M}{_D}(?:[01]\d|2[0-3])[0-5]\d[0-5]\d{_NA}"),
    ),
    ("compact date (yyyymmdd)", re.compile(r"\d{8}"), re.compile(rf"{_NB}(?:19|20)\d\d{_M}{_D}{_NA}")),
    ("DeFINE participant id", ("P_",), re.compile(r"(?<![A-Za-z0-9])P_\d{6,}")),
    (
        "time of day",
        re.compile(r"\d:[0-5]\d"),
        re.compile(r"(?<![\d:])(?:[01]?\d|2[0-3]):[0-5]\d(?::[0-5]\d)?(?![\d:])"),
    ),
    ("windows path", (":\\", ":/", "\\\\"), re.compile(r"(?<![A-Za-z])[A-Za-z]:[\\/]|\\\\[\w.$-]+\\")),
    (
        "posix path",
        ("/",),
        re.compile(rf"(?<![\w.:/~])(?:~/|/{_ROOTS}(?:/|\b))|(?<![\w.:/~<>])/[\w.-]+/[\w.-]+"),
    ),
    ("e-mail address", ("@",), re.compile(r"[\w.+-]+@[\w-]+(?:\.[\w-]+)+")),
)


def _gate_open(gate: re.Pattern[str] | tuple[str, ...], text: str) -> bool:
    if isinstance(gate, tuple):
        return any(token in text for token in gate)
    return gate.search(text) is not None


def scan_text_for_personal_data(text: str) -> list[str]:
    """``["<kind> at offset <n>", ...]`` for every pattern match in ``text`` (empty: nothing found)."""
    findings: list[str] = []
    for kind, gate, pattern in PATTERNS:
        if _gate_open(gate, text):
            findings.extend(f"{kind} at offset {m.start()}" for m in pattern.finditer(text))
    return findings
