"""Write a browser session in DeFINE's exact on-disk layout, one atomic file at a time.

``<out>/<experiment>/<ppid>/S<nnn>/`` (the next free ``nnn`` for that ppid, as DeFINE numbers sessions)
holds, from the session's start: ``participant_details.json``, ``notes.json`` and the settings copies
(``scenarioSettings.json``, ``environmentSettings.json``, ``locomotionSettings.json``,
``scoreSettings.json``), MiniJSON as UXF writes them. After each trial: ``player_movement_T<ttt>.csv``
(release build columns ``time,pos_x,pos_z,rot_y,Sound On,Lights On``), then ``trial_results.csv`` and
``log.csv`` rewritten with every finished trial (DeFINE writes these two only when the session ends; here a
closed tab keeps the results of every finished trial). Every write is atomic: a file is complete or absent.
The active goal of a test trial is in no file, as in DeFINE.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from stages.collect.settings import StudySettings
from stages.collect.trial import TrialRecord
from stages.common.define.files import (
    ResultRow,
    csv_lines,
    movement_csv,
    movement_file,
    session_directory,
    trial_results_csv,
)
from stages.common.define.format import format_single, minijson
from stages.common.io.atomic import atomic_write_text

__all__ = ["SessionWriter", "allocate_session"]

_MAX_SESSIONS = 999


def allocate_session(out: Path, experiment: str, ppid: str) -> tuple[Path, int]:
    """Create and return the next free ``<out>/<experiment>/<ppid>/S<nnn>`` (exclusive: two sessions never
    share a folder) and its number."""
    parent = Path(out) / experiment / ppid
    parent.mkdir(parents=True, exist_ok=True)
    for number in range(1, _MAX_SESSIONS + 1):
        folder = parent / f"S{number:03d}"
        try:
            folder.mkdir()
        except FileExistsError:
            continue
        return folder, number
    msg = f"{parent}: already {_MAX_SESSIONS} sessions for this participant"
    raise OSError(msg)


class SessionWriter:
    """The files of one session folder (the server writes one trial of a session at a time)."""

    def __init__(self, folder: Path, settings: StudySettings, ppid: str, session_num: int) -> None:
        self.folder, self.settings, self.ppid, self.session_num = Path(folder), settings, ppid, session_num
        self.trials: list[TrialRecord] = []

    @property
    def directory(self) -> str:
        """The ``directory`` column: ``<experiment>/<ppid>/S<nnn>``."""
        return session_directory(self.settings.experiment, self.ppid, self.session_num)

    def start(self, details: dict[str, Any], notes: tuple[str, ...] = ()) -> None:
        """Write what DeFINE knows when the session starts: the details, the notes and the settings copies."""
        st = self.settings
        jsons: dict[str, Any] = {
            "participant_details": {"ppid": self.ppid, **details},
            "notes": {"session_marked_as_bad": False, "notes": list(notes)},
            "scenarioSettings": st.scenario,
            "environmentSettings": st.environment,
            "locomotionSettings": st.locomotion,
            "scoreSettings": st.score,
        }
        for name, obj in jsons.items():
            atomic_write_text(self.folder / f"{name}.json", minijson(obj))

    def add_trial(self, record: TrialRecord) -> None:
        """Write the trial's movement file, then the results and the log with every finished trial.

        The trial counts as written only when all three are on disk; if a write fails (disk full), posting
        the same trial again rewrites all three."""
        # the record's times are already as logged (at most 4 decimals: trial.check_trial)
        columns = (record.t.tolist(), record.x.tolist(), record.z.tolist(), record.yaw.tolist())
        text = movement_csv(*columns, record.sound.tolist())
        name = movement_file(record.spec.trial_num)
        trials = [*self.trials, record]
        atomic_write_text(self.folder / name, text)
        atomic_write_text(self.folder / "trial_results.csv", self._results(trials))
        atomic_write_text(self.folder / "log.csv", self._log(trials))
        self.trials = trials

    def _results(self, trials: list[TrialRecord]) -> str:
        rows = (
            ResultRow(
                tr.spec.trial_num,
                tr.spec.block_num,
                tr.spec.trial_in_block,
                tr.start_time,
                tr.end_time,
                tr.duration,
                tr.distance,
                tr.score,
                tr.path_length,
            )
            for tr in trials
        )
        keyword = str(self.settings.score["keyword"])
        return trial_results_csv(self.settings.experiment, self.ppid, self.session_num, rows, keyword)

    def _log(self, trials: list[TrialRecord]) -> str:
        rows = ["timestamp,log_type,message"]
        rows += [f"{format_single(tr.end_time)},Log,Ending trial" for tr in trials]
        return csv_lines(rows)
