"""The stage graph: which stage reads which artifact and writes which.

The wiring lives here, outside the stages (like kedro's ``node(func, inputs, outputs)``). ``miracle graph``
prints it; tests/pipeline/test_graph.py checks the Makefile against it (a target per stage, running its
subcommand on the stage's input and output folders, and ``make demo``/``make train`` in this order).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["STAGES", "Stage", "order"]


@dataclass(frozen=True)
class Stage:
    """One node: ``command`` is the ``miracle`` subcommand that runs it."""

    name: str
    command: str
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    doc: str


STAGES: tuple[Stage, ...] = (
    Stage("simulate", "simulate", (), ("raw", "truth"), "simulated participants in DeFINE's on-disk format"),
    Stage("ingest", "ingest", ("raw", "key"), ("dataset",), "raw DeFINE logs -> anonymised MCAP episodes"),
    Stage("tiers", "tiers", ("dataset",), ("dataset",), "curriculum tiers by trial index (manifest)"),
    Stage("train", "train", ("dataset",), ("run",), "deep MaxEnt IRL per curriculum stage"),
    Stage("export", "export", ("run",), ("policy",), "versioned, numpy-loadable policy artifact"),
    Stage("validate-go1", "validate-go1", ("policy",), ("go1",), "MuJoCo Unitree Go1 validation suite"),
    Stage("sweep", "sweep", ("dataset",), ("sweep",), "grid of training runs compared on held-out metrics"),
    Stage("handoff", "handoff", ("dataset",), ("bundle",), "verifiable bundle for other labs"),
)


def order(stages: tuple[Stage, ...] = STAGES) -> list[Stage]:
    """Stages in an order where each one's inputs are produced before it (stable topological sort)."""
    produced: set[str] = {"key"}
    remaining = list(stages)
    done: list[Stage] = []
    while remaining:
        ready = [s for s in remaining if set(s.inputs) <= produced or set(s.inputs) & set(s.outputs)]
        if not ready:
            names = ", ".join(s.name for s in remaining)
            raise ValueError(f"stage graph has a cycle or a missing input among: {names}")
        stage = ready[0]
        remaining.remove(stage)
        done.append(stage)
        produced.update(stage.outputs)
    return done
