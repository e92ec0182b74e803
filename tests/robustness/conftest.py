"""Fixtures of the robustness suite, the soak deselection and the figures file.

Soak tests (``@pytest.mark.soak``) are deselected unless a ``-m`` expression is given, so ``make test``
(``pytest -n 2 -q``) skips them and ``make soak`` (``pytest -m soak -p no:xdist``) runs only them.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from tests.conftest import SHARED
from tests.robustness import figures
from tests.robustness.study import copy_tree, simulate_study


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if config.getoption("markexpr", ""):
        return
    soak = [item for item in items if item.get_closest_marker("soak") is not None]
    if soak:
        config.hook.pytest_deselected(items=soak)
        items[:] = [item for item in items if item.get_closest_marker("soak") is None]


def pytest_sessionfinish(session: pytest.Session) -> None:
    figures.flush()


@pytest.fixture
def note(request: pytest.FixtureRequest) -> Callable[..., None]:
    """``note(kills=1, ...)``: count figures for this test (written to out/robustness/figures.json)."""

    def _note(**counts: int) -> None:
        figures.record(request.node.nodeid, **counts)

    return _note


@pytest.fixture(scope="session")
def sample(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The real DeFINE sample (``../shared/define-sample``; like ``define_sample``, but session-scoped)."""
    path = SHARED / "define-sample"
    if not path.is_dir():
        pytest.skip(f"{path} not present")
    return path


@pytest.fixture(scope="session")
def sim_study(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """A small simulated study (2 participants x (2 + 2) trials, release build): ``(raw, truth)``.
    Read-only for tests: copy it (``sim_copy``) to change it."""
    return simulate_study(tmp_path_factory.mktemp("sim"))


@pytest.fixture(scope="session")
def policy_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A small, really trained policy artifact (``make_policy``, a few seconds). Read-only: copy it."""
    from tests.stages.common.nav.policy_fixtures import make_policy  # noqa: PLC0415 - imports torch

    return make_policy(tmp_path_factory.mktemp("policy"), features="circle")  # the attacks edit reward/W0


@pytest.fixture
def sim_copy(sim_study: tuple[Path, Path], tmp_path: Path) -> tuple[Path, Path]:
    """A writable copy of :func:`sim_study` in this test's ``tmp_path``: ``(raw, truth)``."""
    raw, truth = sim_study
    return copy_tree(raw, tmp_path / "raw"), truth
