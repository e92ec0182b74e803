"""The bulk message check and the bulk MCAP record reader never accept what the one-by-one path refuses."""

from __future__ import annotations

import dataclasses
import io
import struct
from pathlib import Path

import pytest
from mcap.records import Chunk, MessageIndex
from mcap.stream_reader import StreamReader

from schemas.errors import MiracleError
from stages.common.io.bulk_check import messages_valid
from stages.common.io.episode_contents import McapContents, check_messages, decode_messages, read_mcap
from stages.common.io.episode_io import encode_episode
from stages.common.io.mcap_records import chunk_records, mcap_records
from tests.stages.common.io.test_episode_io import _data

POSE, RAW = "/participant/pose", "/participant/raw"
#: (topic, bytes replaced, replacement, valid): variants of the writer's messages
MUTATIONS = [
    (POSE, b'"nsec":0', b'"nsec":1000000000', False),  # nsec above the schema's maximum
    (POSE, b'"frame_id":"room"', b'"frame_id":"world"', True),  # another frame: still a valid pose
    (POSE, b'"frame_id":"room"', b'"frame_id":"ro\\u006fm"', True),  # an escape: valid, checked by JSON
    (POSE, b'"frame_id":"room"', b'"frame_id":7', False),  # not a string
    (POSE, b'"x":', b'"x": ', True),  # whitespace: valid JSON outside the template
    (POSE, b'"x":', b'"x":\n', True),  # a line break inside a message
    (POSE, b'{"timestamp"', b'{"extra":1,"timestamp"', True),  # an extra key is allowed by PoseInFrame
    (POSE, b"}}}", b"}}", False),  # not JSON
    (RAW, b'"pos_x":"', b'"pos_x":"' + b"1" * 64, False),  # 64 characters and more: too long
    (RAW, b'"pos_x":"', b'"pos_x":"' + b"1" * 50, True),  # still within 64
    (RAW, b'"time":"0"', b'"time":"0."', False),  # the time pattern
    (RAW, b'"repaired":[]', b'"repaired":["whitespace_trimmed","whitespace_trimmed"]', False),  # not unique
    (RAW, b'"repaired":[]', b'"repaired":["rot_y_wrapped","whitespace_trimmed"]', True),  # unsorted: valid
    (RAW, b'"repaired":[]', b'"repaired":["other"]', False),  # not in the enum
    (RAW, b'"fields":{', b'"fields":{"extra":"1",', False),  # an unknown column
    (RAW, b'"row_index":1', b'"row_index":-1', False),  # a negative row index
]


@pytest.fixture
def contents(tmp_path: Path) -> McapContents:
    path = tmp_path / "e.mcap"
    path.write_bytes(encode_episode(_data()))
    return read_mcap(path)


def _topics(contents: McapContents) -> dict[int, str]:
    return {cid: channel.topic for cid, channel in contents.channels.items()}


def _one_by_one_accepts(contents: McapContents) -> bool:
    try:
        decode_messages(contents, Path("e.mcap"))
    except MiracleError:
        return False
    return True


def test_the_writers_messages_pass_in_bulk(contents: McapContents) -> None:
    assert messages_valid(contents.messages, _topics(contents))
    assert check_messages(contents, Path("e.mcap")) == decode_messages(contents, Path("e.mcap")).meta


@pytest.mark.parametrize(("topic", "old", "new", "valid"), MUTATIONS)
def test_bulk_and_one_by_one_agree(
    contents: McapContents, topic: str, old: bytes, new: bytes, valid: bool
) -> None:
    topics = _topics(contents)
    at = next(i for i, m in enumerate(contents.messages) if topics[m.channel_id] == topic)
    message = contents.messages[at]
    assert old in message.data
    contents.messages[at] = dataclasses.replace(message, data=message.data.replace(old, new, 1))
    assert messages_valid(contents.messages, topics) is valid
    assert _one_by_one_accepts(contents) is valid


def test_a_timestamp_other_than_the_log_time_or_an_unknown_channel_is_refused(
    contents: McapContents,
) -> None:
    topics = _topics(contents)
    for change in ({"log_time": 1}, {"channel_id": 99}):
        copy = list(contents.messages)
        at = next(i for i, m in enumerate(copy) if topics[m.channel_id] == RAW and m.log_time > 0)
        copy[at] = dataclasses.replace(copy[at], **change)  # type: ignore[arg-type]
        assert not messages_valid(copy, topics)
        with pytest.raises(MiracleError):
            check_messages(dataclasses.replace(contents, messages=copy), Path("e.mcap"))


def test_records_equal_mcaps_stream_reader() -> None:
    blob = encode_episode(_data())
    ours = list(mcap_records(blob, 2**20))
    theirs = StreamReader(io.BytesIO(blob), validate_crcs=True).records
    assert ours == [r for r in theirs if not isinstance(r, MessageIndex)]


def _chunk(data: bytes) -> Chunk:
    return Chunk("", data, 0, 0, 0, len(data))


def test_cut_off_chunk_records_are_refused() -> None:
    message = struct.pack("<BQHIQQ", 5, 22 + 3, 1, 0, 0, 0) + b"abc"
    assert [m.data for m in chunk_records(_chunk(message))] == [b"abc"]  # type: ignore[attr-defined]
    for bad in (message[:-1], struct.pack("<BQHIQQ", 5, 10, 1, 0, 0, 0), message + b"\x05\x01"):
        with pytest.raises(ValueError, match=r"cut off|too short"):
            chunk_records(_chunk(bad))
