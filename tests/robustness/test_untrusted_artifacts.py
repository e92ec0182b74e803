"""Artifacts and bundles from elsewhere are untrusted: no pickle loading anywhere, sizes and shapes checked
before use, schema validation at every boundary, and a damaged or hostile file is a one-line error (or a
``verify`` finding), never a traceback.

The attacker of these tests controls every byte of the artifact, hashes included: they re-hash what they
tamper with (``policy.json``'s ``files``, ``manifest.json``'s ``sha256``, ``manifest-sha256.txt``), so only
the readers' own checks stand between the file and its use.
"""

from __future__ import annotations

import ast
import io
import json
import shutil
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from mcap.writer import CompressionType, Writer

import schemas
from schemas.errors import MiracleError
from stages.common.io.bagit import write_checksums
from stages.common.io.episode_io import read_manifest
from stages.common.io.hashing import sha256_file
from stages.common.nav.policy import POLICY_FILE, WEIGHTS_FILE, Policy
from stages.handoff import HandoffConfig
from stages.handoff import run as handoff
from stages.verify import verify_dataset
from stages.verify.bundle import verify_bundle
from tests.robustness.study import REPO, copy_tree, ingest

DEEP = b"[" * 100_000 + b"]" * 100_000


# --- no pickle ------------------------------------------------------------------------------------------


