"""``python -m bench [name ...]``: run the benchmarks, print one table, write out/bench/bench.json."""

from __future__ import annotations

import dataclasses
import importlib
import json
import pkgutil
import sys
from pathlib import Path

import bench
from bench.rows import Row


def _modules(names: list[str]) -> list[str]:
    found = sorted(m.name for m in pkgutil.iter_modules(bench.__path__) if m.name.startswith("bench_"))
    if not names:
        return found
    wanted = [f"bench_{n}" if not n.startswith("bench_") else n for n in names]
    unknown = sorted(set(wanted) - set(found))
    if unknown:
        raise SystemExit(f"bench: unknown benchmark(s) {unknown}; known: {found}")
    return wanted


def main(argv: list[str]) -> int:
    rows: list[Row] = []
    for name in _modules(argv):
        print(f"== {name}", flush=True)
        rows.extend(importlib.import_module(f"bench.{name}").run())
    header = f"{'bench':<14} {'metric':<34} {'ours':>12} {'peer':>12} {'ratio':>8} {'target':>7}  peer / note"
    print("\n" + header + "\n" + "-" * len(header))
    for r in rows:
        target = "" if r.target is None else f">={r.target:g}"
        flag = "" if r.meets_target is None else (" ok" if r.meets_target else " MISS")
        print(
            f"{r.bench:<14} {r.metric + ' [' + r.unit + ']':<34} {r.ours:>12.4g} {r.peer:>12.4g} "
            f"{r.ratio:>7.2f}x {target:>7}{flag}  {r.peer_name}{' - ' + r.note if r.note else ''}"
        )
    out = Path("out/bench")
    out.mkdir(parents=True, exist_ok=True)
    payload = [dataclasses.asdict(r) | {"ratio": r.ratio, "meets_target": r.meets_target} for r in rows]
    (out / "bench.json").write_text(json.dumps(payload, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
