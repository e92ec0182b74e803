"""Hostile and malformed input: hypothesis mutates real DeFINE files (the shared sample and a simulated
release-build session) and ingest must never raise anything but its own one-line input errors.

For every example: each movement file found below RAW is an episode or rejected with a reason (the counts
add up), rejected sources carry only pseudonyms, every episode the mutation changed reads back through the
format's untrusting reader (``read_episode``: CRCs, schemas, times) with its manifest SHA-256, no temporary
is left, and nothing outside the output folder changed (RAW, the symlink targets beside it, the key).
Episodes identical to an unmutated run's are not re-read (that keeps an example well under a second).
"""

from __future__ import annotations

import json
import os
import re
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from schemas.errors import MiracleError
from stages.common.io.episode_io import read_episode, read_manifest
from stages.common.io.hashing import sha256_file
from stages.ingest.errors import NothingIngestedError, RawFolderError
from tests.robustness.mutate import TREE_KINDS, Mutation, apply, mutations
from tests.robustness.study import copy_sample, copy_tree, ingest, temporaries, tree_digest

_MOVEMENT = re.compile(r"player_movement.*\.csv", re.IGNORECASE | re.DOTALL)
_SOURCE = re.compile(r"p-[0-9a-f]{12}(?: S[0-9]{3})?(?: T[0-9]{3}| file [0-9]+| session)?")
_SETTINGS = settings(
    max_examples=20,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
    derandomize=True,
)
_TRIED: dict[str, int] = {"examples": 0, "mutations": 0}
#: SHA-256 of the episodes of the unmutated inputs (filled by the ``clean_digests`` fixture).
_CLEAN: set[str] = set()


def movement_files(raw: Path) -> int:
    """Movement files below ``raw`` as DeFINE names them, not following symlinked folders."""
    return sum(
        1 for _, _, files in os.walk(raw, followlinks=False) for name in files if _MOVEMENT.fullmatch(name)
    )


def _one_line(err: BaseException) -> str:
    text = str(err)
    assert text and "\n" not in text, f"error message is not one line: {text!r}"
    return text


def check_ingest(base: Path, raw: Path, key: Path) -> str:
    """Ingest ``raw`` into ``base/out`` and check every invariant; return the outcome's kind."""
    out = base / "out"
    before = tree_digest(base, skip=("out",))
    expected = movement_files(raw)
    try:
        ingest(raw, out, key, new_key=False)
    except (NothingIngestedError, RawFolderError) as err:
        _one_line(err)
        assert not (out / "manifest.json").exists()
        outcome = "refused"
    except MiracleError as err:  # pragma: no cover - the assertion names the failure
        pytest.fail(f"ingest raised {type(err).__name__} instead of rejecting the file: {err}")
    else:
        manifest = read_manifest(out)
        counts = manifest["counts"]
        assert counts["movement_files"] == expected, (counts, expected)
        assert counts["episodes"] + counts["rejected"] == expected, counts
        for rejected in manifest["rejected"]:
            assert rejected["reason"], rejected
            assert _SOURCE.fullmatch(rejected["source"]), rejected
        for entry in manifest["episodes"]:
            digest = sha256_file(out / entry["path"])
            assert digest == entry["sha256"], entry["path"]
            if digest not in _CLEAN:
                read_episode(out / entry["path"])
        outcome = "ingested"
    assert temporaries(base) == []
    assert tree_digest(base, skip=("out",)) == before, "ingest changed something outside its output folder"
    return outcome


def _mutate_and_check(session: Path, base: Path, raw: Path, key: Path, recipe: list[Mutation]) -> str:
    outside = base / "outside"
    outside.mkdir()
    byte_kinds = [m for m in recipe if m.kind not in TREE_KINDS]
    tree_kinds = [m for m in recipe if m.kind in TREE_KINDS][:1]  # a tree mutation may move the session
    for m in [*byte_kinds, *tree_kinds]:
        apply(m, session, outside)
    _TRIED["examples"] += 1
    _TRIED["mutations"] += len(byte_kinds) + len(tree_kinds)
    return check_ingest(base, raw, key)


@pytest.fixture(scope="module")
def key_file(tmp_path_factory: pytest.TempPathFactory, sample: Path, sim_study: tuple[Path, Path]) -> Path:
    """The key of every example, and the clean runs' episode digests in ``_CLEAN``."""
    base = tmp_path_factory.mktemp("clean")
    path = base / "pseudonym.key"
    path.write_text("k" * 64 + "\n")
    copy_sample(sample, base / "sample")
    for raw in (base / "sample", sim_study[0]):
        out = base / f"out-{raw.name}"
        ingest(raw, out, path, new_key=False)
        _CLEAN.update(e["sha256"] for e in read_manifest(out)["episodes"])
    return path


