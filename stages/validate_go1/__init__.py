"""MuJoCo Unitree Go1 validation of a policy artifact: ``miracle validate-go1 POLICY --out REPORT``.

The robot senses a light, builds the artifact's reward map for it, plans on the grid, and walks the
planned cells with a trot gait in a walled room; every run is recorded as an MCAP and summarised
(``REPORT/summary.json``, ``REPORT/paths.png``, ``REPORT/index.html``). See docs/GO1.md.
"""

from stages.validate_go1.config import Go1Config
from stages.validate_go1.run import Result, run

__all__ = ["Go1Config", "Result", "run"]
