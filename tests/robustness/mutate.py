"""Mutations of real DeFINE files: what a crashed logger, a full disk, a careless copy or a hostile sender
makes of them.

A :class:`Mutation` is plain data (kind, target file, a few numbers), drawn by :func:`mutations` (a
hypothesis strategy) and applied by :func:`apply` to a session folder, so a failing example prints as a
readable recipe and shrinks well. Byte mutations change one file's bytes; tree mutations rename, replace
or link files and folders (names with ``..``, non-UTF-8 names, symlinks out of the raw folder, loops).
"""

from __future__ import annotations

import json
import os
import random
from dataclasses import dataclass
from pathlib import Path

from hypothesis import strategies as st

__all__ = ["BYTE_KINDS", "TREE_KINDS", "Mutation", "apply", "mutations"]

#: Values that break numbers: huge, tiny, non-finite, not numbers at all, other scripts' digits.
HOSTILE_NUMBERS = (
    "1e20", "-1e20", "1e308", "1e400", "-1e400", "9223372036854775807", "18446744073709551616",
    "nan", "NaN", "inf", "-inf", "Infinity", "1_000", "0x1f", "", " ", "--1", "1e", "\u00b2", "\u0663\u0662",
    "\uff11", "4" * 400, "0.000000000000000000001", "-0", "1,5",
)  # fmt: skip
#: JSON values put in place of a settings or details value.
HOSTILE_JSON = (
    "NaN", "Infinity", "-Infinity", "1e308", "-1e308", "1e400", "-1", "0", "true", "null", '""', '"\u00b2"',
    '"x"', "[]", "{}", "[1e308, 1e308, 1e308]", "[NaN, 1, 2]", '"' + "A" * 100_000 + '"', "9" * 5000,
)  # fmt: skip
BYTE_KINDS = (
    "truncate", "junk", "flip", "non_utf8", "bom_crlf", "swap_columns", "drop_column", "extra_column",
    "huge_value", "blank_lines", "reverse_rows", "duplicate_rows", "empty", "json_value", "json_drop_key",
    "json_deep", "json_huge",
)  # fmt: skip
TREE_KINDS = (
    "dotdot_folder", "non_utf8_name", "symlink_out", "symlink_settings_out", "symlink_session_out",
    "symlink_loop", "dangling_symlink", "movement_is_folder", "movement_is_fifo", "odd_movement_name",
    "delete_file", "unshaped_folder", "duplicate_session",
)  # fmt: skip


@dataclass(frozen=True)
class Mutation:
    """``kind`` applied to the ``target``-th file of the session (modulo its file count); ``at`` in [0, 1]
    picks a position, ``pick`` a value or column, ``seed`` any other choice."""

    kind: str
    target: int
    at: float
    pick: int
    seed: int


def mutations() -> st.SearchStrategy[Mutation]:
    """Any mutation, byte or tree, with its parameters."""
    return st.builds(
        Mutation,
        kind=st.sampled_from(BYTE_KINDS + TREE_KINDS),
        target=st.integers(0, 63),
        at=st.floats(0.0, 1.0),
        pick=st.integers(0, 1000),
        seed=st.integers(0, 2**16),
    )


def _lines(data: bytes) -> list[bytes]:
    return data.split(b"\n")


def _csv_mutation(m: Mutation, data: bytes) -> bytes:
    lines = _lines(data)
    rng = random.Random(m.seed)
    if m.kind == "swap_columns":
        cells = [line.split(b",") for line in lines]
        width = max(1, len(cells[0]))
        i, j = m.pick % width, rng.randrange(width)
        rows = cells if m.seed % 2 else cells[:1]  # every row, or only the header
        for row in rows:
            if max(i, j) < len(row):
                row[i], row[j] = row[j], row[i]
        return b"\n".join(b",".join(row) for row in cells)
    if m.kind in ("drop_column", "extra_column"):
        out = []
        for n, line in enumerate(lines):
            row = line.split(b",")
            if (m.seed % 2 or n == 0) and row:
                if m.kind == "drop_column":
                    row.pop(m.pick % len(row))
                else:
                    row.insert(m.pick % (len(row) + 1), b"extra" if n == 0 else b"1")
            out.append(b",".join(row))
        return b"\n".join(out)
    if m.kind == "huge_value":
        n = 1 + int(m.at * (len(lines) - 2)) if len(lines) > 2 else 0
        row = lines[n].split(b",")
        row[m.seed % len(row)] = HOSTILE_NUMBERS[m.pick % len(HOSTILE_NUMBERS)].encode()
        lines[n] = b",".join(row)
        return b"\n".join(lines)
    if m.kind == "blank_lines":
        n = int(m.at * len(lines))
        return b"\n".join([*lines[:n], b"", b"  ", *lines[n:]])
    if m.kind == "reverse_rows":
        return b"\n".join([lines[0], *reversed(lines[1:])])
    # duplicate_rows
    n = 1 + int(m.at * max(0, len(lines) - 2))
    return b"\n".join([*lines[:n], *lines[n : n + 5] * 3, *lines[n:]])


