"""Robot runs recorded as ROS 2 bags: rosbag2 folders with MCAP storage, ``ros2msg`` schemas, CDR messages.

:class:`BagRecorder` writes what a robot run sent and received (``/cmd_vel``, ``/odom``, ``/tf``, ``/clock``,
the light detections, the plan, the node's state) as a rosbag2 folder (``metadata.yaml`` and one ``.mcap``):
what ``ros2 bag play``, rosbags (``rosbags.rosbag2.Reader``), ``mcap`` and Foxglove open. Messages are the
CDR bytes that went over DDS (:mod:`stages.common.ros2.msgs`); schemas are the ROS 2 ``.msg`` definitions of
the ``jazzy`` typestore of rosbags. Log times are the wall clock (ns since the epoch) when the message was
sent or received, as ``ros2 bag record`` stamps them; header stamps are the robot's (simulated) time, which
``/clock`` carries. So a recording is not byte-for-byte reproducible; the human episodes' Foxglove MCAP
files (``stages.common.io``) stay the deterministic record.

The folder appears whole: it is written under a temporary name beside ``path`` and renamed on
:meth:`BagRecorder.close`; a run that dies leaves only the temporary folder, which the next run replaces.
"""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path
from types import TracebackType

from cyclonedds.idl import IdlStruct
from rosbags.interfaces import (
    Connection,
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from stages.common.ros2.msgs import ROS_NAME

__all__ = ["ROS_DISTRO", "BagRecorder"]

ROS_DISTRO = "jazzy"
_TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
_ZERO = QosTime(0, 0)


def _qos(latched: bool) -> Qos:
    return Qos(
        QosHistory.KEEP_LAST,
        1 if latched else 10,
        QosReliability.RELIABLE,
        QosDurability.TRANSIENT_LOCAL if latched else QosDurability.VOLATILE,
        _ZERO, _ZERO, QosLiveliness.AUTOMATIC, _ZERO, False,
    )  # fmt: skip


class BagRecorder:
    """Record ROS 2 messages into a rosbag2 (MCAP) folder at ``path`` (module doc)."""

    def __init__(self, path: Path, *, latched: frozenset[str] = frozenset()) -> None:
        self.path = Path(path)
        self._tmp = self.path.parent / f".{self.path.name}.tmp-{os.getpid()}"
        if self._tmp.exists():
            shutil.rmtree(self._tmp)
        self._tmp.mkdir(parents=True)
        self._writer = Writer(self._tmp / self.path.name, version=9, storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        self._latched = latched
        self._connections: dict[str, Connection] = {}
        self.counts: dict[str, int] = {}

    def write(self, topic: str, msg: IdlStruct, log_ns: int | None = None) -> None:
        """Add ``msg`` on ``topic`` at wall time ``log_ns`` (now when None)."""
        self.write_cdr(topic, ROS_NAME[type(msg)], msg.serialize(), log_ns)

    def write_cdr(self, topic: str, msgtype: str, data: bytes, log_ns: int | None = None) -> None:
        conn = self._connections.get(topic)
        if conn is None:
            conn = self._connections[topic] = self._writer.add_connection(
                topic,
                msgtype,
                typestore=_TYPESTORE,
                offered_qos_profiles=[_qos(topic in self._latched)],
            )
        self._writer.write(conn, time.time_ns() if log_ns is None else log_ns, data)
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def close(self) -> Path:
        """Finish the bag and move it into place; returns its folder."""
        self._writer.close()
        if self.path.exists():
            shutil.rmtree(self.path)
        (self._tmp / self.path.name).rename(self.path)
        shutil.rmtree(self._tmp)
        return self.path

    def abort(self) -> None:
        """Drop the unfinished bag."""
        try:
            self._writer.close()
        finally:
            shutil.rmtree(self._tmp, ignore_errors=True)

    def __enter__(self) -> BagRecorder:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, err: BaseException | None, tb: TracebackType | None
    ) -> None:
        if kind is None:
            self.close()
        else:
            self.abort()
