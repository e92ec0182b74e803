"""Where a Go1 episode's CPU goes: ``python -m bench.go1_parts [SCENARIO ...]`` (default the bench's four).

Runs ``bench.bench_go1``'s episodes (the policy ``$POLICY`` or ``out/policy``, else circle_fit) in this
process with one BLAS thread, each named part wrapped in a ``time.process_time`` counter, and prints each
part's CPU seconds, share of the episodes' CPU and calls. Each part's time is less the counter's own cost
inside it (measured on an empty function, about a microsecond a call: it matters for the parts called every
tick); the episodes' total still holds the counters' cost, so the shares of per-tick parts are a little low.
Parts nest (``nav.command`` holds the plans), so the shares do not add up to 100 %. Not part of
``make bench`` (no peer, no target): it says where to look.
"""

from __future__ import annotations

import inspect
import os
import sys
import time
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path
from typing import Any

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

from bench import bench_go1
from stages.common.nav import policy as policy_module
from stages.common.nav.policy import Policy
from stages.validate_go1 import (
    episode,
    gait,
    mapping,
    navigator,
    occupancy,
    planning,
    search,
    sensing,
)
from stages.validate_go1.model import resolve_go1
from stages.validate_go1.suite import default_suite

PARTS: list[tuple[Any, str, str]] = [
    (gait.GaitController, "step", "gait"),
    (navigator.PolicyNavigator, "command", "navigator (policy), all"),
    (navigator.Navigator, "command", "navigator (rules), all"),
    (planning.PolicyPlanner, "_qv", "policy plans (rewards + value iteration)"),
    (planning, "soft_value_iteration", "  value iteration"),
    (policy_module, "reward_maps", "  reward maps"),
    (policy_module, "plan_inputs", "  plan inputs"),
    (planning, "exit_distribution", "  exit mass (planning.exit_distribution)"),
    (occupancy.Occupancy, "add_scan", "map (Occupancy.add_scan)"),
    (search.Search, "looked", "search's looked map (Search.looked)"),
    (mapping.RangeScanner, "scan", "range scans"),
    (sensing.LightSensor, "read", "light sensor"),
    (episode, "_read", "episode: measure"),
    (episode._BodyRecord, "add", "episode: recording"),
    (episode.Disturbances, "push", "episode: pushes"),
    (episode.Disturbances, "move_light", "episode: light"),
    (episode.Monitor, "check", "episode: monitor"),
]


def _wrap(owner: Any, name: str, label: str, spent: dict[str, float], calls: dict[str, int]) -> None:
    """Time ``owner.name`` (a function, method or property's getter) under ``label``."""
    found = inspect.getattr_static(owner, name)
    inner: Callable[..., Any] = found.fget if isinstance(found, property) else getattr(owner, name)

    def timed(*args: Any, **kwargs: Any) -> Any:
        t0 = time.process_time()
        try:
            return inner(*args, **kwargs)
        finally:
            spent[label] += time.process_time() - t0
            calls[label] += 1

    setattr(owner, name, property(timed) if isinstance(found, property) else timed)


def _empty() -> None:
    return None


def _counter_cost(n: int = 100_000) -> float:
    """CPU seconds a wrapped call's counter adds to the part it times (the best of three runs)."""
    best = float("inf")
    for _ in range(3):
        spent: dict[str, float] = defaultdict(float)
        calls: dict[str, int] = defaultdict(int)
        holder = type("Holder", (), {"f": staticmethod(_empty)})
        _wrap(holder, "f", "empty", spent, calls)
        for _ in range(n):
            holder.f()
        best = min(best, spent["empty"] / n)
    return best


def main(names: list[str]) -> int:
    spent: dict[str, float] = defaultdict(float)
    calls: dict[str, int] = defaultdict(int)
    per_call = _counter_cost()
    for owner, name, label in PARTS:
        _wrap(owner, name, label, spent, calls)
    folder = Path(os.environ.get("POLICY", "out/policy"))
    policy = Policy.load(folder) if (folder / "policy.json").is_file() else None
    suite = default_suite(0, n_static=0, n_hidden=bench_go1.SUITE)
    root = os.environ.get("MENAGERIE_ROOT")
    robot = resolve_go1("auto", Path(root) if root else None)
    sim = cpu = physics = 0.0
    for s in suite:
        if names and s.name not in names:
            continue
        got = bench_go1._episode(bench_go1._scene(robot, s), s, policy)
        sim, cpu, physics = sim + got[0], cpu + got[1], physics + got[2]
    if cpu == 0.0:
        raise SystemExit(f"go1_parts: no scenario of {names} in {[s.name for s in suite]}")
    who = f"policy {folder}" if policy else "circle_fit"
    counters = f"the counters {per_call * 1e6:.2f} us a call"
    print(f"{who}: {sim:.1f} simulated s in {cpu:.2f} CPU s ({sim / cpu:.1f}x); {counters}")
    print(f"  {'MuJoCo stepping':44} {physics:7.3f} s {100 * physics / cpu:5.1f} %")
    net = {label: max(0.0, s_ - calls[label] * per_call) for label, s_ in spent.items()}
    for label, s_ in sorted(net.items(), key=lambda kv: -kv[1]):
        each = f"{1e6 * s_ / calls[label]:.1f} us each"
        print(f"  {label:44} {s_:7.3f} s {100 * s_ / cpu:5.1f} %  {calls[label]} calls, {each}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
