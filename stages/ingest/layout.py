"""The layout id: which goals, starts and room an episode's trial was run in, as a short stable hash.

``layout = "L" + the first 12 hex digits of SHA-256("miracle-layout/1|" + canonical JSON of {goals, starts,
room})``: the settings' ``end_N`` ``[x, z]`` and ``start_N`` ``[x, z, rot_y]`` in order and the room's
``[width, depth]``. It lets evaluation hold layouts out (no test layout in training). It is not personal
data: it is computed from the experimenter's scenario and environment settings only (no participant id,
date, time, answer or pseudonym key goes in), it says no more than the episode's ``goals``, scene and
``room_size`` already say, and every participant run in one scenario (e.g. DeFINE's ``scenario1``) shares
it. The ``L`` prefix keeps a digits-only hash from reading as a compact date to ``miracle verify``.
"""

from __future__ import annotations

import hashlib
import json

from stages.ingest.settings import SessionSettings

__all__ = ["layout_id"]


def layout_id(settings: SessionSettings) -> str:
    """The layout id of a session's settings (module doc)."""
    doc = {
        "goals": [list(g) for g in settings.goals],
        "starts": [list(s) for s in settings.starts],
        "room": [settings.room_size[0], settings.room_size[2]],
    }
    text = "miracle-layout/1|" + json.dumps(doc, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return "L" + hashlib.sha256(text.encode()).hexdigest()[:12]
