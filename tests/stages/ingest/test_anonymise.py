"""Keyed pseudonyms, the key file, and k-anonymity of the quasi-identifiers."""

from __future__ import annotations

import stat
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from stages.ingest.anonymise import load_key, pseudonym
from stages.ingest.errors import KeyFileError
from stages.ingest.kanon import QuasiIdentifiers, k_anonymise, normalise_details

KEY = b"k" * 32


def test_pseudonym_is_keyed_deterministic_and_carries_no_id() -> None:
    p = pseudonym(KEY, "P_190607133219")
    assert p == pseudonym(KEY, "P_190607133219")
    assert p != pseudonym(b"j" * 32, "P_190607133219") and p != pseudonym(KEY, "P_190607133220")
    assert len(p) == 14 and p.startswith("p-") and "190607" not in p


@given(st.text(max_size=40))
def test_pseudonyms_always_match_the_format(ppid: str) -> None:
    p = pseudonym(KEY, ppid)
    assert p[:2] == "p-" and all(c in "0123456789abcdef" for c in p[2:]) and len(p) == 14


def test_missing_key_is_an_error_unless_asked_for(tmp_path: Path) -> None:
    key = tmp_path / "secrets" / "pseudonym.key"
    with pytest.raises(KeyFileError, match=r"no such key file.*--new-key"):
        load_key(key, new_key=False, out=tmp_path / "ds")
    assert not key.exists()
    first = load_key(key, new_key=True, out=tmp_path / "ds")
    assert stat.S_IMODE(key.stat().st_mode) == 0o600
    assert len(first) == 64 and load_key(key, new_key=True, out=tmp_path / "ds") == first  # not replaced


def test_key_inside_the_output_folder_is_refused(tmp_path: Path) -> None:
    key = tmp_path / "ds" / "key"
    key.parent.mkdir()
    key.write_text("x" * 64)
    with pytest.raises(KeyFileError, match="inside the output folder"):
        load_key(key, new_key=False, out=tmp_path / "ds")


def test_short_key_is_refused(tmp_path: Path) -> None:
    key = tmp_path / "key"
    key.write_text("short\n")
    with pytest.raises(KeyFileError, match="shorter than 32 bytes"):
        load_key(key, new_key=False, out=tmp_path / "ds")


def test_details_map_to_closed_vocabularies() -> None:
    q = normalise_details(
        {"ppid": "x", "age": 32, "gender": "Female", "degree": "Bachelor's", "background": "x"}
    )
    assert q == QuasiIdentifiers(32, "female", "bachelor")
    free = normalise_details(
        {"age": "thirty", "gender": "Onur <onur@example.org>", "degree": "C:\\Users\\Onur"}
    )
    assert free == QuasiIdentifiers(None, "undisclosed", "other")
    assert normalise_details(None) == QuasiIdentifiers(None, None, None)
    assert normalise_details({"age": True}).age is None


def test_k_anonymity_widens_bands_then_suppresses() -> None:
    people = {
        f"p{i}": QuasiIdentifiers(age, "female", "master") for i, age in enumerate((21, 25, 29, 33, 38))
    }
    a = k_anonymise(people, k=2, width=10)
    assert a.width_used == 10 and a.suppressed == 0
    assert {v["age_band"] for v in a.by_participant.values()} == {"20-29", "30-39"}
    b = k_anonymise(people, k=3, width=10)
    assert b.width_used == 20 and b.suppressed == 0  # 20-29 has 3 but 30-39 only 2: widen, 20-39 holds 5
    assert b.steps == ("age bands widened to 20 years",)
    assert {v["age_band"] for v in b.by_participant.values()} == {"20-39"}
    lone = {**people, "odd": QuasiIdentifiers(70, "male", "doctorate")}
    c = k_anonymise(lone, k=3, width=10)
    assert c.by_participant["odd"] == {"age_band": None, "gender": None, "degree": None}
    sizes: dict[tuple[object, ...], int] = {}
    for v in c.by_participant.values():
        combo = (v["age_band"], v["gender"], v["degree"])
        sizes[combo] = sizes.get(combo, 0) + 1
    assert all(n >= 3 for combo, n in sizes.items() if combo != (None, None, None))
