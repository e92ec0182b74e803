"""DeFINE's (UXF on Unity/Mono) number formats and its MiniJSON serializer and parser.

- ``Time.time.ToString()``: float, 7 significant digits (``1767.159``): :func:`format_single`.
- ``float.ToString("0.####")``: at most 4 decimals, no trailing zeros (``-4.42``, ``45``): :func:`format_pos`.
- ``double.ToString()`` on Mono: 15 significant digits (``0.277753949165344``): :func:`format_double`.
- UXF's MiniJSON ``Serialize`` (pretty-printing variant): 4 spaces per level starting at level 1 (keys at
  8 spaces, the closing brace at 4), ``"key": value``, no trailing newline: :func:`minijson`.
- MiniJSON ``Deserialize`` as DeFINE reads its ``StreamingAssets`` files: a number that ``double.TryParse``
  rejects (``0.3f`` in ``Scoring/Method 3.json``) is read as 0: :func:`parse_minijson`.
"""

from __future__ import annotations

import json
import re
from typing import Any

import numpy as np

__all__ = [
    "LEGACY_MOVEMENT_HEADER",
    "LEGACY_RESULT_COLUMNS",
    "RELEASE_MOVEMENT_HEADER",
    "RELEASE_RESULT_COLUMNS",
    "csv_field",
    "format_double",
    "format_pos",
    "format_single",
    "minijson",
    "parse_minijson",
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


def csv_field(text: str) -> str:
    """UXF's CSV cell: quoted (quotes doubled) when it holds a quote, comma or newline."""
    if any(c in text for c in '",\n'):
        return '"' + text.replace('"', '""') + '"'
    return text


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


# A bare word where JSON expects a value that is not a JSON literal or number (``0.3f``): MiniJSON's
# ``double.TryParse`` fails on it and the value becomes 0.
_BAD_NUMBER = re.compile(r"(?<=[:\[,])(\s*)(-?[0-9][0-9.eE+-]*[A-Za-z_][A-Za-z0-9_.]*)(?=\s*[,}\]])")


def parse_minijson(text: str) -> Any:
    """Parse a DeFINE settings file as MiniJSON reads it (raise ``ValueError`` when it is not JSON)."""
    if text.startswith("\ufeff"):
        text = text[1:]
    return json.loads(_BAD_NUMBER.sub(r"\g<1>0", text))