@pytest.fixture
def tried(note: Callable[..., None]) -> Iterator[dict[str, int]]:
    _TRIED.update(examples=0, mutations=0)
    yield _TRIED
    note(hypothesis_examples=_TRIED["examples"], mutations_tried=_TRIED["mutations"])


def sample_example(define_sample: Path, tmp_path: Path, key_file: Path, recipe: list[Mutation]) -> None:
    """One example on a fresh copy of the real DeFINE session."""
    with tempfile.TemporaryDirectory(dir=tmp_path) as name:
        base = Path(name)
        session = copy_sample(define_sample, base / "raw")
        _mutate_and_check(session, base, base / "raw", key_file, recipe)


def simulated_example(
    sim_study: tuple[Path, Path], tmp_path: Path, key_file: Path, recipe: list[Mutation]
) -> None:
    """One example on a fresh copy of the simulated study (its first session mutated)."""
    with tempfile.TemporaryDirectory(dir=tmp_path) as name:
        base = Path(name)
        raw = copy_tree(sim_study[0], base / "raw")
        session = sorted(raw.glob("*/*/S001"))[0]
        _mutate_and_check(session, base, raw, key_file, recipe)


@pytest.mark.slow
@_SETTINGS
@given(recipe=st.lists(mutations(), min_size=1, max_size=3))
def test_mutated_define_sample(
    define_sample: Path, tmp_path: Path, key_file: Path, tried: dict[str, int], recipe: list[Mutation]
) -> None:
    sample_example(define_sample, tmp_path, key_file, recipe)


@pytest.mark.slow
@_SETTINGS
@given(recipe=st.lists(mutations(), min_size=1, max_size=3))
def test_mutated_simulated_session(
    sim_study: tuple[Path, Path],
    tmp_path: Path,
    key_file: Path,
    tried: dict[str, int],
    recipe: list[Mutation],
) -> None:
    simulated_example(sim_study, tmp_path, key_file, recipe)


@pytest.mark.parametrize(
    "kind", ["symlink_out", "symlink_settings_out", "symlink_session_out", "symlink_loop", "non_utf8_name"]
)
def test_each_tree_mutation_alone(
    kind: str, define_sample: Path, tmp_path: Path, key_file: Path, note: Callable[..., None]
) -> None:
    """The path attacks one by one (hypothesis may not draw each): never read outside RAW, never crash."""
    session = copy_sample(define_sample, tmp_path / "raw")
    (tmp_path / "outside").mkdir()
    apply(Mutation(kind, target=0, at=0.5, pick=1, seed=3), session, tmp_path / "outside")
    note(mutations_tried=1)
    assert check_ingest(tmp_path, tmp_path / "raw", key_file) in {"ingested", "refused"}


def _edit_json(path: Path, **values: object) -> None:
    doc = json.loads(path.read_text(encoding="utf-8"))
    doc.update(values)
    path.write_text(json.dumps(doc), encoding="utf-8")


def _append_row(path: Path, row: str) -> None:
    path.write_text(path.read_text(encoding="utf-8") + row + "\n", encoding="utf-8")


def _sparse(path: Path) -> None:
    """Make ``path`` a 64 GiB file of zeros that takes no disk space: reading it whole would fail."""
    with path.open("r+b") as handle:
        handle.truncate(64 * 2**30)


def _replace_in(path: Path, old: str, new: str) -> None:
    text = path.read_text(encoding="utf-8")
    assert old in text
    path.write_text(text.replace(old, new, 1), encoding="utf-8")


