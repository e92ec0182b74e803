"""``miracle verify``: hashes, schemas, manifest consistency and the personal-data scan."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from mcap.records import Attachment, Metadata

from pipeline.cli import main
from stages.common.io.episode_io import McapContents, encode_episode, read_mcap
from stages.ingest import IngestConfig
from stages.ingest import run as ingest
from stages.verify import VerifyConfig, run, scan_text_for_personal_data
from stages.verify.errors import VerifyConfigError
from stages.verify.texts import mcap_texts
from tests.stages.common.io.test_episode_io import _data
from tests.stages.ingest.define_files import SessionSpec, write_session


@pytest.fixture(scope="module")
def clean(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("verify")
    write_session(SessionSpec(root / "raw", trials=((1, 0), (2, 1), (2, 0))))
    (root / "key").write_text("f" * 64)
    ingest(IngestConfig(raw=root / "raw", out=root / "ds", key=root / "key", progress=False))
    return root / "ds"


@pytest.fixture
def dataset(clean: Path, tmp_path: Path) -> Path:
    shutil.copytree(clean, tmp_path / "ds")
    return tmp_path / "ds"


def _findings(folder: Path) -> tuple[str, ...]:
    return run(VerifyConfig(folder, progress=False)).findings


def test_a_clean_dataset_has_no_findings(dataset: Path) -> None:
    result = run(VerifyConfig(dataset, progress=False))
    assert result.ok and result.episodes_checked == 3 and result.messages_checked > 200


def test_a_flipped_byte_is_caught(dataset: Path) -> None:
    episode = sorted((dataset / "episodes").glob("*.mcap"))[1]
    data = bytearray(episode.read_bytes())
    data[len(data) // 2] ^= 0x40
    episode.write_bytes(bytes(data))
    findings = _findings(dataset)
    assert any(f.startswith(f"episodes/{episode.name}: SHA-256 differs") for f in findings)
    assert any("not a readable MCAP" in f or "does not match schema" in f for f in findings)


def test_manifest_tampering_missing_and_unlisted_files_are_caught(dataset: Path) -> None:
    manifest = json.loads((dataset / "manifest.json").read_text())
    manifest["episodes"][0]["rows"] += 1
    (dataset / "manifest.json").write_text(json.dumps(manifest))
    gone = dataset / manifest["episodes"][2]["path"]
    gone.rename(dataset / "episodes" / "p-0123456789ab_S001_T009.mcap")
    findings = _findings(dataset)
    assert any("manifest says rows=" in f for f in findings)
    assert any(f.endswith("listed in the manifest but missing") for f in findings)
    assert any("p-0123456789ab_S001_T009.mcap: in episodes/ but not listed" in f for f in findings)


def test_personal_data_in_names_and_extra_files_is_caught(dataset: Path) -> None:
    (dataset / "notes_P_190607133219.txt").write_text(
        "operator onur@example.org, C:\\Users\\Onur, 07/06/2019"
    )
    findings = _findings(dataset)
    kinds = " ".join(findings)
    for kind in ("DeFINE participant id", "e-mail address", "windows path", "date (d-m-y)"):
        assert kind in kinds, kind
    assert not any("onur" in f.lower() for f in findings)  # findings never echo what they found


@pytest.mark.parametrize(
    "text",
    [
        "2019-06-07",
        "07.06.2019",
        "190607133219",
        "20190607",
        "13:32:19",
        "/home/onur/data",
        "~/secret",
        "C:\\Users\\Onur",
        "\\\\labserver\\share",
        "onur@example.org",
        "ppid P_190607",
    ],
)
def test_scanner_finds_each_kind(text: str) -> None:
    assert scan_text_for_personal_data(f"x {text} y")


@pytest.mark.parametrize(
    "text",
    [
        '{"sec":12,"nsec":500000000}',
        "episodes/p-0123456789ab_S001_T001.mcap",
        "-4.4148,5.8724,349.8018",
        "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855",
        "https://json-schema.org/draft/2020-12",
        "reports/ingest_report.json",
        "folder is not <experiment>/<ppid>/S<nnn>",
        "p-190607abcdef",
    ],
)
def test_scanner_passes_the_datasets_own_content(text: str) -> None:
    assert scan_text_for_personal_data(text) == []


def test_cli_exit_codes(dataset: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["verify", str(dataset), "--no-progress"]) == 0
    assert "verify: ok" in capsys.readouterr().out
    (dataset / "episodes" / "extra.mcap").write_bytes(b"x")
    assert main(["verify", str(dataset), "--no-progress"]) == 1
    assert "in episodes/ but not listed" in capsys.readouterr().out
    assert main(["verify", str(tmp_path / "nope")]) == 2
    with pytest.raises(VerifyConfigError):
        VerifyConfig(tmp_path / "nope")


def test_long_decimal_fractions_are_not_dates() -> None:
    assert scan_text_for_personal_data('{"score":523.190607133219,"error":0.20190607}') == []


def test_personal_data_inside_messages_metadata_and_attachments_is_caught(tmp_path: Path) -> None:
    texts = tuple((row[0], "C:\\Users\\Onur", *row[2:]) for row in _data().raw_texts)
    (tmp_path / "e.mcap").write_bytes(encode_episode(_data(raw_texts=texts)))
    contents = read_mcap(tmp_path / "e.mcap")
    found = [w for w, text in mcap_texts(contents) if scan_text_for_personal_data(text)]
    assert found == ["messages on /participant/raw"]
    extra = McapContents(
        attachments=[Attachment(0, 0, "notes.txt", "text/plain", b"mail onur@example.org")],
        metadata=[Metadata("episode", {"note": '"seen 2019-06-07"'})],
    )
    assert [w for w, text in mcap_texts(extra) if scan_text_for_personal_data(text)] == [
        "metadata 'episode'",
        "attachment 1",
    ]


def test_a_folder_that_is_neither_dataset_nor_bundle_is_refused_at_once(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Issue 20, defect 7: `miracle verify out` scanned the whole folder (1,202 lines) before saying there
    was no manifest. It must refuse in one line, before reading any file below the folder."""
    other = tmp_path / "out"
    for n in range(50):
        (other / f"run{n}" / "2026-01-02").mkdir(parents=True)
        (other / f"run{n}" / "2026-01-02" / "notes.json").write_text('{"path": "/home/someone"}')
    assert main(["verify", str(other), "--no-progress"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    (line,) = captured.err.strip().splitlines()
    assert str(other) in line and "manifest.json" in line and "manifest-sha256.txt" in line
    with pytest.raises(VerifyConfigError, match="neither a dataset nor a bundle"):
        VerifyConfig(other)


def test_two_workers_find_exactly_what_one_finds(dataset: Path) -> None:
    manifest = json.loads((dataset / "manifest.json").read_text())
    manifest["episodes"][1]["rows"] += 1
    (dataset / "manifest.json").write_text(json.dumps(manifest))
    path = dataset / manifest["episodes"][2]["path"]
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0x01
    path.write_bytes(bytes(data))
    one = run(VerifyConfig(dataset, progress=False))
    two = run(VerifyConfig(dataset, progress=False, workers=2))
    assert two == one and len(one.findings) >= 2
    with pytest.raises(VerifyConfigError, match="--workers 0"):
        VerifyConfig(dataset, workers=0)


def test_verify_draws_a_progress_bar_over_the_episodes(
    dataset: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Issue 20: `miracle verify out/dataset` took 64 s with no output."""
    assert run(VerifyConfig(dataset, progress=True)).ok
    err = capsys.readouterr().err
    assert "verify: episodes" in err and "3/3" in err
