"""``index.html``: the dataset card as a self-contained web page (figures linked from the bundle).

A small Markdown subset, exactly what :mod:`stages.handoff.card` writes: ``#``/``##`` headings,
paragraphs, ``**bold**``, ``*italic*``, `` `code` ``, ``![alt](src)`` images, pipe tables and ``-`` lists.
Text is HTML-escaped before the inline markup is applied, so no card text can inject markup.
"""

from __future__ import annotations

import html
import re

__all__ = ["card_html"]

_STYLE = (
    "body{font-family:system-ui,sans-serif;max-width:60rem;margin:2rem auto;padding:0 1rem;line-height:1.5}"
    "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:.2rem .6rem;text-align:left}"
    "code{background:#f3f3f3;padding:0 .2rem}img{max-width:100%}"
)
_INLINE = (
    (re.compile(r"!\[([^\]]*)\]\(([^)\s]+)\)"), r'<img alt="\1" src="\2">'),
    (re.compile(r"`([^`]+)`"), r"<code>\1</code>"),
    (re.compile(r"\*\*(.+?)\*\*"), r"<strong>\1</strong>"),
    (re.compile(r"(?<![*\w])\*([^*\s][^*]*?)\*(?![*\w])"), r"<em>\1</em>"),
)


def _inline(text: str) -> str:
    out = html.escape(text, quote=True)
    for pattern, repl in _INLINE:
        out = pattern.sub(repl, out)
    return out


def _cells(row: str) -> list[str]:
    return [c.strip() for c in row.strip().strip("|").split("|")]


def _table(lines: list[str]) -> str:
    head, body = _cells(lines[0]), [_cells(r) for r in lines[2:]]
    out = "<table><thead><tr>" + "".join(f"<th>{_inline(c)}</th>" for c in head) + "</tr></thead><tbody>"
    out += "".join("<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in row) + "</tr>" for row in body)
    return out + "</tbody></table>"


def _block(block: str) -> str:
    lines = block.split("\n")
    if lines[0].startswith("## "):
        return f"<h2>{_inline(lines[0][3:])}</h2>"
    if lines[0].startswith("# "):
        return f"<h1>{_inline(lines[0][2:])}</h1>"
    if all(line.startswith("|") for line in lines) and len(lines) >= 2:
        return _table(lines)
    text = [line for line in lines if not line.lstrip().startswith("- ")]
    items = [line.lstrip()[2:] for line in lines if line.lstrip().startswith("- ")]
    out = f"<p>{_inline(' '.join(text))}</p>" if text else ""
    if items:
        out += "<ul>" + "".join(f"<li>{_inline(i)}</li>" for i in items) + "</ul>"
    return out


def card_html(markdown: str, title: str) -> str:
    """The page of the card ``markdown`` (blocks separated by blank lines)."""
    blocks = [b for b in markdown.strip().split("\n\n") if b.strip()]
    body = "\n".join(_block(b) for b in blocks)
    return (
        f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>'
        f"<style>{_STYLE}</style></head><body>\n{body}\n</body></html>\n"
    )