def pickle_loads(source: str) -> list[str]:
    """Calls in ``source`` that can unpickle: ``pickle``/``cloudpickle``/``dill``/``joblib``/``marshal``/
    ``shelve`` loading, ``pandas.read_pickle``, ``torch.load`` without ``weights_only=True``, ``np.load``
    with ``allow_pickle=True``, and ``yaml.load``/``unsafe_load``/``full_load``."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if not isinstance(node, ast.Call):
            continue
        name = ast.unparse(node.func)
        head, _, attr = name.rpartition(".")
        keywords = {k.arg: k.value for k in node.keywords}

        def true(key: str, kw: dict[str | None, ast.expr] = keywords) -> bool:
            value = kw.get(key)
            return isinstance(value, ast.Constant) and value.value is True

        bad = (
            (
                head.split(".")[-1] in {"pickle", "cloudpickle", "dill", "joblib", "marshal"}
                and attr.startswith("load")
            )
            or attr in {"Unpickler", "read_pickle"}
            or (head.split(".")[-1] == "shelve" and attr == "open")
            or (name.endswith("torch.load") and not true("weights_only"))
            or (attr == "load" and head.split(".")[-1] in {"np", "numpy"} and true("allow_pickle"))
            or (head.split(".")[-1] == "yaml" and attr in {"load", "unsafe_load", "full_load", "load_all"})
        )
        if bad:
            found.append(f"line {node.lineno}: {ast.unparse(node)[:80]}")
    return found


def test_the_pickle_check_catches_each_form() -> None:
    bad = [
        "pickle.load(f)", "pickle.loads(b)", "torch.load(p)", "torch.load(p, weights_only=False)",
        "np.load(p, allow_pickle=True)", "numpy.load(p, allow_pickle=True)", "pd.read_pickle(p)",
        "joblib.load(p)", "yaml.load(t)", "shelve.open(p)", "pickle.Unpickler(f)", "dill.loads(b)",
    ]  # fmt: skip
    ok = ["torch.load(p, weights_only=True)", "np.load(p, allow_pickle=False)", "np.load(p)", "json.load(f)"]
    assert [s for s in bad if not pickle_loads(s)] == []
    assert [s for s in ok if pickle_loads(s)] == []


def test_no_code_loads_pickles(note: Callable[..., None]) -> None:
    files = [
        p for top in ("pipeline", "stages", "schemas", "bench", "tests") for p in (REPO / top).rglob("*.py")
    ]
    findings = [f"{p.relative_to(REPO)} {hit}" for p in files for hit in pickle_loads(p.read_text("utf-8"))]
    note(python_files_checked_for_pickle=len(files))
    assert findings == []


# --- policy artifacts -----------------------------------------------------------------------------------


def _npy(shape: tuple[int, ...], dtype: str, payload: bytes = b"") -> bytes:
    member = io.BytesIO()
    np.lib.format.write_array_header_1_0(member, {"descr": dtype, "fortran_order": False, "shape": shape})
    return member.getvalue() + payload


def _rewrite_weights(folder: Path, members: dict[str, bytes]) -> None:
    """Replace members of reward.npz and re-hash it in policy.json, as an attacker would."""
    path = folder / WEIGHTS_FILE
    with zipfile.ZipFile(path) as zf:
        kept = {n: zf.read(n) for n in zf.namelist()}
    kept.update(members)
    with zipfile.ZipFile(path, "w") as zf:
        for name, data in kept.items():
            zf.writestr(name, data)
    _rehash(folder)


def _rehash(folder: Path) -> None:
    spec = json.loads((folder / POLICY_FILE).read_text("utf-8"))
    spec["files"] = {name: sha256_file(folder / name) for name in spec["files"]}
    (folder / POLICY_FILE).write_text(json.dumps(spec), "utf-8")


def _w0(policy: Path) -> tuple[int, int]:
    with np.load(policy / WEIGHTS_FILE) as npz:
        return npz["reward/W0.npy" if "reward/W0.npy" in npz.files else "reward/W0"].shape


POLICY_ATTACKS: dict[str, Callable[[Path], object]] = {
    "huge array header (1e12 floats)": lambda d: _rewrite_weights(
        d, {"reward/W0.npy": _npy((10**12,), "<f8")}
    ),
    "huge 2-d layer (10^5 x 10^5)": lambda d: _rewrite_weights(
        d, {"reward/W0.npy": _npy((10**5, 10**5), "<f8")}
    ),
    "pickled object array": lambda d: _rewrite_weights(
        d, {"reward/W0.npy": _npy((2, 2), "|O", b"\x80\x04N.")}
    ),
    "string array": lambda d: _rewrite_weights(d, {"reward/W0.npy": _npy((2,), "<U4", b"\0" * 32)}),
    "3-d weight": lambda d: _rewrite_weights(d, {"reward/W0.npy": _npy((2, 2, 2), "<f8", b"\0" * 64)}),
    "wrong input width": lambda d: _rewrite_weights(
        d, {"reward/W0.npy": _npy((999, 4), "<f8", b"\0" * 999 * 32)}
    ),
    "truncated array data": lambda d: _rewrite_weights(
        d, {"reward/W0.npy": _npy((64, 64), "<f8", b"\0" * 10)}
    ),
    "move_cost missing": lambda d: _rewrite_weights(d, {"move_cost.npy": _npy((3,), "<f8", b"\0" * 24)}),
    "not a zip": lambda d: ((d / WEIGHTS_FILE).write_bytes(b"PK\x03\x04 garbage" * 100), _rehash(d)),
    "policy.json deep JSON": lambda d: (d / POLICY_FILE).write_bytes(DEEP),
    "policy.json not an object": lambda d: (d / POLICY_FILE).write_text("[1, 2]"),
    "policy.json lists a file outside": lambda d: (d / POLICY_FILE).write_text(
        json.dumps({**json.loads((d / POLICY_FILE).read_text()), "files": {"../../etc/passwd": "0" * 64}})
    ),
}


@pytest.mark.parametrize("attack", sorted(POLICY_ATTACKS))
def test_policy_load_refuses_a_tampered_artifact(
    attack: str, policy_dir: Path, tmp_path: Path, note: Callable[..., None]
) -> None:
    folder = copy_tree(policy_dir, tmp_path / "policy")
    Policy.load(folder)  # the untouched copy loads
    POLICY_ATTACKS[attack](folder)
    with pytest.raises(MiracleError) as err:
        Policy.load(folder)
    assert "\n" not in str(err.value) and str(folder) in str(err.value)
    note(artifact_attacks_refused=1)


# --- episodes, datasets and bundles ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def small_dataset(sim_study: tuple[Path, Path], tmp_path_factory: pytest.TempPathFactory) -> Path:
    base = tmp_path_factory.mktemp("untrusted")
    ingest(sim_study[0], base / "dataset", base / "key")
    return base / "dataset"


def _hostile_episode(kind: str) -> bytes:
    """A structurally valid MCAP whose content is hostile (``deep`` message, ``deep`` metadata, ...)."""
    buf = io.BytesIO()
    writer = Writer(buf, compression=CompressionType.ZSTD)
    writer.start(profile="", library="attacker")
    sid = writer.register_schema(
        "foxglove.PoseInFrame", "jsonschema", schemas.schema_bytes("foxglove.PoseInFrame")
    )
    cid = writer.register_channel("/participant/pose", "json", sid)
    writer.add_message(cid, 0, DEEP if kind == "deep message" else b'{"x": 1}', 0)
    writer.add_metadata("episode", {"format_version": DEEP.decode() if kind == "deep metadata" else "1"})
    writer.finish()
    return buf.getvalue()


def _tamper_episode(dataset: Path, data: bytes) -> str:
    """Overwrite the first episode with ``data`` and re-hash it in manifest.json; return its path."""
    manifest = json.loads((dataset / "manifest.json").read_text("utf-8"))
    entry = manifest["episodes"][0]
    (dataset / entry["path"]).write_bytes(data)
    entry["sha256"] = sha256_file(dataset / entry["path"])
    (dataset / "manifest.json").write_text(json.dumps(manifest), "utf-8")
    return entry["path"]


EPISODE_ATTACKS: dict[str, Callable[[bytes], bytes]] = {
    "random bytes": lambda good: np.random.default_rng(1).bytes(len(good)),
    "truncated": lambda good: good[: len(good) // 2],
    "flipped byte in a chunk": lambda good: good[:4000] + bytes([good[4000] ^ 0xFF]) + good[4001:],
    "zeros after the magic": lambda good: good[:8] + b"\0" * (len(good) - 8),
    "empty": lambda good: b"",
    "deep JSON message": lambda good: _hostile_episode("deep message"),
    "deep JSON metadata": lambda good: _hostile_episode("deep metadata"),
}


@pytest.mark.parametrize("attack", sorted(EPISODE_ATTACKS))
def test_verify_reports_a_damaged_episode_in_a_dataset(
    attack: str, small_dataset: Path, tmp_path: Path, note: Callable[..., None]
) -> None:
    dataset = copy_tree(small_dataset, tmp_path / "dataset")
    good = (dataset / read_manifest(dataset)["episodes"][0]["path"]).read_bytes()
    rel = _tamper_episode(dataset, EPISODE_ATTACKS[attack](good))
    result = verify_dataset(dataset)
    assert any(f.startswith(rel) for f in result.findings), result.findings
    note(artifact_attacks_refused=1)


def test_verify_refuses_an_oversized_episode(
    small_dataset: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Sizes are checked before reading (the limit is lowered here: a real 2 GiB file would be slow)."""
    dataset = copy_tree(small_dataset, tmp_path / "dataset")
    monkeypatch.setattr("stages.common.io.episode_contents._FILE_LIMIT", 1024)
    result = verify_dataset(dataset)
    assert result.findings and all("larger than" in f for f in result.findings if "episodes/" in f)


