"""The text of DeFINE's per-session CSV files, shared by the stages that write sessions (simulate, collect).

``player_movement_T<ttt>.csv``: one row per logged frame (``time`` with :func:`format_single`, positions
and ``rot_y`` with :func:`format_pos`; the release build adds ``Sound On`` and ``Lights On``, always
``True``). ``trial_results.csv``: one row per trial (:class:`ResultRow`; the release build adds
``scoring_method``). Every line ends with ``\\n``. Pure functions: the callers write the text atomically.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from stages.common.define.format import (
    LEGACY_MOVEMENT_HEADER,
    LEGACY_RESULT_COLUMNS,
    RELEASE_MOVEMENT_HEADER,
    RELEASE_RESULT_COLUMNS,
    csv_field,
    format_double,
    format_pos,
    format_single,
)

__all__ = [
    "ResultRow",
    "csv_lines",
    "movement_csv",
    "movement_file",
    "session_directory",
    "trial_results_csv",
]


def csv_lines(rows: Iterable[str]) -> str:
    """``rows``, each ended by ``\\n``."""
    return "".join(f"{row}\n" for row in rows)


def session_directory(experiment: str, ppid: str, session_num: int) -> str:
    """The ``directory`` column and the folder below the output root: ``<experiment>/<ppid>/S<nnn>``."""
    return f"{experiment}/{ppid}/S{session_num:03d}"


def movement_file(trial_num: int) -> str:
    """``player_movement_T<ttt>.csv``."""
    return f"player_movement_T{trial_num:03d}.csv"


def movement_csv(
    t: Sequence[float],
    x: Sequence[float],
    z: Sequence[float],
    yaw: Sequence[float],
    sound: Sequence[bool] | None,
) -> str:
    """A movement file's text; ``sound`` per frame for the release build, ``None`` for the legacy one."""
    cols = zip(
        map(format_single, t), map(format_pos, x), map(format_pos, z), map(format_pos, yaw), strict=True
    )
    if sound is None:
        return csv_lines([LEGACY_MOVEMENT_HEADER, *(",".join(c) for c in cols)])
    rows = (f"{a},{b},{c},{d},{s},True" for (a, b, c, d), s in zip(cols, sound, strict=True))
    return csv_lines([RELEASE_MOVEMENT_HEADER, *rows])


@dataclass(frozen=True)
class ResultRow:
    """One trial's ``trial_results.csv`` values (times as DeFINE's ``Time.time``)."""

    trial_num: int
    block_num: int
    trial_in_block: int
    start_time: float
    end_time: float
    duration: float
    distance: float
    score: float
    path_length: float


def trial_results_csv(
    experiment: str, ppid: str, session_num: int, trials: Iterable[ResultRow], scoring_method: str | None
) -> str:
    """``trial_results.csv``; ``scoring_method`` (the score keyword) for the release build, ``None`` for
    the legacy one."""
    directory = session_directory(experiment, ppid, session_num)
    rows = [LEGACY_RESULT_COLUMNS if scoring_method is None else RELEASE_RESULT_COLUMNS]
    for tr in trials:
        fields = [
            directory,
            experiment,
            ppid,
            str(session_num),
            str(tr.trial_num),
            str(tr.block_num),
            str(tr.trial_in_block),
            format_single(tr.start_time),
            format_single(tr.end_time),
            format_single(tr.duration),
            format_double(tr.distance),
            format_double(tr.score),
        ]
        if scoring_method is not None:
            fields.append(csv_field(scoring_method))
        fields += [format_single(tr.path_length), movement_file(tr.trial_num)]
        rows.append(",".join(fields))
    return csv_lines(rows)
