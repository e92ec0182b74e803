"""MuJoCo Unitree Go1 validation of a policy artifact: ``miracle validate-go1 POLICY --out REPORT``.

The robot senses a light (hanging by the goal, or circling a hidden goal like DeFINE's fly), builds its
cue from what it saw with the training's observation model, plans with the artifact on the room's map,
and walks the plan with a trot gait; every episode is recorded as an MCAP and summarised
(``REPORT/summary.json``, ``REPORT/paths.png``, ``REPORT/index.html``). See docs/GO1.md.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from stages.common.lazy import lazy_exports
from stages.validate_go1.config import Go1Config

if TYPE_CHECKING:  # loaded on first use (stages/common/lazy.py): the config imports cheaply
    from stages.validate_go1.baselines import BASELINES, CONTROLLERS
    from stages.validate_go1.run import Result, run

__all__ = ["BASELINES", "CONTROLLERS", "Go1Config", "Result", "run"]
lazy_exports(
    __name__,
    {
        "BASELINES": "stages.validate_go1.baselines",
        "CONTROLLERS": "stages.validate_go1.baselines",
        "Result": "stages.validate_go1.run",
        "run": "stages.validate_go1.run",
    },
)
