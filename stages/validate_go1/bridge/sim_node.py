"""The policy node's process for a simulated episode: ``python -m stages.validate_go1.bridge.sim_node JOB``.

``JOB`` is a JSON file written by :mod:`.remote`: the scenario, the controller's name and options, the
policy folder and the node's settings (``DriveConfig`` fields). The controller is the one the in-process
run builds (``baselines.make_controller``) for the same scenario; the node runs lock-step on ``/clock``
until SIGTERM or SIGINT, then sends zero velocity and exits 0.
"""

from __future__ import annotations

import json
import signal
import sys
import threading
from pathlib import Path
from types import FrameType
from typing import Any

import numpy as np

from stages.common.nav.policy import Policy
from stages.common.ros2.dds import Bus, DdsSettings
from stages.validate_go1.baselines import make_controller
from stages.validate_go1.bridge.config import DriveConfig
from stages.validate_go1.bridge.node import PolicyNode, Room
from stages.validate_go1.episode import Controller
from stages.validate_go1.scenarios import Scenario

__all__ = ["main"]


def main(argv: list[str]) -> int:
    job = json.loads(Path(argv[0]).read_text(encoding="utf-8"))
    scenario = Scenario.from_dict(job["scenario"])
    config = DriveConfig(**job["node"])
    policy = Policy.load(config.policy)
    name = str(job["controller"])
    options: dict[str, Any] = {
        k: tuple(v) if isinstance(v, list) else v for k, v in job.get("options", {}).items()
    }

    def make(room: Room) -> Controller:  # noqa: ARG001 - the scenario knows the room, as in-process
        return make_controller(name, scenario, policy, np.random.default_rng(0), **options)

    stop = threading.Event()

    def on_signal(signum: int, frame: FrameType | None) -> None:  # noqa: ARG001
        stop.set()

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    bus = Bus(DdsSettings(config.domain_id, config.dds_config))
    PolicyNode(bus, config, make).run_lockstep(stop)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
