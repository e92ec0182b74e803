"""manifest-sha256.txt: written for every file, and a missing, extra or changed file each gives one line."""

from __future__ import annotations

import hashlib
import subprocess
from pathlib import Path

import pytest

from schemas.errors import ArtifactError
from stages.common.io.bagit import CHECKSUMS, check_checksums, read_checksums, write_checksums


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    root = tmp_path / "bag"
    (root / "episodes").mkdir(parents=True)
    (root / "episodes" / "a.mcap").write_bytes(b"\x00\x01episode a")
    (root / "README.md").write_text("card\n")
    (root / "odd name 100%.txt").write_text("spaces and a percent sign\n")
    return root


def test_written_manifest_lists_every_file_with_its_hash(folder: Path) -> None:
    sums = write_checksums(folder)
    assert list(sums) == ["README.md", "episodes/a.mcap", "odd name 100%.txt"]
    assert sums["README.md"] == hashlib.sha256(b"card\n").hexdigest()
    assert read_checksums(folder) == sums
    assert "odd name 100%25.txt" in (folder / CHECKSUMS).read_text()
    assert check_checksums(folder) == []


def test_manifest_is_sha256sum_compatible(folder: Path) -> None:
    (folder / "odd name 100%.txt").unlink()  # percent-encoding is BagIt's, not sha256sum's
    write_checksums(folder)
    done = subprocess.run(
        ["sha256sum", "--check", "--quiet", CHECKSUMS], cwd=folder, capture_output=True, check=False
    )
    assert done.returncode == 0, done.stdout + done.stderr


def test_each_kind_of_damage_is_one_clear_line(folder: Path) -> None:
    write_checksums(folder)
    (folder / "README.md").write_text("card!\n")
    (folder / "episodes" / "a.mcap").unlink()
    (folder / "episodes" / "b.mcap").write_bytes(b"new")
    findings = check_checksums(folder)
    assert len(findings) == 3
    changed, missing, extra = findings
    assert changed.startswith(f"{folder / 'README.md'}: changed (sha256 ") and "copy it again" in changed
    assert missing.startswith(
        f"{folder / 'episodes/a.mcap'}: missing (listed in {CHECKSUMS}); copy the bundle"
    )
    assert extra.startswith(f"{folder / 'episodes/b.mcap'}: extra file not listed in {CHECKSUMS}")
    assert all("\n" not in line for line in findings)


def test_a_symlink_is_not_accepted(folder: Path, tmp_path: Path) -> None:
    write_checksums(folder)
    outside = tmp_path / "outside.md"
    outside.write_text("card\n")
    (folder / "README.md").unlink()
    (folder / "README.md").symlink_to(outside)
    assert check_checksums(folder) == [
        f"{folder / 'README.md'}: is a symlink; a bundle holds regular files only, copy it with the data"
    ]


@pytest.mark.parametrize(
    ("line", "match"),
    [
        ("nothex  README.md", "not a '<sha256>  <path>' line"),
        ("a" * 64 + "  ../etc/passwd", "points outside the bundle"),
    ],
)
def test_malformed_manifest_is_refused(folder: Path, line: str, match: str) -> None:
    (folder / CHECKSUMS).write_text(line + "\n")
    with pytest.raises(ArtifactError, match=match):
        check_checksums(folder)


def test_missing_manifest_says_it_is_not_a_bundle(folder: Path) -> None:
    with pytest.raises(ArtifactError, match=r"manifest-sha256.txt: missing; .* is not a bundle"):
        check_checksums(folder)


def test_half_written_temporary_is_refused(folder: Path) -> None:
    (folder / ".tmp-abc").write_bytes(b"partial")
    with pytest.raises(ArtifactError, match="half-written temporary file"):
        write_checksums(folder)