def _json_mutation(m: Mutation, data: bytes) -> bytes:
    try:
        doc = json.loads(data)
    except (ValueError, RecursionError):
        return data + b"]"  # not JSON (already mutated or a CSV): make it worse
    if not isinstance(doc, dict) or not doc:
        return b"[" * 100_000
    keys = sorted(doc)
    key = keys[m.pick % len(keys)]
    if m.kind == "json_drop_key":
        del doc[key]
        return json.dumps(doc).encode()
    if m.kind == "json_deep":
        depth = (10, 1000, 100_000)[m.seed % 3]
        text = json.dumps({k: v for k, v in doc.items() if k != key})
        return (text[:-1] + f', "{key}": ' + "[" * depth + "1" + "]" * depth + "}").encode()
    if m.kind == "json_huge":
        doc[key] = list(range(200_000)) if m.seed % 2 else "x" * 5_000_000
        return json.dumps(doc).encode()
    text = json.dumps({k: v for k, v in doc.items() if k != key})
    value = HOSTILE_JSON[m.seed % len(HOSTILE_JSON)]
    return (text[:-1] + (", " if len(doc) > 1 else "") + f'"{key}": {value}' + "}").encode()


def mutate_bytes(m: Mutation, data: bytes) -> bytes:
    """The bytes of a file after the byte mutation ``m``."""
    pos = int(m.at * len(data))
    rng = random.Random(m.seed)
    if m.kind == "truncate":
        return data[:pos]
    if m.kind == "junk":
        return data[:pos] + bytes(rng.randrange(256) for _ in range(1 + m.pick % 64)) + data[pos:]
    if m.kind == "flip":
        if not data:
            return b"\xff"
        i = min(pos, len(data) - 1)
        return data[:i] + bytes([data[i] ^ (1 << (m.pick % 8))]) + data[i + 1 :]
    if m.kind == "non_utf8":
        return data[:pos] + (b"\xff\xfe", b"\xc3\x28", b"\xed\xa0\x80", b"\x80\x00")[m.pick % 4] + data[pos:]
    if m.kind == "bom_crlf":
        return b"\xef\xbb\xbf" + data.replace(b"\n", (b"\r\n", b"\r")[m.pick % 2])
    if m.kind == "empty":
        return b""
    if m.kind.startswith("json_"):
        return _json_mutation(m, data)
    return _csv_mutation(m, data)


def _files(session: Path) -> list[Path]:
    return sorted(p for p in session.iterdir() if p.is_file() and not p.is_symlink())


def _tree_mutation(m: Mutation, session: Path, outside: Path) -> None:
    files = _files(session)
    movement = [p for p in files if p.name.startswith("player_movement")] or files
    victim = movement[m.target % len(movement)] if movement else None
    settings = [p for p in files if p.suffix == ".json"]
    participant, experiment = session.parent, session.parent.parent
    if m.kind == "dotdot_folder":
        participant.rename(
            participant.with_name(("..", "...P", "P..", "a..b")[m.pick % 4] + participant.name)
        )
    elif m.kind == "non_utf8_name":
        target = (participant, experiment)[m.pick % 2]
        os.rename(target, os.fsencode(target.parent) + b"/\xff\xfe" + os.fsencode(target.name))  # noqa: PTH104
    elif m.kind == "symlink_out" and victim is not None:
        secret = outside / f"outside-{m.seed}.csv"
        secret.write_bytes(victim.read_bytes())
        victim.unlink()
        victim.symlink_to(secret)
    elif m.kind == "symlink_settings_out" and settings:
        path = settings[m.target % len(settings)]
        secret = outside / f"outside-{m.seed}.json"
        secret.write_bytes(path.read_bytes())
        path.unlink()
        path.symlink_to(secret)
    elif m.kind == "symlink_session_out":
        copy = outside / f"session-{m.seed}"
        session.rename(copy)
        session.symlink_to(copy, target_is_directory=True)
    elif m.kind == "symlink_loop":
        (session / f"player_movement_T{900 + m.pick % 99}.csv").symlink_to(
            f"player_movement_T{900 + m.pick % 99}.csv"
        )
    elif m.kind == "dangling_symlink":
        (session / f"player_movement_T{800 + m.pick % 99}.csv").symlink_to(outside / "does-not-exist.csv")
    elif m.kind == "movement_is_folder" and victim is not None:
        victim.unlink()
        victim.mkdir()
    elif m.kind == "movement_is_fifo" and victim is not None:
        victim.unlink()
        os.mkfifo(victim)
    elif m.kind == "odd_movement_name" and victim is not None:
        names = ("player_movement_T..csv", "player_movement_T1.2.csv", "PLAYER_MOVEMENT_t001.CSV",
                 "player_movement_T0000.csv", "player_movement_T000.csv", "player_movement_T٠٠٧.csv",
                 "player_movement_ \n.csv")  # fmt: skip
        victim.rename(session / names[m.pick % len(names)])
    elif m.kind == "delete_file" and files:
        files[m.target % len(files)].unlink()
    elif m.kind == "unshaped_folder":
        session.rename(session.with_name(("S", "Sxyz", "S0001", "session1", "S000")[m.pick % 5]))
    elif m.kind == "duplicate_session":
        import shutil  # noqa: PLC0415

        shutil.copytree(session, experiment.with_name(experiment.name + "_copy") / participant.name / "S001")


def apply(m: Mutation, session: Path, outside: Path) -> None:
    """Apply ``m`` to the session folder ``session``; ``outside`` is a folder outside the raw tree (for
    symlink targets). Missing targets make a mutation a no-op (the example then tests the clean path)."""
    if m.kind in TREE_KINDS:
        _tree_mutation(m, session, outside)
        return
    files = _files(session)
    if not files:
        return
    path = files[m.target % len(files)]
    path.write_bytes(mutate_bytes(m, path.read_bytes()))
