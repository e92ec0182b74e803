"""The navigation model shared by training and the robot: grid MDP, numpy planner, stimulus cue."""
