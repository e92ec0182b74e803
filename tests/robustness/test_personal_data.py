"""Planted personal data never survives: simulate -> plant markers -> ingest -> tiers -> handoff, then
decode every name, file, MCAP record, message, metadata record and attachment of the dataset and the
bundle (``--format rosbag2``: the MCAP episodes and a rosbag2 bag of each), and search them for every
marker and for the real sample's identifiers.

The pipeline runs once per module through ``pipeline.cli.main`` with its stdout, stderr and log records
captured, so a marker reaching a terminal or a log is a leak too.
"""

from __future__ import annotations

import contextlib
import io
import logging
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest

from pipeline.cli import main
from stages.common.io.episode_io import read_episode, read_manifest
from stages.verify.bundle import verify_bundle
from tests.robustness.leaks import artifact_texts, find_markers
from tests.robustness.markers import Planted, plant
from tests.robustness.study import copy_sample, simulate_study

#: The real sample's identifiers: its participant id and the operator's name from its log.csv ...
SAMPLE_IDENTIFIERS = ["P_190607133219", "Onur"]
#: ... and the date and time the id encodes (searched as numbers of their own, not inside other numbers).
SAMPLE_DATE_PARTS = ["190607133219", "190607", "133219"]


@dataclass(frozen=True)
class Run:
    """A whole pipeline run on planted data."""

    raw: Path
    key: Path
    dataset: Path
    bundles: tuple[Path, ...]
    planted: Planted
    output: str  # everything the commands printed or logged


def _cli(argv: list[str], sink: io.StringIO) -> None:
    with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
        code = main(argv)
    assert code == 0, sink.getvalue()[-3000:]


@pytest.fixture(scope="module")
def planted_run(tmp_path_factory: pytest.TempPathFactory, sample: Path) -> Run:
    base = tmp_path_factory.mktemp("personal")
    raw, truth = simulate_study(base / "sim", participants=2, training=1, test=1, seed=11)
    copy_sample(sample, raw / "lab2")  # the real session beside the simulated ones, identifiers and all
    planted = plant(raw, seed=5, keep_ids=(SAMPLE_IDENTIFIERS[0],))
    key, dataset = base / "secrets" / "pseudonym.key", base / "dataset"
    sink = io.StringIO()
    handler = logging.StreamHandler(sink)
    logging.getLogger().addHandler(handler)
    old_level = logging.getLogger().level
    logging.getLogger().setLevel(logging.DEBUG)
    try:
        ingest = ["ingest", str(raw), "--out", str(dataset), "--key", str(key), "--new-key"]
        _cli([*ingest, "--truth", str(truth), "--no-progress", "--executor", "serial"], sink)
        _cli(["tiers", str(dataset), "--no-progress"], sink)
        bundles = (base / "bundle",)  # --format rosbag2: the mcap episodes and a rosbag2 bag of each
        _cli(
            ["handoff", str(dataset), "--out", str(bundles[0]), "--format", "rosbag2", "--no-progress"], sink
        )
    finally:
        logging.getLogger().removeHandler(handler)
        logging.getLogger().setLevel(old_level)
    return Run(raw, key, dataset, bundles, planted, sink.getvalue())


def test_markers_are_in_the_raw_data(planted_run: Run) -> None:
    """The planting worked: every marker and sample identifier is somewhere in RAW (names or bytes)."""
    found, _ = find_markers([planted_run.raw], [*planted_run.planted.all, *SAMPLE_IDENTIFIERS])
    missing = {m.lower() for m in [*planted_run.planted.all, *SAMPLE_IDENTIFIERS]} - {
        f.rsplit(": ", 1)[1] for f in found
    }
    assert not missing
    assert len(planted_run.planted.by_field) >= 15


def test_no_marker_survives_in_dataset_or_bundles(planted_run: Run, note: Callable[..., None]) -> None:
    markers = [*planted_run.planted.all, *SAMPLE_IDENTIFIERS, *SAMPLE_DATE_PARTS]
    folders = [planted_run.dataset, *planted_run.bundles]
    findings, searched = find_markers(folders, markers)
    output_findings = [m for m in markers if m.lower() in planted_run.output.lower()]
    note(
        markers_planted=len(planted_run.planted.all),
        marker_fields=len(planted_run.planted.by_field),
        texts_searched=searched,
        leaks_found=len(findings) + len(output_findings),
    )
    assert findings == []
    assert output_findings == [], "a marker reached the terminal or a log"


def test_the_pipeline_produced_what_is_searched(planted_run: Run) -> None:
    """Guard against a vacuous search: episodes, rosbag2 bags and cards are there, and verify is clean."""
    manifest = read_manifest(planted_run.dataset)
    assert manifest["counts"]["episodes"] >= 13
    assert manifest["counts"]["rejected"] >= 3  # the planted odd movement file of each session
    bundle = planted_run.bundles[0]
    assert len(sorted(bundle.glob("rosbag2/*/*.mcap"))) == manifest["counts"]["episodes"]
    assert len(sorted(bundle.glob("episodes/*.mcap"))) == manifest["counts"]["episodes"]
    assert (bundle / "README.md").is_file()
    names = [where for where, _ in artifact_texts(bundle) if where.startswith("name ")]
    assert len(names) > 3 * manifest["counts"]["episodes"]
    assert verify_bundle(bundle).ok  # the dataset's checks too, on the bundle's copy


def test_quasi_identifiers_are_bands_and_closed_words(planted_run: Run) -> None:
    """No exact age, no free-text gender or degree: only the closed vocabularies of FORMAT.md."""
    manifest = read_manifest(planted_run.dataset)
    for entry in manifest["episodes"]:
        qi = read_episode(planted_run.dataset / entry["path"]).meta["quasi_identifiers"]
        assert set(qi) == {"age_band", "gender", "degree"}
        if qi["age_band"] is not None:
            low, high = (int(v) for v in qi["age_band"].split("-"))
            assert high - low + 1 >= manifest["anonymisation"]["age_band_years"]
        assert qi["gender"] in {None, "female", "male", "diverse", "undisclosed"}
        assert qi["degree"] in {None, "none", "school", "bachelor", "master", "doctorate", "other"}


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_the_scan_reads_mcap_chunks_decompressed(tmp_path: Path, compression: str) -> None:
    """A marker in a compressed chunk is found in the file's bytes as a reader sees them (decompressed), and
    so are bytes outside any record; an uncompressed MCAP is searched byte for byte as written."""
    from mcap.writer import CompressionType, Writer  # noqa: PLC0415

    from tests.robustness.leaks import readable_bytes  # noqa: PLC0415

    path = tmp_path / "bag" / "x.mcap"
    path.parent.mkdir()
    with path.open("wb") as handle:
        writer = Writer(handle, compression=CompressionType[compression.upper()])
        writer.start()
        channel = writer.register_channel("/tf", "cdr", writer.register_schema("m", "ros2msg", b"string s"))
        for i in range(200):
            writer.add_message(channel, i, f"frame {i} zqframe0123abcd {i * 7}".encode(), i)
        writer.finish()
    data = path.read_bytes()
    assert readable_bytes(data).count(b"zqframe0123abcd") == 200
    assert (readable_bytes(data) == data) == (compression == "none")
    path.write_bytes(data + b" zqtail0123abcd")  # bytes past the MCAP's end are kept as written
    findings, _ = find_markers([tmp_path], ["zqframe0123abcd", "zqtail0123abcd"])
    assert sorted(findings) == [
        "bag/x.mcap (decoded records): zqframe0123abcd",
        "bag/x.mcap: zqframe0123abcd",
        "bag/x.mcap: zqtail0123abcd",
    ]
