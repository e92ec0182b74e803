"""Plant unique marker strings in every raw field of a DeFINE study that can carry personal data.

:func:`plant` rewrites every session below RAW in place and returns the markers it planted, by field:
the participant id (folder name and every copy inside the files: ``trial_results.csv``'s ``ppid`` and
``directory``, the details' ``ppid``), the details (age, gender, degree, background, an extra key), the
notes, every ``log.csv`` message (with a Windows and a POSIX path holding the marker as user name), the
experiment folder name, extra files and folders named after a marker (a stray file, a movement file whose
name is not DeFINE's), every settings file (an extra key, an extra value, and the locomotion name), and
``trial_results.csv`` (the scoring method and an extra column). A marker is ``zq`` + field tag + 8 hex
digits: no pipeline text, number or digest can contain one by chance.
"""

from __future__ import annotations

import csv
import io
import json
import random
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["Planted", "plant"]

_SETTINGS = (
    "scenarioSettings.json",
    "environmentSettings.json",
    "locomotionSettings.json",
    "scoreSettings.json",
)


@dataclass
class Planted:
    """Markers by field (``field -> [marker, ...]``) and the natural identifiers found in the raw data."""

    by_field: dict[str, list[str]] = field(default_factory=dict)

    def add(self, name: str, marker: str) -> str:
        self.by_field.setdefault(name, []).append(marker)
        return marker

    @property
    def all(self) -> list[str]:
        return sorted({m for ms in self.by_field.values() for m in ms})


def _marker(rng: random.Random, tag: str) -> str:
    return f"zq{tag}{rng.getrandbits(32):08x}"


def _rewrite_csv(path: Path, edit: Callable[[list[list[str]]], list[list[str]]]) -> None:
    rows = list(csv.reader(io.StringIO(path.read_text(encoding="utf-8"))))
    rows = edit(rows)
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows(rows)
    path.write_text(buf.getvalue(), encoding="utf-8")


def _details(path: Path, p: Planted, rng: random.Random, index: int) -> None:
    doc = json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}
    if index % 2:  # half the participants give a free-text age, the rest a number
        doc["age"] = p.add("age", _marker(rng, "age"))
    doc["gender"] = p.add("gender", _marker(rng, "gender"))
    doc["degree"] = p.add("degree", _marker(rng, "degree")) + (" bachelor" if index % 3 == 0 else "")
    doc["background"] = "studied with " + p.add("background", _marker(rng, "background"))
    doc[p.add("details key", _marker(rng, "dkey"))] = p.add("details value", _marker(rng, "dval"))
    path.write_text(json.dumps(doc, indent=4), encoding="utf-8")


def _notes(path: Path, p: Planted, rng: random.Random) -> None:
    doc = {
        "session_marked_as_bad": False,
        "notes": [f"participant {p.add('notes', _marker(rng, 'note'))} ok"],
    }
    doc["experimenter"] = p.add("notes", _marker(rng, "note"))
    path.write_text(json.dumps(doc, indent=4), encoding="utf-8")


def _log(path: Path, p: Planted, rng: random.Random) -> None:
    user = p.add("log user name", _marker(rng, "user"))
    rows = [
        ["timestamp", "log_type", "message"],
        ["0", "Log", f"Loaded: C:\\Users\\{user}\\Desktop\\list.csv"],
        ["1.5", "Warning", f"saved to /home/{user}/define/out"],
        ["2.0", "Error", "operator said " + p.add("log message", _marker(rng, "logmsg"))],
    ]
    old = path.read_text(encoding="utf-8") if path.is_file() else ""
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows(rows)
    path.write_text(buf.getvalue() + "".join(old.splitlines(keepends=True)[1:]), encoding="utf-8")


def _settings(session: Path, p: Planted, rng: random.Random) -> None:
    for name in _SETTINGS:
        path = session / name
        doc = json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}
        doc[p.add("settings key", _marker(rng, "skey"))] = p.add("settings value", _marker(rng, "sval"))
        doc["comment"] = p.add("settings value", _marker(rng, "sval"))
        if name == "locomotionSettings.json":
            doc["locomotion"] = p.add("locomotion name", _marker(rng, "loco"))
        path.write_text(json.dumps(doc, indent=4), encoding="utf-8")


def _trial_results(path: Path, old_ppid: str, new_ppid: str, p: Planted, rng: random.Random) -> None:
    if not path.is_file():
        return
    extra = p.add("trial_results column", _marker(rng, "col"))

    def edit(rows: list[list[str]]) -> list[list[str]]:
        header = rows[0]
        method = p.add("scoring method", _marker(rng, "score")) if "scoring_method" in header else None
        out = [[*header, "experimenter"]]
        for row in rows[1:]:
            if not row:
                continue
            cells = [cell.replace(old_ppid, new_ppid) for cell in row]
            if method is not None:
                cells[header.index("scoring_method")] = method
            out.append([*cells, extra])
        return out

    _rewrite_csv(path, edit)


def plant(raw: Path, seed: int = 0, keep_ids: tuple[str, ...] = ()) -> Planted:
    """Plant markers in every session below ``raw`` (``.../<experiment>/<ppid>/S<nnn>``), in place.
    Participants in ``keep_ids`` keep their own id (a real DeFINE id is a marker of its own)."""
    rng = random.Random(seed)
    p = Planted()
    sessions = sorted(p for p in raw.rglob("S[0-9][0-9][0-9]") if p.is_dir())
    for index, session in enumerate(sessions):
        participant = session.parent
        old_ppid = participant.name
        new_ppid = old_ppid if old_ppid in keep_ids else "P_" + p.add("participant id", _marker(rng, "ppid"))
        _details(session / "participant_details.json", p, rng, index)
        details = json.loads((session / "participant_details.json").read_text(encoding="utf-8"))
        details["ppid"] = new_ppid
        (session / "participant_details.json").write_text(json.dumps(details, indent=4), encoding="utf-8")
        _notes(session / "notes.json", p, rng)
        _log(session / "log.csv", p, rng)
        _settings(session, p, rng)
        _trial_results(session / "trial_results.csv", old_ppid, new_ppid, p, rng)
        stray = session / f"{p.add('file name', _marker(rng, 'file'))}.txt"
        stray.write_text(f"{p.add('stray file content', _marker(rng, 'stray'))}\n", encoding="utf-8")
        first = sorted(session.glob("player_movement_T*.csv"))[0]
        odd = session / f"player_movement_{p.add('movement file name', _marker(rng, 'mfile'))}.csv"
        odd.write_bytes(first.read_bytes())
        (session / p.add("folder name", _marker(rng, "dir"))).mkdir()
        if new_ppid != old_ppid:
            participant.rename(participant.with_name(new_ppid))
    for experiment in sorted({s.parent.parent for s in sessions}):
        scenario, _, locomotion = experiment.name.rpartition("_")
        tag = p.add("experiment folder name", _marker(rng, "exp"))
        experiment.rename(experiment.with_name(f"{scenario}{tag}_{locomotion}"))
    return p