#: Cases the random search found (or is unlikely to draw), kept as fast regression examples.
KNOWN: dict[str, Callable[[Path], object]] = {
    "time 1e20 s (nanoseconds overflow int64)": lambda s: _append_row(
        s / "player_movement_T001.csv", "1e20,0,0,0"
    ),
    "time 1e12 s": lambda s: _append_row(s / "player_movement_T002.csv", "1e12,0,0,0"),
    "fly heights 1e308 (their mean overflows)": lambda s: _edit_json(
        s / "environmentSettings.json", fly_min_height=1e308, fly_max_height=1e308
    ),
    "fly speed and radius 1e308": lambda s: _edit_json(
        s / "environmentSettings.json", fly_speed=1e308, fly_test_radius=1e308, fly_training_radius=1e308
    ),
    "room 1e308 m": lambda s: _edit_json(s / "environmentSettings.json", room_size=[1e308, 1e308, 1e308]),
    "age written as a superscript digit": lambda s: _edit_json(s / "participant_details.json", age="\u00b2"),
    "age in Arabic-Indic digits": lambda s: _edit_json(s / "participant_details.json", age="\u0663\u0662"),
    "trial_num a superscript digit": lambda s: _replace_in(
        s / "trial_results.csv", "P_190607133219,1,3,", "P_190607133219,1,\u00b3,"
    ),
    "block_num a superscript digit": lambda s: _replace_in(
        s / "trial_results.csv", "P_190607133219,1,4,1,", "P_190607133219,1,4,\u00b9,"
    ),
    "trial T000 in an aborted session": lambda s: (
        (s / "player_movement_T001.csv").rename(s / "player_movement_T000.csv"),
        (s / "trial_results.csv").unlink(),
    ),
    "trial T999 in an aborted session": lambda s: (
        (s / "player_movement_T001.csv").rename(s / "player_movement_T999.csv"),
        (s / "trial_results.csv").unlink(),
    ),
    "session folder S000": lambda s: s.rename(s.with_name("S000")),
    "movement file name with a newline": lambda s: (s / "player_movement_T003.csv").rename(
        s / "player_movement_T003\n.csv"
    ),
    "distance and score 1e400": lambda s: _replace_in(
        s / "trial_results.csv", ",0.277753949165344,", ",1e400,"
    ),
    "trial counts huge": lambda s: _edit_json(s / "scenarioSettings.json", n_practice_trials=10**30),
    "details file a sparse 64 GiB": lambda s: _sparse(s / "participant_details.json"),
    "movement file a sparse 64 GiB": lambda s: _sparse(s / "player_movement_T004.csv"),
    "trial_results a sparse 64 GiB": lambda s: _sparse(s / "trial_results.csv"),
    "goals NaN": lambda s: (s / "scenarioSettings.json").write_text(
        (s / "scenarioSettings.json").read_text().replace('"end_1": [\n            3,', '"end_1": [NaN,'),
        encoding="utf-8",
    ),
}


@pytest.mark.parametrize("case", sorted(KNOWN))
def test_known_hostile_case(
    case: str, define_sample: Path, tmp_path: Path, key_file: Path, note: Callable[..., None]
) -> None:
    session = copy_sample(define_sample, tmp_path / "raw")
    KNOWN[case](session)
    note(mutations_tried=1)
    assert check_ingest(tmp_path, tmp_path / "raw", key_file) in {"ingested", "refused"}


_SOAK = settings(_SETTINGS, max_examples=400, derandomize=False)


@pytest.mark.soak
@_SOAK
@given(recipe=st.lists(mutations(), min_size=1, max_size=4))
def test_soak_mutated_define_sample(
    define_sample: Path, tmp_path: Path, key_file: Path, tried: dict[str, int], recipe: list[Mutation]
) -> None:
    sample_example(define_sample, tmp_path, key_file, recipe)


@pytest.mark.soak
@_SOAK
@given(recipe=st.lists(mutations(), min_size=1, max_size=4))
def test_soak_mutated_simulated_session(
    sim_study: tuple[Path, Path],
    tmp_path: Path,
    key_file: Path,
    tried: dict[str, int],
    recipe: list[Mutation],
) -> None:
    simulated_example(sim_study, tmp_path, key_file, recipe)


@pytest.mark.parametrize("link", ["out", "out/episodes", "out/reports"])
def test_output_folder_symlinked_elsewhere_is_not_written_through(
    link: str, define_sample: Path, tmp_path: Path, key_file: Path
) -> None:
    """``--out`` itself a symlink into RAW is refused; ``episodes/`` or ``reports/`` inside it symlinked
    to a folder elsewhere is refused too, rather than written (and swept) through."""
    copy_sample(define_sample, tmp_path / "raw")
    elsewhere = tmp_path / ("raw/scenario1_keyboard" if link == "out" else "elsewhere")
    elsewhere.mkdir(exist_ok=True)
    (tmp_path / "out").mkdir(exist_ok=link != "out")
    if link == "out":
        (tmp_path / "out").rmdir()
    (tmp_path / link).symlink_to(elsewhere, target_is_directory=True)
    before = tree_digest(tmp_path, skip=("out",))
    with pytest.raises(MiracleError) as err:
        ingest(tmp_path / "raw", tmp_path / "out", key_file, new_key=False)
    _one_line(err.value)
    assert tree_digest(tmp_path, skip=("out",)) == before
