"""``python -m bench NAME``: a partial run replaces its own rows and keeps the others."""

from __future__ import annotations

from bench.__main__ import merge_rows


def _row(bench: str, by: str | None, ours: float) -> dict[str, object]:
    return {"bench": bench, "ours": ours, "written_by": by}


def test_a_partial_run_replaces_only_its_own_rows() -> None:
    old = [_row("go1", "bench_go1", 1.0), _row("ingest", "bench_ingest", 2.0), _row("x", "bench_x", 3.0)]
    new = [_row("go1", "bench_go1", 9.0)]
    merged = merge_rows(old, {"bench_go1"}, new)
    assert [(r["bench"], r["ours"]) for r in merged] == [("ingest", 2.0), ("x", 3.0), ("go1", 9.0)]


def test_rows_without_a_writer_are_replaced() -> None:
    merged = merge_rows([_row("old", None, 1.0)], {"bench_go1"}, [_row("go1", "bench_go1", 2.0)])
    assert [r["bench"] for r in merged] == ["go1"]
