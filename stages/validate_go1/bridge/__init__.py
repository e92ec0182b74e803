"""The Go1 validation over ROS 2: the policy as a ROS 2 node on DDS (``miracle drive``), the simulated Go1
as a ROS 2 robot in its own process (``miracle validate-go1 --bridge dds``), robot runs as ROS 2 bags.

- :mod:`.profile`: robot velocity limits (Go1 by default) that every published command is clamped to;
- :mod:`.safety`: the gate between the policy and ``/cmd_vel``: zero on stale odometry or detections,
  on the e-stop, before the first odometry;
- :mod:`.node`: the policy node's run loop (wall clock, or lock-step on ``/clock`` in simulation);
- :mod:`.remote`: the simulated robot's side: a ``Controller`` that answers the episode loop through DDS;
- :mod:`.drive`: ``miracle drive POLICY``.
"""
