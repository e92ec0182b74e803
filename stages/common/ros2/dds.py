"""DDS with ROS 2's conventions: ``rt/`` topic names, XCDR1 payloads, QoS profiles and the domain as settings.

:class:`Bus` is one DomainParticipant on ``DdsSettings.domain_id``; its writers and readers take ROS topic
names (``/cmd_vel`` becomes the DDS topic ``rt/cmd_vel``, as rmw_cyclonedds names it) and the structs of
:mod:`stages.common.ros2.msgs`. ``DdsSettings.config``: ``loopback`` (default) is the shipped
``cyclonedds_loopback.xml`` (the loopback interface only, no multicast: nothing leaves the machine),
``system`` leaves CycloneDDS to its own configuration (``CYCLONEDDS_URI``, else every interface, as a ROS 2
node on rmw_cyclonedds has), anything else is a path or URI of a CycloneDDS XML file.

QoS (:class:`QosProfile`): ``sensor`` (best effort, keep last 1: what a ROS 2 driver's ``/cmd_vel``
subscriber and sensor topics use), ``reliable`` (keep last 10: ROS 2's default), ``latched`` (reliable,
transient local, keep last 1: maps). Every writer offers XCDR1 only, the representation ROS 2 uses.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Generic, Literal, TypeVar

from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState, WaitSet
from cyclonedds.domain import Domain, DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.pub import DataWriter
from cyclonedds.qos import Policy, Qos
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from schemas.errors import MiracleError
from stages.common.ros2.names import MAX_DOMAIN_ID

__all__ = [
    "LOOPBACK_CONFIG",
    "QOS_PROFILES",
    "Bus",
    "DdsError",
    "DdsSettings",
    "Inbox",
    "QosProfile",
    "dds_topic",
    "matched",
    "qos",
    "wait_matched",
]

LOOPBACK_CONFIG = "cyclonedds_loopback.xml"

M = TypeVar("M", bound=IdlStruct)
# CycloneDDS allows one configured Domain per id per process; every Bus on that id shares it.
_DOMAINS: dict[int, tuple[str | None, Domain | None]] = {}


class DdsError(MiracleError):
    """A DDS setting or entity failed (bad domain id, unreadable config, a peer that never answers)."""


@dataclass(frozen=True)
class QosProfile:
    reliable: bool
    depth: int
    transient_local: bool = False


QOS_PROFILES: dict[str, QosProfile] = {
    "sensor": QosProfile(reliable=False, depth=1),
    "reliable": QosProfile(reliable=True, depth=10),
    "latched": QosProfile(reliable=True, depth=1, transient_local=True),
}
QosName = Literal["sensor", "reliable", "latched"]


def qos(profile: QosProfile) -> Qos:
    """The cyclonedds QoS of a profile (XCDR1 data representation, as ROS 2)."""
    policies: list[Any] = [
        Policy.Reliability.Reliable(duration(seconds=1))
        if profile.reliable
        else Policy.Reliability.BestEffort,
        Policy.History.KeepLast(profile.depth),
        Policy.Durability.TransientLocal if profile.transient_local else Policy.Durability.Volatile,
        Policy.DataRepresentation(use_cdrv0_representation=True),
    ]
    return Qos(*policies)


def dds_topic(name: str) -> str:
    """The DDS topic of a ROS 2 topic: ``/cmd_vel`` -> ``rt/cmd_vel``."""
    if not name.startswith("/") or name.endswith("/") or "//" in name:
        raise DdsError(f"topic {name!r}: a ROS 2 topic name is absolute, like /cmd_vel")
    return "rt" + name


@dataclass(frozen=True)
class DdsSettings:
    """Where the DDS traffic goes: the domain id and the CycloneDDS configuration (module doc)."""

    domain_id: int = 0
    config: str = "loopback"

    def __post_init__(self) -> None:
        if not 0 <= self.domain_id <= MAX_DOMAIN_ID:
            raise DdsError(f"DDS domain id {self.domain_id}: must be 0-{MAX_DOMAIN_ID}")

    def config_xml(self) -> str | None:
        """The XML text (or URI) handed to CycloneDDS; None for ``system``."""
        if self.config == "system":
            return None
        if self.config == "loopback":
            return resources.files(__package__).joinpath(LOOPBACK_CONFIG).read_text(encoding="utf-8")
        path = Path(self.config)
        if not path.is_file():
            raise DdsError(
                f"--dds-config {self.config}: no such CycloneDDS XML file (or use loopback/system)"
            )
        return path.resolve().as_uri()


class Inbox(Generic[M]):
    """A reader with a wait set: ``take()`` what arrived, ``wait(seconds)`` for more."""

    def __init__(self, participant: DomainParticipant, reader: DataReader[M]) -> None:
        self.reader = reader
        self._cond = ReadCondition(reader, ViewState.Any | InstanceState.Any | SampleState.NotRead)
        self._waitset = WaitSet(participant)
        self._waitset.attach(self._cond)

    def take(self) -> list[M]:
        out: list[M] = []
        while batch := self.reader.take(N=64, condition=self._cond):
            out.extend(batch)
        return out

    def wait(self, seconds: float) -> bool:
        """Whether data arrived within ``seconds``."""
        return bool(self._waitset.wait(duration(seconds=max(0.0, seconds))) > 0)


@dataclass
class Bus:
    """One DomainParticipant on ``settings`` with writers and readers by ROS 2 topic name."""

    settings: DdsSettings = field(default_factory=DdsSettings)

    def __post_init__(self) -> None:
        xml = self.settings.config_xml()
        domain_id = self.settings.domain_id
        known = _DOMAINS.get(domain_id)
        if known is not None and known[0] != xml:
            raise DdsError(f"DDS domain {domain_id} already runs with another config in this process")
        try:
            if known is None:
                _DOMAINS[domain_id] = (xml, Domain(domain_id, xml) if xml is not None else None)
            self.participant = DomainParticipant(self.settings.domain_id)
        except Exception as err:  # cyclonedds raises DDSException with a code only
            raise DdsError(
                f"DDS domain {self.settings.domain_id} (config {self.settings.config}) did not start: {err}"
            ) from err
        self._topics: dict[str, Topic[Any]] = {}

    def _topic(self, name: str, cls: type[M]) -> Topic[M]:
        topic = self._topics.get(name)
        if topic is None:
            topic = self._topics[name] = Topic(self.participant, dds_topic(name), cls)
        return topic

    def writer(self, name: str, cls: type[M], profile: QosName | QosProfile = "reliable") -> DataWriter[M]:
        p = QOS_PROFILES[profile] if isinstance(profile, str) else profile
        return DataWriter(self.participant, self._topic(name, cls), qos=qos(p))

    def inbox(self, name: str, cls: type[M], profile: QosName | QosProfile = "reliable") -> Inbox[M]:
        p = QOS_PROFILES[profile] if isinstance(profile, str) else profile
        return Inbox(self.participant, DataReader(self.participant, self._topic(name, cls), qos=qos(p)))


def matched(entity: DataWriter[Any] | DataReader[Any]) -> int:
    """How many remote readers (of a writer) or writers (of a reader) are matched now."""
    if isinstance(entity, DataWriter):
        return int(entity.get_publication_matched_status().current_count)  # type: ignore[no-untyped-call]
    return int(entity.get_subscription_matched_status().current_count)  # type: ignore[no-untyped-call]


def wait_matched(entities: list[Any], timeout_s: float = 10.0) -> bool:
    """Whether every writer and reader in ``entities`` has a match within ``timeout_s`` (discovery)."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if all(matched(e) for e in entities):
            return True
        time.sleep(0.01)
    return False
