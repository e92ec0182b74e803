"""A bundle copied elsewhere installs its own reader into a fresh virtual environment, offline, and loads
every episode with it: no MIRACLE code, no jsonschema, only the reader's declared dependencies. Installing
from the source folder (`pip install BUNDLE/reader`) leaves the bundle as it was, so it still verifies."""

from __future__ import annotations

import base64
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tomllib
import venv
import zipfile
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement

from stages.verify import VerifyConfig
from stages.verify import run as verify

pytestmark = pytest.mark.slow

_DECLARED = ("mcap", "numpy", "pandas")
_LOAD = """
import json, sys
import miracle_reader
PROJECT = ("stages", "schemas", "pipeline", "jsonschema")
ds = miracle_reader.open_dataset(sys.argv[1])
assert ds.check() == [], ds.check()
frames = ds.frames()
loaded = [len(ds.load(info).t) for info in ds.episodes()]
print(json.dumps({
    "reader": miracle_reader.__file__,
    "episodes": len(loaded), "frames": len(frames), "rows": sum(loaded),
    "columns": list(frames.columns),
    "project": sorted(m for m in sys.modules if m.split(".")[0] in PROJECT),
}))
"""


def _closure(names: tuple[str, ...]) -> set[str]:
    """The installed distributions ``names`` need (their non-extra requirements, recursively)."""
    seen: set[str] = set()
    todo = list(names)
    while todo:
        name = todo.pop()
        if name.lower() in seen:
            continue
        seen.add(name.lower())
        for text in metadata.requires(name) or []:
            req = Requirement(text)
            if req.marker is None or req.marker.evaluate({"extra": ""}):
                todo.append(req.name)
    return seen


def _expose(dists: set[str], folder: Path) -> None:
    """Symlink the top-level modules of ``dists`` (from this environment) into ``folder``."""
    folder.mkdir()
    for name in dists:
        dist = metadata.distribution(name)
        tops = {Path(str(f)).parts[0] for f in dist.files or [] if not str(f).startswith("..")}
        for top in tops:
            source = Path(str(dist.locate_file(top)))
            if source.exists() and not top.endswith((".dist-info", ".pth")) and top != "__pycache__":
                (folder / top).symlink_to(source)
        info = Path(
            str(dist.locate_file(f"{dist.metadata['Name'].replace('-', '_')}-{dist.version}.dist-info"))
        )
        if info.exists():
            (folder / info.name).symlink_to(info)


def _fresh_venv(tmp_path: Path) -> Path:
    """A new virtual environment (its python) that sees the reader's declared dependencies only."""
    env = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True, clear=True).create(env)
    python = env / "bin" / "python"
    site = Path(
        subprocess.check_output(
            [python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], text=True
        ).strip()
    )
    deps = tmp_path / "deps"
    _expose(_closure(_DECLARED), deps)
    (site / "declared-deps.pth").write_text(f"{deps}\n")  # a path line: no .pth inside deps/ is run
    return python


def _env(tmp_path: Path) -> dict[str, str]:
    """A bare environment: no PYTHONPATH or pip configuration of this one leaks into the fresh venv."""
    return {"PATH": os.environ.get("PATH", ""), "HOME": str(tmp_path), "PIP_CONFIG_FILE": os.devnull}


def _pip(python: Path, tmp_path: Path, *args: str) -> None:
    """``pip install --no-index ARGS`` with no configuration: nothing comes from a network."""
    install = [python, "-m", "pip", "install", "--no-index", "-q", *args]
    done = subprocess.run(
        install, check=False, capture_output=True, text=True, cwd=tmp_path, env=_env(tmp_path)
    )
    assert done.returncode == 0, done.stdout + done.stderr


_NOT_PACKED = ("INSTALLER", "REQUESTED", "RECORD", "direct_url.json")


