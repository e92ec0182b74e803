"""MuJoCo Unitree Go1 validation of a policy artifact: ``run(config) -> Result``.

The robot senses a light, builds the artifact's reward map for it, plans on the grid, and walks the
planned cells with a trot gait in a walled room; every run is recorded as an MCAP and summarised.
"""
