"""The output lock refuses a second concurrent run and is released when its holder dies."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

from schemas.errors import LockError
from stages.common.io.lock import output_lock

HOLD = (
    "import sys,time; from stages.common.io.lock import output_lock\nwith output_lock(sys.argv[1]):\n"
    "    print('held', flush=True); time.sleep(60)\n"
)


def test_second_holder_is_refused(tmp_path: Path) -> None:
    with (
        output_lock(tmp_path),
        pytest.raises(LockError, match="another run is writing"),
        output_lock(tmp_path),
    ):
        pass
    with output_lock(tmp_path):  # released after the block
        pass


def test_lock_released_when_holder_is_killed(tmp_path: Path, repo_root: Path) -> None:
    proc = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(tmp_path)], cwd=repo_root, stdout=subprocess.PIPE, text=True
    )
    try:
        assert proc.stdout is not None and proc.stdout.readline().strip() == "held"
        with pytest.raises(LockError), output_lock(tmp_path):
            pass
    finally:
        proc.kill()
        proc.wait()
    time.sleep(0.05)
    with output_lock(tmp_path):
        pass
