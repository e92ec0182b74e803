"""DeFINE's folder names: an experiment folder is ``<scenario>_<locomotion>``."""

from __future__ import annotations

import re

__all__ = ["scenario_label"]

_SCENARIO = re.compile(r"scenario[0-9]{1,3}")


def scenario_label(experiment: str) -> str:
    """The scenario as ingest names it: ``scenarioN`` from ``scenarioN_<locomotion>``, else ``other``."""
    head, _, _ = experiment.rpartition("_")
    return head if _SCENARIO.fullmatch(head) else "other"
