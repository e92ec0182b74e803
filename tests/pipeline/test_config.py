"""Default paths follow the Makefile's layout; a key inside an artifact folder is refused."""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline.config import PipelinePaths
from schemas.errors import ConfigError


def test_defaults_under_out() -> None:
    paths = PipelinePaths()
    assert paths.dataset == Path("out/dataset")
    assert paths.key == Path("out/secrets/pseudonym.key")


def test_key_inside_dataset_refused(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="inside the dataset folder"):
        PipelinePaths(out=tmp_path, key=tmp_path / "dataset" / "k.key")
