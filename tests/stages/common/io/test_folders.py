"""The shared overlap check: equal, nested either way, or through a symlink; apart folders pass."""

from __future__ import annotations

from pathlib import Path

import pytest

from schemas.errors import ConfigError
from stages.common.io.folders import overlap, require_apart


def test_overlap_cases(tmp_path: Path) -> None:
    a, b = tmp_path / "a", tmp_path / "b"
    (a / "inner").mkdir(parents=True)
    b.mkdir()
    (tmp_path / "link").symlink_to(a)
    assert overlap(a, a)
    assert overlap(a / "inner", a)
    assert overlap(a, a / "inner")
    assert overlap(tmp_path / "link" / "x", a)
    assert not overlap(a, b)
    assert not overlap(tmp_path / "ab", a)  # a prefix of the name is not a parent


def test_require_apart_message(tmp_path: Path) -> None:
    require_apart(tmp_path / "out", tmp_path / "raw", what="RAW", advice="x", error=ConfigError)
    with pytest.raises(ConfigError, match=r"^--out .*/raw/o and RAW .*/raw overlap; pick another$"):
        require_apart(
            tmp_path / "raw" / "o", tmp_path / "raw", what="RAW", advice="pick another", error=ConfigError
        )
