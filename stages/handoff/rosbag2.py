"""``--format rosbag2``: each MCAP episode as a rosbag2 bag (MCAP storage), written with ``rosbags``.

Topics of a bag (every stamp is time since the episode start, as in the MCAP episode):

| bag topic | type | from |
| --- | --- | --- |
| ``/tf_static`` | ``tf2_msgs/msg/TFMessage`` (latched) | ``/tf`` (``foxglove.FrameTransform``) |
| ``/scene`` | ``visualization_msgs/msg/MarkerArray`` (latched) | ``/scene`` (``foxglove.SceneUpdate``) |
| ``/clock`` | ``rosgraph_msgs/msg/Clock`` | each participant pose's time (``ros2 bag play`` with sim time) |
| ``/tf`` | ``tf2_msgs/msg/TFMessage`` | ``room`` -> ``participant`` at each participant pose |
| ``/participant/pose`` | ``geometry_msgs/msg/PoseStamped`` | ``/participant/pose`` |
| ``/participant/raw`` | ``miracle_msgs/msg/RawRow`` | ``/participant/raw`` (``miracle.RawRow``) |
| ``/stimulus/pose`` | ``geometry_msgs/msg/PoseStamped`` | ``/stimulus/pose`` (reconstructed) |
| ``/stimulus/fly_<n>/pose`` | ``geometry_msgs/msg/PoseStamped`` | each fly shown (reconstructed) |
| ``/participant/path`` | ``nav_msgs/msg/Path`` | every participant pose, once, at the last one |
| ``/episode`` | ``miracle_msgs/msg/Episode`` (latched) | ``/episode``: the ``episode`` record and the tier |

Time zero is the episode's first kept row (the MCAP episodes' too): no wall-clock time or date reaches a
bag, since when a session took place could identify its participant; ``/clock`` runs from 0.
Chunks are zstd-compressed inside the MCAP file (rosbag2 ``storage`` compression). The bag's
``metadata.yaml`` also carries the episode record as ``custom_data["miracle.episode"]`` (JSON); it and
``/episode`` carry the manifest's tier (:func:`bag_record`), and ``ros_distro`` names the distribution
whose message types the bag uses (:data:`~stages.handoff.rosmsgs.ROS_DISTRO`), not the writing library.
A channel without a mapping raises :class:`BundleError` rather than being dropped.
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
from rosbags.rosbag2.errors import WriterError

from stages.common.io.episode_contents import DecodedEpisode, decode_messages, fly_number, read_mcap
from stages.handoff import ros_convert as conv
from stages.handoff.errors import BundleError
from stages.handoff.rosmsgs import ROS_DISTRO, typestore

__all__ = ["CLOCK_TOPIC", "TF_TOPIC", "TOPICS", "BagSummary", "bag_record", "write_bag"]

_ZERO = QosTime(0, 0)
LATCHED = Qos(
    QosHistory.KEEP_LAST, 1, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL,
    _ZERO, _ZERO, QosLiveliness.AUTOMATIC, _ZERO, False,
)  # fmt: skip


@dataclass(frozen=True)
class _Topic:
    name: str
    msgtype: str
    latched: bool = False


# MCAP topic -> bag topic
TOPICS: dict[str, _Topic] = {
    "/tf": _Topic("/tf_static", "tf2_msgs/msg/TFMessage", latched=True),
    "/scene": _Topic("/scene", "visualization_msgs/msg/MarkerArray", latched=True),
    "/participant/pose": _Topic("/participant/pose", "geometry_msgs/msg/PoseStamped"),
    "/participant/raw": _Topic("/participant/raw", "miracle_msgs/msg/RawRow"),
    "/stimulus/pose": _Topic("/stimulus/pose", "geometry_msgs/msg/PoseStamped"),
}
PATH_TOPIC = _Topic("/participant/path", "nav_msgs/msg/Path")
EPISODE_TOPIC = _Topic("/episode", "miracle_msgs/msg/Episode", latched=True)
CLOCK_TOPIC = _Topic("/clock", "rosgraph_msgs/msg/Clock")
#: the participant as a TF frame (room -> participant), besides its PoseStamped
TF_TOPIC = _Topic("/tf", "tf2_msgs/msg/TFMessage")


@dataclass(frozen=True)
class BagSummary:
    """What one bag holds: its folder (relative to the bundle when built by the stage) and counts."""

    path: Path
    messages: dict[str, int] = field(default_factory=dict)


class _Bag:
    """A rosbags Writer with lazily added connections and per-topic counts."""

    def __init__(self, writer: Writer) -> None:
        self.writer = writer
        self.connections: dict[str, Any] = {}
        self.counts: Counter[str] = Counter()

    def write(self, topic: _Topic, log_time: int, message: Any) -> None:
        if topic.name not in self.connections:
            self.connections[topic.name] = self.writer.add_connection(
                topic.name,
                topic.msgtype,
                typestore=typestore(),
                offered_qos_profiles=[LATCHED] if topic.latched else [],
            )
        data = typestore().serialize_cdr(message, topic.msgtype)
        self.writer.write(self.connections[topic.name], log_time, data)
        self.counts[topic.name] += 1


def _converters(where: str) -> dict[str, Callable[[dict[str, Any]], Any]]:
    return {
        "/tf": conv.tf_message,
        "/scene": lambda m: conv.marker_array(m, where),
        "/participant/pose": conv.pose_stamped,
        "/participant/raw": conv.raw_row,
        "/stimulus/pose": conv.pose_stamped,
    }


def _timeline(decoded: DecodedEpisode, topics: dict[str, _Topic]) -> list[tuple[int, int, str, Any]]:
    """Every message as ``(log_time, topic rank, topic, JSON)``, in time order (topics in their order)."""
    rank = {topic: i for i, topic in enumerate(topics)}
    items = [(ns, rank[t], t, m) for t, msgs in decoded.by_topic.items() for ns, m in msgs]
    return sorted(items, key=lambda item: item[:2])


def bag_record(meta: dict[str, Any], tier: int | str | None) -> dict[str, Any]:
    """The episode record as the bag carries it: the MCAP ``episode`` record plus the manifest's ``tier``
    (absent when no tier was assigned, never null)."""
    return {**meta, "tier": tier} if tier is not None else dict(meta)


def _name_the_distro(writer: Writer) -> None:
    """Make the bag's ``ros_distro`` (metadata.yaml and the MCAP's copy of it) :data:`ROS_DISTRO`:
    rosbags writes its own name there, which ``ros2 bag info`` would show as the distribution."""
    storage = writer.storage
    if storage is None:  # pragma: no cover - only after close
        return
    close = storage.close

    def close_with_distro(version: int, metadata: str) -> None:
        close(version, metadata.replace("ros_distro: rosbags", f"ros_distro: {ROS_DISTRO}"))

    storage.close = close_with_distro  # type: ignore[method-assign]


def _fix_metadata_yaml(bag_dir: Path) -> None:
    path = bag_dir / "metadata.yaml"
    text = path.read_text(encoding="utf-8")
    path.write_text(text.replace("ros_distro: rosbags", f"ros_distro: {ROS_DISTRO}"), encoding="utf-8")


def write_bag(episode: Path, bag_dir: Path, tier: int | str | None) -> BagSummary:
    """Write the MCAP ``episode`` as a new rosbag2 bag folder ``bag_dir`` (which must not exist).

    The episode is read and checked by :mod:`stages.common.io.episode_contents` first, so a damaged or
    tampered file never turns into a bag.
    """
    episode, bag_dir = Path(episode), Path(bag_dir)
    decoded = decode_messages(read_mcap(episode), episode)
    decoded.by_topic.pop("/episode", None)  # the bag's /episode is written from the record, with the tier
    flies = {t: _Topic(t, "geometry_msgs/msg/PoseStamped") for t in decoded.by_topic if fly_number(t)}
    topics = {**TOPICS, **dict(sorted(flies.items(), key=lambda item: fly_number(item[0]) or 0))}
    unknown = sorted(set(decoded.by_topic) - set(topics))
    if unknown:
        msg = f"{episode}: channel {unknown[0]!r} has no rosbag2 mapping; add it to {__name__}.TOPICS"
        raise BundleError(msg)
    converters = {**_converters(str(episode)), **dict.fromkeys(flies, conv.pose_stamped)}
    try:
        writer = Writer(bag_dir, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.MCAP)
    except WriterError as err:
        msg = f"{bag_dir}: cannot start a rosbag2 bag ({err}); remove the folder or choose another --out"
        raise BundleError(msg) from err
    writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)  # zstd MCAP chunks
    record = bag_record(decoded.meta, tier)
    writer.set_custom_data("miracle.episode", json.dumps(record, sort_keys=True, ensure_ascii=False))
    with writer:
        _name_the_distro(writer)
        bag = _Bag(writer)
        bag.write(EPISODE_TOPIC, 0, conv.episode_msg(record, tier))
        poses: list[Any] = []
        last = 0
        for ns, _rank, topic, message in _timeline(decoded, topics):
            ros = converters[topic](message)
            if topic == "/participant/pose":
                bag.write(CLOCK_TOPIC, ns, conv.clock_msg(ns))
                bag.write(TF_TOPIC, ns, conv.participant_tf(message))
                poses.append(ros)
            bag.write(topics[topic], ns, ros)
            last = max(last, ns)
        bag.write(PATH_TOPIC, last, conv.path_msg(poses))
    _fix_metadata_yaml(bag_dir)
    return BagSummary(bag_dir, dict(sorted(bag.counts.items())))
