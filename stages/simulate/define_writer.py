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

from pathlib import Path
from typing import Any

from stages.common.define.files import (
    ResultRow,
    csv_lines,
    movement_file,
    session_directory,
)
from stages.common.define.files import movement_csv as define_movement_csv
from stages.common.define.files import trial_results_csv as define_results_csv
from stages.common.define.format import csv_field, format_single, minijson
from stages.common.io.atomic import atomic_write_text
from stages.simulate.session import SessionRecord, TrialResult

__all__ = ["log_csv", "movement_csv", "session_dir", "trial_results_csv", "write_session"]


def session_dir(root: Path, record: SessionRecord) -> Path:
    """``<root>/<experiment>/<ppid>/S<nnn>``."""
    spec = record.spec
    return Path(root) / session_directory(spec.experiment, spec.ppid, spec.session_num)


def movement_csv(trial: TrialResult, build: str, sound_on: bool) -> str:
    """``player_movement_T<ttt>.csv`` of one trial."""
    tr = trial.track
    sound = [sound_on] * len(tr.t) if build == "release" else None
    return define_movement_csv(tr.t.tolist(), tr.x.tolist(), tr.z.tolist(), tr.yaw.tolist(), sound)


def trial_results_csv(record: SessionRecord) -> str:
    """``trial_results.csv`` (written by DeFINE when the session ends)."""
    spec = record.spec
    rows = (
        ResultRow(
            tr.trial_num,
            tr.block_num,
            tr.trial_in_block,
            tr.start_time,
            tr.end_time,
            tr.duration,
            tr.distance,
            tr.score,
            tr.path_length,
        )
        for tr in record.trials
    )
    method = str(record.scoring_method) if spec.build == "release" else None
    return define_results_csv(spec.experiment, spec.ppid, spec.session_num, rows, method)


def log_csv(record: SessionRecord) -> str:
    """``log.csv``: UXF's session logger (every ``Debug.Log`` with its ``Time.time``)."""
    rows = ["timestamp,log_type,message"]
    rows += [f"{format_single(t)},{kind},{csv_field(msg.replace(',', ''))}" for t, kind, msg in record.log]
    return csv_lines(rows)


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
        atomic_write_text(folder / movement_file(trial.trial_num), text)
    atomic_write_text(folder / "log.csv", log_csv(record))
    atomic_write_text(folder / "trial_results.csv", trial_results_csv(record))
    return folder
