"""A bundle copied elsewhere installs its own reader into a fresh virtual environment, offline, and loads
every episode with it: no MIRACLE code, no jsonschema, only the reader's declared dependencies."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import venv
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement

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


def test_bundle_reader_installs_offline_and_loads_every_episode(rosbag_bundle: Path, tmp_path: Path) -> None:
    bundle = Path(shutil.copytree(rosbag_bundle, tmp_path / "elsewhere" / "bundle"))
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
    (wheel,) = sorted((bundle / "reader" / "dist").glob("miracle_reader-*-py3-none-any.whl"))
    install = [python, "-m", "pip", "install", "--no-index", "--no-deps", "-q", str(wheel)]
    environ = {"PATH": os.environ.get("PATH", ""), "HOME": str(tmp_path), "PIP_CONFIG_FILE": os.devnull}
    done = subprocess.run(install, check=False, capture_output=True, text=True, cwd=tmp_path, env=environ)
    assert done.returncode == 0, done.stdout + done.stderr
    out = subprocess.run(
        [python, "-c", _LOAD, str(bundle)], check=False, capture_output=True, text=True, cwd=tmp_path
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
