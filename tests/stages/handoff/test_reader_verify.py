"""``python -m miracle_reader verify``: the reader checks a bundle or dataset on its own (fixity, every
episode's MCAP and manifest entry, ``croissant.json``), with the same findings ``miracle verify`` gives
for those checks (one code: the pipeline calls the reader's)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from miracle_reader.__main__ import main as reader_main
from miracle_reader.errors import ReaderError
from miracle_reader.verify import CROISSANT, verify

from stages.common.io.bagit import write_checksums
from stages.verify import VerifyConfig
from stages.verify import run as pipeline_verify


@pytest.fixture
def copied(rosbag_bundle: Path, tmp_path: Path) -> Path:
    return Path(shutil.copytree(rosbag_bundle, tmp_path / "received"))


def _flip(path: Path, at: int) -> None:
    data = bytearray(path.read_bytes())
    data[at] ^= 0x01
    path.write_bytes(bytes(data))


def test_a_clean_bundle_and_its_dataset_verify(copied: Path, tiny_dataset: Path) -> None:
    result = verify(copied)
    assert result.ok and result.kind == "bundle" and result.episodes_checked == 4
    assert result.frames_checked == sum(
        e["rows"] for e in json.loads((copied / "manifest.json").read_text())["episodes"]
    )
    assert result.files_checked == len((copied / "manifest-sha256.txt").read_text().splitlines()) + 1
    dataset = verify(tiny_dataset)
    assert dataset.ok and dataset.kind == "dataset" and dataset.episodes_checked == 4


def test_a_changed_byte_is_caught_by_the_reader_and_the_pipeline_alike(copied: Path) -> None:
    episode = sorted((copied / "episodes").glob("*.mcap"))[0]
    _flip(episode, 200)
    ours = verify(copied).findings
    assert len(ours) == 1 and str(episode) in ours[0] and "changed" in ours[0]
    assert pipeline_verify(VerifyConfig(copied, progress=False)).findings == ours


def test_a_damaged_episode_with_rehashed_manifests_is_caught_by_the_mcap_check(
    tiny_dataset: Path, tmp_path: Path
) -> None:
    """Fixity passes (the manifest's hash was updated too); the MCAP CRCs do not."""
    dataset = Path(shutil.copytree(tiny_dataset, tmp_path / "ds"))
    manifest = json.loads((dataset / "manifest.json").read_text())
    entry = manifest["episodes"][0]
    path = dataset / entry["path"]
    _flip(path, len(path.read_bytes()) // 2)
    from stages.common.io.hashing import sha256_file  # noqa: PLC0415

    entry["sha256"] = sha256_file(path)
    (dataset / "manifest.json").write_text(json.dumps(manifest))
    findings = verify(dataset).findings
    assert len(findings) == 1 and findings[0].startswith(entry["path"]) and "damaged MCAP" in findings[0]


def test_croissant_must_list_exactly_the_episode_files(copied: Path) -> None:
    record = json.loads((copied / CROISSANT).read_text())
    files = [d for d in record["distribution"] if d["@type"] == "cr:FileObject"]
    dropped = next(d for d in files if d["contentUrl"].startswith("episodes/"))
    record["distribution"] = [d for d in record["distribution"] if d is not dropped]
    record["distribution"].append(
        {**dropped, "@id": "episodes/extra.mcap", "contentUrl": "episodes/extra.mcap"}
    )
    (copied / CROISSANT).write_text(json.dumps(record))
    write_checksums(copied)  # fixity passes: only the Croissant check can tell
    ours = verify(copied).findings
    assert ours == (
        f"{copied / CROISSANT}: does not list episode {dropped['contentUrl']}; rebuild the bundle",
        f"{copied / CROISSANT}: lists episodes/extra.mcap, which manifest.json does not; rebuild the bundle",
    )
    assert set(ours) <= set(pipeline_verify(VerifyConfig(copied, progress=False)).findings)


def test_neither_dataset_nor_bundle_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "run" / "x.json").parent.mkdir()
    (tmp_path / "run" / "x.json").write_text("{}")
    with pytest.raises(ReaderError, match="neither a dataset nor a bundle"):
        verify(tmp_path)
    assert reader_main(["verify", str(tmp_path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and len(captured.err.strip().splitlines()) == 1


def test_python_dash_m_miracle_reader_verify(copied: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "miracle_reader", "verify", str(copied)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("verify: ok: 4 episodes") and "(bundle)" in done.stdout
    _flip(sorted((copied / "episodes").glob("*.mcap"))[1], 100)
    done = subprocess.run(
        [sys.executable, "-m", "miracle_reader", "verify", str(copied)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 1 and "changed" in done.stdout and "1 finding(s)" in done.stderr


def test_the_text_progress_bar_draws_and_clears() -> None:
    import io  # noqa: PLC0415

    from miracle_reader.__main__ import text_progress  # noqa: PLC0415

    stream = io.StringIO()
    with text_progress(stream)("verify: episodes", 4, "ep") as advance:
        for _ in range(4):
            advance(1)
    shown = stream.getvalue()
    assert "verify: episodes [" in shown and "4/4 ep" in shown and shown.endswith("\r")


def test_a_changed_report_of_a_dataset_is_caught(tmp_path: Path) -> None:
    from stages.tiers import TiersConfig  # noqa: PLC0415
    from stages.tiers import run as tiers  # noqa: PLC0415
    from tests.stages.handoff.tiny_dataset import make_dataset  # noqa: PLC0415

    dataset = make_dataset(tmp_path / "ds")
    tiers(TiersConfig(dataset, count=2, workers=1, progress=False))
    report = json.loads((dataset / "manifest.json").read_text())["reports"][0]["path"]
    assert verify(dataset).ok
    (dataset / report).write_bytes((dataset / report).read_bytes() + b" ")
    expected = f"{report}: SHA-256 differs from the manifest"
    assert verify(dataset).findings == (expected,)
    assert expected in pipeline_verify(VerifyConfig(dataset, progress=False)).findings
