"""The installed dependency closure of the project (with its test extras) holds no pyarrow."""

from __future__ import annotations

import re
from importlib import metadata

from packaging.requirements import Requirement

FORBIDDEN = {"pyarrow"}


def _closure(root: str, extras: set[str]) -> set[str]:
    seen: set[str] = set()
    todo: list[tuple[str, set[str]]] = [(root, extras)]
    while todo:
        name, wanted = todo.pop()
        key = re.sub(r"[-_.]+", "-", name).lower()
        if key in seen:
            continue
        seen.add(key)
        try:
            requires = metadata.requires(name) or []
        except metadata.PackageNotFoundError:
            continue
        for line in requires:
            req = Requirement(line)
            if req.marker is not None:
                envs = [{"extra": e} for e in wanted] or [{"extra": ""}]
                if not any(req.marker.evaluate(env) for env in envs):
                    continue
            todo.append((req.name, set(req.extras)))
    return seen


def test_closure_has_no_pyarrow() -> None:
    closure = _closure("miracle-nav", {"test"})
    assert {"mcap", "pandas", "numpy", "torch", "mujoco", "rosbags"} <= closure
    assert not closure & FORBIDDEN, f"pyarrow reached the closure: {sorted(closure & FORBIDDEN)}"


def test_environment_has_no_pyarrow() -> None:
    installed = {re.sub(r"[-_.]+", "-", d.metadata["Name"]).lower() for d in metadata.distributions()}
    assert not installed & FORBIDDEN, "pyarrow is installed in the project environment"
