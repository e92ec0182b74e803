"""The sweep's outputs: ``table.csv``, ``table.md``, ``comparison.png`` and ``index.html``.

``index.html`` shows the figure, the headline table (IRL beside the baselines and the paired differences,
each run linked to its own ``report.html``) and, per run, its models x metrics table. Everything is
written atomically and depends only on the runs' metrics, so the same sweep gives the same bytes whatever
executor ran it.
"""

from __future__ import annotations

import html
from pathlib import Path

from stages.common.io.atomic import atomic_write_bytes, atomic_write_text
from stages.sweep.figure import comparison_png
from stages.sweep.plan import RUNS_DIR
from stages.sweep.table import HEADLINE, METRICS, RunRow, headline_cells, model_table, to_csv, to_markdown

__all__ = ["OUTPUTS", "write_outputs"]

OUTPUTS = ("table.csv", "table.md", "comparison.png", "index.html")
TITLE = "MIRACLE training sweep: cross-validated figures per run"

_ABOUT = """<p>Each run is one <code>miracle train</code>: cross-validation over participants (every
participant held out once), every model scored on the same held-out episodes with the same success
function. A figure is the mean over those episodes with its 95% bootstrap interval resampling
participants; <i>paired</i> differences (IRL minus a baseline) are taken episode by episode. Seeds change
the initial weights, batch order and bootstrap, not the folds. Comparing the runs here compares
configurations on held-out participants: a setting picked because it looks best in this table has been
chosen on those participants, so its figures are optimistic until it is evaluated again on others.
<code>table.csv</code> holds every figure of every run (per DeFINE block and tier too); <code>table.md</code>
the tables below.</p>"""


def _row(cells: list[str], tag: str = "td") -> str:
    return "<tr>" + "".join(f"<{tag}>{c}</{tag}>" for c in cells) + "</tr>"


def _html_cell(text: str) -> str:
    """``0.562 [0.375, 0.750]`` as the mean over its interval in small type (narrow columns)."""
    mean, sep, ci = text.partition(" ")
    return html.escape(mean) + (f"<br><small>{html.escape(ci)}</small>" if sep else "")


def _link(run: str) -> str:
    name = html.escape(run)
    return f'<a href="{RUNS_DIR}/{name}/report.html">{name}</a>'


def _details(r: RunRow) -> str:
    head, body = model_table(r)
    table = _row([html.escape(h) for h in head], "th") + "".join(
        _row([html.escape(b[0]), *(_html_cell(c) for c in b[1:])]) for b in body
    )
    return (
        f"<details><summary>{_link(r.run)}: {r.folds} folds, {r.participants} participants, "
        f"{r.episodes} held-out episodes</summary><table>{table}</table></details>"
    )


def _page(rows: list[RunRow], units: dict[str, str]) -> str:
    head = _row(["run", *(html.escape(label) for label, *_ in HEADLINE)], "th")
    body = "".join(_row([_link(r.run), *(_html_cell(c) for c in headline_cells(r))]) for r in rows)
    details = "".join(_details(r) for r in rows)
    shown = {k: v for k, v in sorted(units.items()) if k in METRICS or k == "ci95"}
    notes = "".join(f"<li><b>{html.escape(k)}</b>: {html.escape(v)}</li>" for k, v in shown.items())
    return f"""<!doctype html><html><head><meta charset="utf-8"><title>{TITLE}</title>
<style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse;margin:0.5em 0}}
td,th{{border:1px solid #ccc;padding:3px 6px;font-size:13px;text-align:center}}
small{{color:#555;white-space:nowrap}}
img{{max-width:100%}}</style></head><body>
<h1>{TITLE}</h1>
<p>{len(rows)} runs; cells are mean [95% CI].</p>
{_ABOUT}
<img src="comparison.png" alt="success, NLL per move, DTW and paired differences per run with 95% intervals">
<h2>Headline</h2>
<table>{head}{body}</table>
<h2>Every model, per run</h2>
{details}
<h2>Units</h2><ul>{notes}</ul>
</body></html>
"""


def write_outputs(out: Path, rows: list[RunRow], units: dict[str, str]) -> dict[str, Path]:
    """Write the four outputs into ``out``; return their paths by name."""
    paths = {name: Path(out) / name for name in OUTPUTS}
    atomic_write_text(paths["table.csv"], to_csv(rows))
    atomic_write_text(paths["table.md"], to_markdown(rows, TITLE))
    atomic_write_bytes(paths["comparison.png"], comparison_png(rows, TITLE))
    atomic_write_text(paths["index.html"], _page(rows, units))
    return paths
