"""Simulated DeFINE studies: the embedded default data (``miracle simulate``).

Participants search for the hidden goal with the fly's help and improve over their trials; sessions are
written in exactly DeFINE's on-disk format, the true goals to a separate file.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from stages.common.lazy import lazy_exports
from stages.simulate.config import BUILDS, SimulateConfig

if TYPE_CHECKING:  # loaded on first use (stages/common/lazy.py): the config imports cheaply
    from stages.simulate.run import MARKER, TRUTH_FORMAT, SimulateResult, run

__all__ = ["BUILDS", "MARKER", "TRUTH_FORMAT", "SimulateConfig", "SimulateResult", "run"]
lazy_exports(
    __name__,
    {
        "MARKER": "stages.simulate.run",
        "SimulateResult": "stages.simulate.run",
        "TRUTH_FORMAT": "stages.simulate.run",
        "run": "stages.simulate.run",
    },
)
