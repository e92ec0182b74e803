"""``miracle drive POLICY``: the policy as a ROS 2 node on DDS (no ROS install needed)."""

from __future__ import annotations

import argparse

from pipeline.options import add_config_options, build_config

__all__ = ["HELP", "register"]

HELP = "run the policy as a ROS 2 node (DDS): odometry and light detections in, /cmd_vel out"

_EPILOG = """\
Subscribes to /odom (nav_msgs/Odometry in the room frame), /miracle/light (geometry_msgs/PointStamped in
base_link, a NaN point when nothing is seen, at the detector's rate), /miracle/stop (std_msgs/Bool,
e-stop), and /map (nav_msgs/OccupancyGrid) with --wait-map. Publishes /cmd_vel (geometry_msgs/Twist)
at --rate-hz, /miracle/plan (nav_msgs/Path) and /miracle/state (std_msgs/String, JSON). Commands are
clamped to --profile; zero velocity on the e-stop and when odometry or detections are older than
--max-age-s. SIGINT or SIGTERM stops it with a zero command. See docs/DEPLOY.md before a real robot.

examples:
  miracle drive out/policy --room 10,10
  miracle drive out/policy --wait-map --domain-id 7 --namespace /go1 --profile go1-sim
  miracle drive out/policy --dds-config loopback --duration-s 30
"""


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from stages.validate_go1.bridge.config import DriveConfig  # noqa: PLC0415 - built only when chosen

    parser = sub.add_parser(
        "drive",
        help=HELP,
        description=(
            "Drive a robot with the policy artifact: a ROS 2 node over CycloneDDS (rt/ topics, ROS 2 "
            "types, CDR) that a Go1's ROS 2 driver follows through /cmd_vel."
        ),
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_config_options(parser, DriveConfig)
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from stages.validate_go1.bridge.config import DriveConfig  # noqa: PLC0415 - the stage loads when it runs
    from stages.validate_go1.bridge.drive import drive  # noqa: PLC0415 - DDS and MuJoCo load only to drive

    config = build_config(DriveConfig, args)
    result = drive(config)
    print(
        f"drive: stopped after {result.commands} commands and {result.plans} plans (last mode {result.mode})"
    )
    return 0
