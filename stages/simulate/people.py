"""Who took part and who ran the study: DeFINE participant ids, details, notes and the operator's PC.

DeFINE's participant ids encode the session's start (``P_<yymmddHHMMSS>``); a study runs on weekdays over a
few weeks, one to four sessions a day in office hours. The details and the operator's Windows path are
personal data on purpose: the ingest stage must remove them.
"""

from __future__ import annotations

import datetime as dt
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["Operator", "draw_operators", "participant_details", "session_notes", "study_ppids"]

_GENDERS = ("Female", "Male", "Female", "Male", "Other", "")
_DEGREES = ("Bachelor's", "Master's", "PhD", "High school", "Bachelor's", "Master's", "Other")
_BACKGROUNDS = (
    "",
    "",
    "",
    "Psychology student",
    "Computer science, plays video games every week",
    "Architecture",
    "Mechanical engineering; some VR experience",
    "Nursing",
    "Works in the robotics lab",
    "Left-handed, wears glasses",
    "Never used VR before",
)
_NOTES = (
    "Participant asked for the instructions again before the test block",
    "Mild motion sickness reported after the training block",
    "Headset cable got in the way once",
    "Noise in the corridor during the test block",
)
_USERS = ("Mikko", "anna.k", "VRLab", "researcher", "Sara", "jvirtanen", "Tomi", "lab-user", "Elina")
_FOLDERS = ("Desktop\\listfolder", "Documents\\DeFINE", "Desktop\\experiment\\lists", "Desktop\\define_study")


@dataclass(frozen=True)
class Operator:
    """The experimenter's Windows account and where their participant list lives."""

    user: str
    folder: str

    @property
    def participant_list(self) -> str:
        """The absolute path DeFINE logs when it loads the participant list."""
        return f"C:\\Users\\{self.user}\\{self.folder}\\participant_list.csv"


def study_ppids(n: int, rng: np.random.Generator) -> list[str]:
    """``n`` distinct ids ``P_<yymmddHHMMSS>`` of sessions held on weekdays, 09:00-17:30, from 2018 on."""
    day = dt.datetime(2018, 1, 1) + dt.timedelta(days=int(rng.integers(0, 7 * 365)))
    ids: list[str] = []
    while len(ids) < n:
        day += dt.timedelta(days=1)
        if day.weekday() >= 5 or rng.random() < 0.3:
            continue
        minute = 9 * 60 + int(rng.integers(0, 50))
        for _ in range(int(rng.integers(1, 5))):
            if minute > 17 * 60 + 30 or len(ids) == n:
                break
            when = day + dt.timedelta(minutes=minute, seconds=int(rng.integers(0, 60)))
            ids.append(when.strftime("P_%y%m%d%H%M%S"))
            minute += int(rng.integers(45, 120))
    return ids


def participant_details(ppid: str, rng: np.random.Generator) -> dict[str, Any]:
    """``participant_details.json`` as DeFINE's startup form fills it."""
    age = int(min(68, 18 + rng.gamma(2.0, 4.5)))
    return {
        "ppid": ppid,
        "age": age,
        "gender": str(rng.choice(_GENDERS)),
        "degree": str(rng.choice(_DEGREES)) if age >= 21 else "High school",
        "background": str(rng.choice(_BACKGROUNDS)),
    }


def session_notes(rng: np.random.Generator) -> dict[str, Any]:
    """``notes.json``: never marked bad here; an occasional free-text note."""
    notes = [str(rng.choice(_NOTES))] if rng.random() < 0.2 else []
    return {"session_marked_as_bad": False, "notes": notes}


def draw_operators(rng: np.random.Generator) -> tuple[Operator, ...]:
    """One or two experimenters share the study's lab PC."""
    users = rng.choice(_USERS, size=int(rng.integers(1, 3)), replace=False)
    folder = str(rng.choice(_FOLDERS))
    return tuple(Operator(str(u), folder) for u in users)
