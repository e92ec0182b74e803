"""Write a simulated session exactly as DeFINE (UXF on Unity/Mono) writes one.

Number formats, from DeFINE's source and the published sample:

- movement files: ``Time.time.ToString()`` (float, 7 significant digits: ``1767.159``) and positions and
  ``rot_y`` with ``ToString("0.####")`` (at most 4 decimals, no trailing zeros: ``-4.42``, ``45``);
  ``Sound On``/``Lights On`` as C# booleans (``True``); lines joined with ``,``, unquoted, ``\\n`` ends.
- ``trial_results.csv``: ``Convert.ToString`` of each value: floats with 7 significant digits
  (``5.580322``), doubles with 15 (``0.277753949165344``).
- ``log.csv``: ``timestamp,log_type,message`` (commas stripped from messages, quotes doubled and quoted).
- JSON: UXF's MiniJSON serializer: 4 spaces per level starting at level 1 (keys at 8 spaces, the closing
  brace at 4), ``"key": value``, no trailing newline; integral numbers without a decimal point.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from stages.common.define.format import (
    LEGACY_MOVEMENT_HEADER,
    LEGACY_RESULT_COLUMNS,
    RELEASE_MOVEMENT_HEADER,
    RELEASE_RESULT_COLUMNS,
    csv_field,
    format_double,
    format_pos,
    format_single,
    minijson,
)
from stages.common.io.atomic import atomic_write_text
from stages.simulate.session import SessionRecord, TrialResult

__all__ = [
    "LEGACY_RESULT_COLUMNS",
    "RELEASE_RESULT_COLUMNS",
    "format_double",
    "format_pos",
    "format_single",
    "minijson",
    "session_dir",
    "write_session",
]


def _lines(rows: Iterable[str]) -> str:
    return "".join(f"{row}\n" for row in rows)


def session_dir(root: Path, record: SessionRecord) -> Path:
    """``<root>/<experiment>/<ppid>/S<nnn>``."""
    spec = record.spec
    return Path(root) / spec.experiment / spec.ppid / f"S{spec.session_num:03d}"


def movement_csv(trial: TrialResult, build: str, sound_on: bool) -> str:
    """``player_movement_T<ttt>.csv`` of one trial."""
    tr = trial.track
    cols = [
        [format_single(v) for v in tr.t.tolist()],
        [format_pos(v) for v in tr.x.tolist()],
        [format_pos(v) for v in tr.z.tolist()],
        [format_pos(v) for v in tr.yaw.astype(np.float32).tolist()],
    ]
    if build == "release":
        flags = f",{sound_on},True"
        rows = (f"{a},{b},{c},{d}{flags}" for a, b, c, d in zip(*cols, strict=True))
        return _lines([RELEASE_MOVEMENT_HEADER, *rows])
    rows = (f"{a},{b},{c},{d}" for a, b, c, d in zip(*cols, strict=True))
    return _lines([LEGACY_MOVEMENT_HEADER, *rows])


def trial_results_csv(record: SessionRecord) -> str:
    """``trial_results.csv`` (written by DeFINE when the session ends)."""
    spec = record.spec
    release = spec.build == "release"
    directory = f"{spec.experiment}/{spec.ppid}/S{spec.session_num:03d}"
    rows = [RELEASE_RESULT_COLUMNS if release else LEGACY_RESULT_COLUMNS]
    for tr in record.trials:
        fields = [
            directory,
            spec.experiment,
            spec.ppid,
            str(spec.session_num),
            str(tr.trial_num),
            str(tr.block_num),
            str(tr.trial_in_block),
            format_single(tr.start_time),
            format_single(tr.end_time),
            format_single(tr.duration),
            format_double(tr.distance),
            format_double(tr.score),
        ]
        if release:
            fields.append(str(record.scoring_method))
        fields += [format_single(tr.path_length), f"player_movement_T{tr.trial_num:03d}.csv"]
        rows.append(",".join(fields))
    return _lines(rows)


def log_csv(record: SessionRecord) -> str:
    """``log.csv``: UXF's session logger (every ``Debug.Log`` with its ``Time.time``)."""
    rows = ["timestamp,log_type,message"]
    rows += [f"{format_single(t)},{kind},{csv_field(msg.replace(',', ''))}" for t, kind, msg in record.log]
    return _lines(rows)


def write_session(root: Path, record: SessionRecord) -> Path:
    """Write every file of ``record`` under ``root`` atomically; return the session folder."""
    folder = session_dir(root, record)
    spec, st = record.spec, record.spec.settings
    jsons: dict[str, Any] = {
        "participant_details": spec.details,
        "environmentSettings": st.environment,
        "locomotionSettings": st.locomotion,
        "scenarioSettings": st.scenario,
        "notes": spec.notes,
    }
    if st.score is not None:
        jsons["scoreSettings"] = st.score
    for name, obj in jsons.items():
        atomic_write_text(folder / f"{name}.json", minijson(obj))
    for trial in record.trials:
        text = movement_csv(trial, spec.build, record.sound_on[trial.trial_num - 1])
        atomic_write_text(folder / f"player_movement_T{trial.trial_num:03d}.csv", text)
    atomic_write_text(folder / "log.csv", log_csv(record))
    atomic_write_text(folder / "trial_results.csv", trial_results_csv(record))
    return folder
