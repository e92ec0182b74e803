"""Every decoded byte of a dataset, read independently of the code under test (plain ``mcap`` reader)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from mcap.reader import make_reader


@dataclass
class DatasetText:
    """File names, JSON files, MCAP message payloads, metadata and attachments of a dataset, as text."""

    names: list[str] = field(default_factory=list)
    files: dict[str, str] = field(default_factory=dict)
    messages: list[str] = field(default_factory=list)
    metadata: list[str] = field(default_factory=list)
    attachments: list[str] = field(default_factory=list)

    def everything(self) -> str:
        return "\n".join(
            [*self.names, *self.files.values(), *self.messages, *self.metadata, *self.attachments]
        )

    def summary_texts(self) -> str:
        """All but the per-row messages (where numbers such as row indices legitimately appear)."""
        return "\n".join([*self.names, *self.files.values(), *self.metadata, *self.attachments])

    def message_strings(self) -> set[str]:
        """Every string value inside the decoded messages."""
        found: set[str] = set()
        for text in self.messages:
            stack = [json.loads(text)]
            while stack:
                item = stack.pop()
                if isinstance(item, dict):
                    stack.extend(item.values())
                elif isinstance(item, list):
                    stack.extend(item)
                elif isinstance(item, str):
                    found.add(item)
        return found


def _strings(value: object) -> str:
    """Every key and string inside a decoded JSON value, one per line."""
    found: list[str] = []
    stack = [value]
    while stack:
        item = stack.pop()
        if isinstance(item, dict):
            found.extend(str(k) for k in item)
            stack.extend(item.values())
        elif isinstance(item, list):
            stack.extend(item)
        elif isinstance(item, str):
            found.append(item)
    return "\n".join(found)


def read_dataset_text(folder: Path) -> DatasetText:
    out = DatasetText()
    for path in sorted(folder.rglob("*")):
        rel = path.relative_to(folder).as_posix()
        out.names.append(rel)
        if path.suffix == ".json":
            text = path.read_text("utf-8")
            out.files[rel] = text + "\n" + _strings(json.loads(text))
        if path.suffix != ".mcap":
            continue
        with path.open("rb") as handle:
            reader = make_reader(handle)
            for _schema, _channel, message in reader.iter_messages():
                out.messages.append(message.data.decode("utf-8"))
            summary = reader.get_summary()
            assert summary is not None
            for channel in summary.channels.values():
                out.metadata.append(channel.topic + "\n" + _strings(channel.metadata))
            for record in reader.iter_metadata():
                values = "\n".join(f"{k}\n{v}\n{_strings(json.loads(v))}" for k, v in record.metadata.items())
                out.metadata.append(record.name + "\n" + values)
            for attachment in reader.iter_attachments():
                out.attachments.append(attachment.name + attachment.data.decode("utf-8", "replace"))
    return out
