"""``python -m bench [name ...]``: run the benchmarks, print one table, write out/bench/bench.json.

With names, only those benchmarks run; their rows replace the rows of the same benchmarks in an existing
``bench.json`` and every other row is kept (each row says which run wrote it in ``written_by``: the
benchmark module), so a partial rerun does not erase the rest. The file is written atomically."""

from __future__ import annotations

import dataclasses
import importlib
import json
import pkgutil
import sys
from pathlib import Path

import bench
from bench.rows import Row
from stages.common.io.atomic import atomic_write_text

BENCH_JSON = Path("out/bench/bench.json")


def _modules(names: list[str]) -> list[str]:
    found = sorted(m.name for m in pkgutil.iter_modules(bench.__path__) if m.name.startswith("bench_"))
    if not names:
        return found
    wanted = [f"bench_{n}" if not n.startswith("bench_") else n for n in names]
    unknown = sorted(set(wanted) - set(found))
    if unknown:
        raise SystemExit(f"bench: unknown benchmark(s) {unknown}; known: {found}")
    return wanted


Rows = list[dict[str, object]]


def merge_rows(old: Rows, ran: set[str], new: Rows) -> Rows:
    """``new`` (the rows of the benchmark modules ``ran``) after the rows of ``old`` that no module of
    ``ran`` wrote (rows without ``written_by``, from before it was recorded, are replaced by any run)."""
    kept = [r for r in old if r.get("written_by") is not None and r.get("written_by") not in ran]
    return kept + new


def _old_rows(path: Path) -> Rows:
    if not path.is_file():
        return []
    try:
        rows = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise SystemExit(f"bench: {path}: not JSON ({exc}); delete it or run every benchmark") from exc
    if not isinstance(rows, list):
        raise SystemExit(f"bench: {path}: expected a list of rows; delete it or run every benchmark")
    return [r for r in rows if isinstance(r, dict)]


def main(argv: list[str]) -> int:
    rows: list[Row] = []
    written: Rows = []
    modules = _modules(argv)
    for name in modules:
        print(f"== {name}", flush=True)
        mine = importlib.import_module(f"bench.{name}").run()
        rows.extend(mine)
        written.extend(
            dataclasses.asdict(r) | {"ratio": r.ratio, "meets_target": r.meets_target, "written_by": name}
            for r in mine
        )
    header = f"{'bench':<14} {'metric':<34} {'ours':>12} {'peer':>12} {'ratio':>8} {'target':>7}  peer / note"
    print("\n" + header + "\n" + "-" * len(header))
    for r in rows:
        target = "" if r.target is None else f">={r.target:g}"
        flag = "" if r.meets_target is None else (" ok" if r.meets_target else " MISS")
        print(
            f"{r.bench:<14} {r.metric + ' [' + r.unit + ']':<34} {r.ours:>12.4g} {r.peer:>12.4g} "
            f"{r.ratio:>7.2f}x {target:>7}{flag}  {r.peer_name}{' - ' + r.note if r.note else ''}"
        )
    BENCH_JSON.parent.mkdir(parents=True, exist_ok=True)
    old = _old_rows(BENCH_JSON) if argv else []
    payload = merge_rows(old, set(modules), written)
    atomic_write_text(BENCH_JSON, json.dumps(payload, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