@pytest.mark.parametrize("attack", ["random bytes", "deep JSON message", "flipped byte in a chunk"])
def test_verify_reports_a_damaged_episode_in_a_rehashed_bundle(
    attack: str, small_dataset: Path, tmp_path: Path, note: Callable[..., None]
) -> None:
    bundle = tmp_path / "bundle"
    handoff(HandoffConfig(small_dataset, bundle, progress=False))
    good = (bundle / read_manifest(bundle)["episodes"][0]["path"]).read_bytes()
    rel = _tamper_episode(bundle, EPISODE_ATTACKS[attack](good))
    write_checksums(bundle)  # the attacker refreshes the fixity list too
    result = verify_bundle(bundle)
    assert any(rel in f for f in result.findings), result.findings
    note(artifact_attacks_refused=1)


# --- JSON at the other boundaries -----------------------------------------------------------------------


def _verify_finds(folder: Path) -> None:
    result = verify_dataset(folder)
    assert result.findings and all("\n" not in f for f in result.findings)


def _bundle_json_deep(dataset: Path, tmp: Path) -> None:
    bundle = tmp / "bundle"
    handoff(HandoffConfig(dataset, bundle, progress=False))
    (bundle / "bundle.json").write_bytes(DEEP)
    write_checksums(bundle)
    result = verify_bundle(bundle)  # bundle.json has no schema: it must only not crash the verifier
    assert all("\n" not in f for f in result.findings)


def _scenarios_deep(tmp: Path) -> None:
    from stages.validate_go1.scenarios import load_scenarios  # noqa: PLC0415 - imports mujoco

    (tmp / "scenarios.json").write_bytes(DEEP)
    with pytest.raises(MiracleError):
        load_scenarios(tmp / "scenarios.json")


def _run_json_deep(tmp: Path) -> None:
    from stages.export.artifact import export_policy  # noqa: PLC0415

    (tmp / "run").mkdir()
    (tmp / "run" / "run.json").write_bytes(DEEP)
    with pytest.raises(MiracleError):
        export_policy(tmp / "run", tmp / "policy")


BOUNDARIES: dict[str, Callable[[Path, Path], object]] = {
    "manifest deep JSON": lambda d, _: ((d / "manifest.json").write_bytes(DEEP), _verify_finds(d)),
    "manifest episode path outside": lambda d, _: (
        (d / "manifest.json").write_text(
            (d / "manifest.json").read_text().replace('"episodes/p-', '"../../p-', 1), "utf-8"
        ),
        _verify_finds(d),
    ),
    "ingest report deep JSON": lambda d, _: (
        (d / "reports" / "ingest_report.json").write_bytes(DEEP),
        _verify_finds(d),
    ),
    "bundle.json deep JSON": _bundle_json_deep,
    "scenarios file deep JSON": lambda _, tmp: _scenarios_deep(tmp),
    "run.json deep JSON": lambda _, tmp: _run_json_deep(tmp),
}


@pytest.mark.parametrize("boundary", sorted(BOUNDARIES))
def test_hostile_json_at_a_boundary_is_refused(
    boundary: str, small_dataset: Path, tmp_path: Path, note: Callable[..., None]
) -> None:
    dataset = copy_tree(small_dataset, tmp_path / "dataset")
    BOUNDARIES[boundary](dataset, tmp_path)
    note(artifact_attacks_refused=1)
    shutil.rmtree(tmp_path / "bundle", ignore_errors=True)


def test_handoff_refuses_a_giant_episode_without_reading_it(
    small_dataset: Path, tmp_path: Path, note: Callable[..., None]
) -> None:
    """A sparse 64 GiB file in place of an episode: a one-line error, not a MemoryError."""
    dataset = copy_tree(small_dataset, tmp_path / "dataset")
    with (dataset / read_manifest(dataset)["episodes"][0]["path"]).open("r+b") as handle:
        handle.truncate(64 * 2**30)
    with pytest.raises(MiracleError) as err:
        handoff(HandoffConfig(dataset, tmp_path / "bundle", progress=False))
    assert "\n" not in str(err.value)
    note(artifact_attacks_refused=1)
