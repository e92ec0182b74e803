"""The sweep's outputs: ``table.csv``, ``table.md``, ``comparison.png`` and ``index.html``.

``index.html`` shows the figure and the table, each run linked to its own ``report.html``. Everything is
written atomically and depends only on the runs' metrics, so the same sweep gives the same bytes whatever
executor ran it.
"""

from __future__ import annotations

import html
from pathlib import Path
from typing import Any

from stages.common.io.atomic import atomic_write_bytes, atomic_write_text
from stages.sweep.figure import comparison_png
from stages.sweep.plan import RUNS_DIR
from stages.sweep.table import COLUMNS, to_csv, to_markdown

__all__ = ["OUTPUTS", "write_outputs"]

OUTPUTS = ("table.csv", "table.md", "comparison.png", "index.html")
TITLE = "MIRACLE training sweep: held-out metrics per run"


def _cell(value: Any) -> str:
    if value is None:
        return "-"
    return f"{value:.4g}" if isinstance(value, float) else html.escape(str(value))


def _page(rows: list[dict[str, Any]], units: dict[str, str]) -> str:
    head = "".join(f"<th>{html.escape(c)}</th>" for c in COLUMNS)
    body = "".join(
        "<tr>"
        + f'<td><a href="{RUNS_DIR}/{html.escape(r["run"])}/report.html">{html.escape(r["run"])}</a></td>'
        + "".join(f"<td>{_cell(r[c])}</td>" for c in COLUMNS[1:])
        + "</tr>"
        for r in rows
    )
    notes = "".join(f"<li><b>{html.escape(k)}</b>: {html.escape(v)}</li>" for k, v in sorted(units.items()))
    return f"""<!doctype html><html><head><meta charset="utf-8"><title>{TITLE}</title>
<style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:3px 6px;font-size:13px}}</style></head><body>
<h1>{TITLE}</h1>
<p>{len(rows)} runs on the participants each run held out (the seed draws them). Lower NLL and higher
success are better; <code>table.csv</code> and <code>table.md</code> hold the same numbers.</p>
<img src="comparison.png" alt="held-out NLL and success per configuration">
<table><tr>{head}</tr>{body}</table>
<h2>Units</h2><ul>{notes}</ul>
</body></html>
"""


def write_outputs(out: Path, rows: list[dict[str, Any]], units: dict[str, str]) -> dict[str, Path]:
    """Write the four outputs into ``out``; return their paths by name."""
    paths = {name: Path(out) / name for name in OUTPUTS}
    atomic_write_text(paths["table.csv"], to_csv(rows))
    atomic_write_text(paths["table.md"], to_markdown(rows, TITLE))
    atomic_write_bytes(paths["comparison.png"], comparison_png(rows, TITLE))
    atomic_write_text(paths["index.html"], _page(rows, units))
    return paths