def _wheel_of_installed(name: str, folder: Path) -> None:
    """Pack the distribution ``name`` installed here into a pure-Python wheel in ``folder`` (so a build
    backend can be installed offline: pip's build isolation needs it as a wheel)."""
    dist = metadata.distribution(name)
    entries: dict[str, bytes] = {}
    for file in dist.files or []:
        rel = str(file)
        parts = Path(rel).parts
        if (
            rel.startswith("..")
            or "__pycache__" in parts
            or (".dist-info" in parts[0] and parts[-1] in _NOT_PACKED)
        ):
            continue
        entries[Path(rel).as_posix()] = Path(str(dist.locate_file(file))).read_bytes()
    info = next(rel.split("/")[0] for rel in entries if rel.split("/")[0].endswith(".dist-info"))

    def digest(data: bytes) -> str:
        return base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()

    record = "".join(f"{rel},sha256={digest(data)},{len(data)}\n" for rel, data in sorted(entries.items()))
    entries[f"{info}/RECORD"] = f"{record}{info}/RECORD,,\n".encode()
    stem = info.removesuffix(".dist-info")
    folder.mkdir(exist_ok=True)
    with zipfile.ZipFile(folder / f"{stem}-py3-none-any.whl", "w") as wheel:
        for rel, data in sorted(entries.items()):
            wheel.writestr(rel, data)


def test_bundle_reader_installs_offline_and_loads_every_episode(rosbag_bundle: Path, tmp_path: Path) -> None:
    bundle = Path(shutil.copytree(rosbag_bundle, tmp_path / "elsewhere" / "bundle"))
    python = _fresh_venv(tmp_path)
    env = python.parent.parent
    (wheel,) = sorted((bundle / "reader" / "dist").glob("miracle_reader-*-py3-none-any.whl"))
    _pip(python, tmp_path, "--no-deps", str(wheel))
    out = subprocess.run(
        [python, "-c", _LOAD, str(bundle)],
        check=False,
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=_env(tmp_path),
    )
    assert out.returncode == 0, out.stderr[-3000:]
    result = json.loads(out.stdout)
    manifest = json.loads((bundle / "manifest.json").read_text())
    assert result["reader"].startswith(str(env))  # the bundle's copy, installed, not the project's
    assert result["episodes"] == len(manifest["episodes"]) and result["project"] == []
    assert result["rows"] == result["frames"] == sum(e["rows"] for e in manifest["episodes"])
    assert "stimulus_reconstructed" in result["columns"] and "raw_pos_x" in result["columns"]
    assert sys.executable != str(python)
    assert not (bundle / "reader" / "build").exists()  # installing the wheel wrote nothing into the bundle


def test_pip_install_of_the_bundles_reader_folder_leaves_the_bundle_verifying(
    rosbag_bundle: Path, tmp_path: Path
) -> None:
    """Issue 20, defect 6: `pip install BUNDLE/reader` left reader/build/ and reader/*.egg-info/ (setuptools
    builds in the source folder); then `ds.check()` listed 13 problems and `miracle verify` exited 1. The
    reader's build backend (whatever reader/pyproject.toml names, given to pip as a wheel of the copy
    installed here, so pip needs no network) must build out of the source folder."""
    bundle = Path(shutil.copytree(rosbag_bundle, tmp_path / "elsewhere" / "bundle"))
    python = _fresh_venv(tmp_path)
    build = tomllib.loads((bundle / "reader" / "pyproject.toml").read_text())["build-system"]
    backends = tmp_path / "backends"
    for text in build["requires"]:
        _wheel_of_installed(Requirement(text).name, backends)
    _pip(python, tmp_path, "--find-links", str(backends), str(bundle / "reader"))
    check = "import sys, miracle_reader; print(miracle_reader.open_dataset(sys.argv[1]).check())"
    out = subprocess.run(
        [python, "-c", check, str(bundle)], check=False, capture_output=True, text=True, env=_env(tmp_path)
    )
    assert out.returncode == 0 and out.stdout.strip() == "[]", out.stdout[-3000:] + out.stderr[-3000:]
    result = verify(VerifyConfig(bundle, progress=False))
    assert result.ok, result.findings
    own = [python, "-m", "miracle_reader", "verify", str(bundle)]  # the installed reader's own check
    done = subprocess.run(own, check=False, capture_output=True, text=True, env=_env(tmp_path))
    assert done.returncode == 0 and done.stdout.startswith("verify: ok: 4 episodes"), (
        done.stdout + done.stderr
    )
