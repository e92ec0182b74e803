"""Personal-data patterns in decoded text: dates, absolute times, paths, e-mail addresses, DeFINE ids.

:func:`scan_text_for_personal_data` returns one finding per match, naming the kind and the character
offset but never echoing the match (a finding must not leak what it found). The patterns are tuned so
the dataset's own content (pseudonyms, SHA-256 digests, relative paths, numbers) does not match:
compact dates need boundaries free of letters, digits and a decimal point (long fractions pass), paths
need a leading ``/`` not preceded by a word character, ``:`` or ``/`` (so URLs and relative paths pass).

Speed: a pattern runs only where its cheap gate opens. For ASCII text the digit gates are substring
tests on a copy with every digit made ``0`` (:data:`DIGIT_GATES`: a match of the pattern implies one
of the substrings there, or of :data:`FOLDED_GATES` on a copy that also makes ``-`` and ``/`` a ``.``, so one
substring stands for every separator), which ``bytes.find`` does at memory speed; a literal gate of
several bytes is tried only when one of its :data:`GATE_CHARS` is in the text; other text uses the regex gates
(``\\d`` also matches non-ASCII digits). The compact dates, whose matches are runs of exactly 8 or 12
digits between boundaries, are found in ASCII text as such runs on that copy (:data:`DIGIT_RUNS`, the
literal first, so the search runs at memory speed), each run's digits then matched. The findings are
the same either way (``tests/stages/verify/test_scan_gates.py``).
"""

from __future__ import annotations

import re

__all__ = [
    "DIGIT_GATES",
    "DIGIT_RUNS",
    "FOLDED_GATES",
    "GATE_CHARS",
    "PATTERNS",
    "scan_exact_poses",
    "scan_text_for_personal_data",
]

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


def _seps(*parts: str | tuple[str, ...]) -> tuple[bytes, ...]:
    """Every concatenation of one choice per part (a str part is fixed, a tuple lists the choices)."""
    out = [""]
    for part in parts:
        out = [o + c for o in out for c in ((part,) if isinstance(part, str) else part)]
    return tuple(o.encode("ascii") for o in out)


_YMD, _DMY = ("-", "/", ".", "_"), ("-", "/", ".")
#: kind -> substrings of the digits-as-"0" ASCII text, one of which every match of the kind's pattern
#: holds (the regex gates of :data:`PATTERNS`, as literal tests), or one expression that every match holds
DIGIT_GATES: dict[str, tuple[bytes, ...] | re.Pattern[bytes]] = {
    "date (y-m-d)": _seps("0000", _YMD, "0"),
    "date (d-m-y)": re.compile(rb"0[-/.]00?[-/.]0000"),  # one search, not 18 substring tests
    "time of day": (b"0:0",),
}
#: The same gates as substrings of the *folded* copy (digits as "0", ``-`` and ``/`` as ``.``), where a
#: separator of ``[-/.]`` is one byte: y-m-d is 2 tests instead of 4, d-m-y 2 instead of a regex search
#: (``0[-/.]00?[-/.]0000`` on the digits-as-"0" copy is exactly ``0.0.0000`` or ``0.00.0000`` here).
FOLDED_GATES: dict[str, tuple[bytes, ...]] = {
    "date (y-m-d)": (b"0000.0", b"0000_0"),
    "date (d-m-y)": (b"0.0.0000", b"0.00.0000"),
    "time of day": (b"0:0",),
}
#: kind -> characters one of which every substring of its literal gate holds: when none is in the text
#: (one ``memchr``-speed test each), the gate's slower multi-byte substring tests are skipped.
GATE_CHARS: dict[str, tuple[str, ...]] = {"windows path": ("\\", "/"), "DeFINE participant id": ("P",)}


def _digit_run(n: int) -> re.Pattern[bytes]:
    """A run of exactly ``n`` digits on the digits-as-"0" copy, with the compact dates' boundaries
    (``_NB`` before, ``_NA`` after), the literal first: found at memory speed, not tried at every offset."""
    zeros = b"0" * n
    return re.compile(zeros + rb"(?<![0-9A-Za-z.]" + zeros + rb")(?![0-9A-Za-z])")


