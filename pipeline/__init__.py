"""Orchestration: options from the stages' configs, the stage graph, run records and the ``miracle`` CLI.

Only this package wires stages together and resolves paths; stages never import it.
"""

__version__ = "0.1.0"
