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

_BASE = "directory,experiment,ppid,session_num,trial_num,block_num,trial_num_in_block,start_time,end_time"
LEGACY_RESULT_COLUMNS = f"{_BASE},time,distance,score,path_length,player_movement_filename"
RELEASE_RESULT_COLUMNS = f"{_BASE},time,distance,score,scoring_method,path_length,player_movement_filename"
LEGACY_MOVEMENT_HEADER = "time,pos_x,pos_z,rot_y"
RELEASE_MOVEMENT_HEADER = "time,pos_x,pos_z,rot_y,Sound On,Lights On"


def format_single(value: float) -> str:
    """C# ``float.ToString()``: the float32 value to 7 significant digits."""
    return f"{float(np.float32(value)):.7g}".replace("e", "E")


def format_double(value: float) -> str:
    """C# ``double.ToString()`` on Mono: 15 significant digits."""
    return f"{value:.15g}".replace("e", "E")


def format_pos(value: float) -> str:
    """C# ``float.ToString("0.####")``."""
    text = f"{float(np.float32(value)):.4f}".rstrip("0").rstrip(".")
    return "0" if text == "-0" else text


def _json_number(value: float | int) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int) or float(value).is_integer():
        return str(int(value))
    return repr(float(value)).replace("e", "E")


def _json_string(text: str) -> str:
    escapes = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\f": "\\f", "\n": "\\n", "\r": "\\r", "\t": "\\t"}
    out = [escapes.get(c, c if 32 <= ord(c) <= 126 else f"\\u{ord(c):04x}") for c in text]
    return '"' + "".join(out) + '"'


def minijson(value: Any, level: int = 1) -> str:
    """UXF's MiniJSON ``Serialize`` (its pretty-printing variant)."""
    if value is None:
        return "null"
    if isinstance(value, str):
        return _json_string(value)
    if isinstance(value, bool | int | float):
        return _json_number(value)
    pad = " " * 4 * (level + 1)
    if isinstance(value, dict):
        items = [f"{_json_string(str(k))}: {minijson(v, level + 1)}" for k, v in value.items()]
        return "{\n" + pad + f",\n{pad}".join(items) + "\n" + " " * 4 * level + "}"
    if isinstance(value, list | tuple):
        items = [minijson(v, level + 1) for v in value]
        return "[\n" + pad + f",\n{pad}".join(items) + "\n" + " " * 4 * level + "]"
    msg = f"cannot write {type(value).__name__} as DeFINE JSON"
    raise TypeError(msg)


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


def _csv_field(text: str) -> str:
    if any(c in text for c in '",\n'):
        return '"' + text.replace('"', '""') + '"'
    return text


def log_csv(record: SessionRecord) -> str:
    """``log.csv``: UXF's session logger (every ``Debug.Log`` with its ``Time.time``)."""
    rows = ["timestamp,log_type,message"]
    rows += [f"{format_single(t)},{kind},{_csv_field(msg.replace(',', ''))}" for t, kind, msg in record.log]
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