#: kind -> (its runs of digits, what the digits must be): every match of the kind's pattern in ASCII text
#: is such a run whose digits match, and each such run is a match (no two runs overlap).
DIGIT_RUNS: dict[str, tuple[re.Pattern[bytes], re.Pattern[str]]] = {
    "compact date-time (yymmddHHMMSS)": (
        _digit_run(12),
        re.compile(rf"\d\d{_M}{_D}(?:[01]\d|2[0-3])[0-5]\d[0-5]\d"),
    ),
    "compact date (yyyymmdd)": (_digit_run(8), re.compile(rf"(?:19|20)\d\d{_M}{_D}")),
}
_ZERO_DIGITS = bytes.maketrans(b"0123456789", b"0" * 10)
_FOLD = bytes.maketrans(b"0123456789-/", b"0" * 10 + b"..")


#: An ASCII text's digits-as-"0" copy and its folded copy (:data:`FOLDED_GATES`); None for other text.
_Copies = tuple[bytes, bytes] | None


def _gate_open(kind: str, gate: re.Pattern[str] | tuple[str, ...], text: str, copies: _Copies) -> bool:
    if isinstance(gate, tuple):
        if kind in GATE_CHARS and not any(char in text for char in GATE_CHARS[kind]):
            return False
        return any(token in text for token in gate)
    if copies is not None and kind in FOLDED_GATES:
        return any(token in copies[1] for token in FOLDED_GATES[kind])
    if copies is not None and kind in DIGIT_GATES:
        digit_gate = DIGIT_GATES[kind]
        if isinstance(digit_gate, re.Pattern):
            return digit_gate.search(copies[0]) is not None
        return any(token in copies[0] for token in digit_gate)
    return gate.search(text) is not None


def _matches(
    kind: str, gate: re.Pattern[str] | tuple[str, ...], pattern: re.Pattern[str], text: str, copies: _Copies
) -> list[int]:
    """The offsets of ``pattern``'s matches in ``text`` (only where its gate opens)."""
    if copies is not None and kind in DIGIT_RUNS:
        runs, digits = DIGIT_RUNS[kind]
        return [m.start() for m in runs.finditer(copies[0]) if digits.fullmatch(text, m.start(), m.end())]
    if _gate_open(kind, gate, text, copies):
        return [m.start() for m in pattern.finditer(text)]
    return []


def scan_text_for_personal_data(text: str) -> list[str]:
    """``["<kind> at offset <n>", ...]`` for every pattern match in ``text`` (empty: nothing found)."""
    findings: list[str] = []
    copies: _Copies = None
    if text.isascii():
        encoded = text.encode("ascii")
        copies = encoded.translate(_ZERO_DIGITS), encoded.translate(_FOLD)
    for kind, gate, pattern in PATTERNS:
        findings.extend(f"{kind} at offset {start}" for start in _matches(kind, gate, pattern, text, copies))
    return findings


#: :data:`DIGIT_RUNS`' digit patterns for ASCII bytes (where ``\\d`` is an ASCII digit, as in ASCII text)
_ASCII_DIGITS = {
    kind: re.compile(digits.pattern.encode("ascii")) for kind, (_runs, digits) in DIGIT_RUNS.items()
}


def scan_exact_poses(data: bytes) -> list[str]:
    """:func:`scan_text_for_personal_data` of the text of ``data``, lines each a pose in the episode
    writer's exact form (:func:`miracle_reader.episode.exact_poses` accepted them, so ``data`` is ASCII
    without a ``\\`` and its text is ``data`` decoded): ``{"timestamp":{"sec":I,"nsec":I},"frame_id":
    "room","pose":{"position":{"x":N,"y":N,"z":N},"orientation":{"x":0.0,"y":0.0,"z":N,"w":N}}}`` with
    ``I`` a JSON integer and ``N`` a JSON number. Only the compact dates can match there, so only they are
    searched, on the bytes; the findings are the same (``tests/stages/verify/test_scan_gates.py``):

    - a date (y-m-d or d-m-y) needs two separators ``[-/._]`` each between digits; a JSON number holds at
      most one (the ``.``; a sign follows ``:`` or ``e``/``E``), and no two numbers touch;
    - a time of day needs a digit before a ``:``; every ``:`` follows a ``"``;
    - a path needs ``/``, ``\\`` or ``~``, an e-mail ``@``, a DeFINE id ``P``: none is in such text.
    """
    zeroed = data.translate(_ZERO_DIGITS)
    return [
        f"{kind} at offset {m.start()}"
        for kind, _gate, _pattern in PATTERNS
        if kind in DIGIT_RUNS
        for m in DIGIT_RUNS[kind][0].finditer(zeroed)
        if _ASCII_DIGITS[kind].fullmatch(data, m.start(), m.end())
    ]
