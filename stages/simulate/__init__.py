"""Simulated DeFINE studies: the embedded default data (``miracle simulate``).

Participants search for the hidden goal with the fly's help and improve over their trials; sessions are
written in exactly DeFINE's on-disk format, the true goals to a separate file.
"""

from stages.simulate.config import BUILDS, SimulateConfig
from stages.simulate.run import MARKER, TRUTH_FORMAT, SimulateResult, run

__all__ = ["BUILDS", "MARKER", "TRUTH_FORMAT", "SimulateConfig", "SimulateResult", "run"]
