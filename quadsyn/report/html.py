"""Self-contained HTML pages: tables from rows, text, one page (figures: quadsyn.plotting)."""

from __future__ import annotations

import html
import re

STYLE = """body{font-family:system-ui,sans-serif;max-width:1150px;margin:2em auto;color:#222}
h1{font-size:1.5em}h2{font-size:1.2em;border-bottom:1px solid #ccc;margin-top:1.6em}
table{border-collapse:collapse;margin:.6em 0;font-size:.9em}td,th{border:1px solid #ccc;
padding:3px 8px;text-align:right}th{background:#f3f3f3}
td:first-child,th:first-child{text-align:left}
.note{color:#555;font-size:.9em}.warn{color:#a40}img{max-width:100%}
tr.fail td{color:#c00;font-weight:600;background:#fff0f0}tr.info td{color:#777}
tr.notmet td{color:#8a5a00;background:#fff6e0}
.failtext{color:#c00;font-weight:600}.pass{color:#070}
td.bad{color:#c00;font-weight:700;background:#fff0f0}
p.verdict{font-size:1.05em;margin:.9em 0 .3em}.wide{overflow-x:auto;max-width:100%}
nav.toc{background:#f7f7f7;border:1px solid #ddd;padding:.4em 1em;margin:1em 0}
nav.toc ol{margin:.3em 0;columns:2}figure{margin:1em 0}
figcaption{color:#555;font-size:.85em;text-align:center}.defs p{margin:.25em 0}
.grid{display:grid;grid-template-columns:1fr 1fr;gap:6px 14px;align-items:start}
.grid figure{margin:.4em 0}details{margin:.8em 0}summary{cursor:pointer}.prov table{font-size:.82em}
.prov td{text-align:left;word-break:break-all}"""


def fmt(v, digits: int = 4) -> str:
    if v is None:
        return "–"
    if isinstance(v, float):
        return f"{v:.{digits}g}"
    return html.escape(str(v))


def table_html(header, rows, digits: int = 4) -> str:
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{fmt(c, digits)}</td>" for c in r) + "</tr>"
                   for r in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


PAGE_FORMAT = 1       # the format of the marker every page quadsyn writes carries in its head
_MARKER = re.compile(r"<meta name='generator' content='quadsyn (\w+) page, format (\d+)'>")


def marker(kind: str) -> str:
    """The head tag that marks a page as quadsyn's (``kind``: identify, validate, compare)."""
    return f"<meta name='generator' content='quadsyn {kind} page, format {PAGE_FORMAT}'>"


def page_kind(head: str) -> str | None:
    """The kind of quadsyn page ``head`` (the start of an HTML file) is, from its marker in the
    ``<head>``; None when it carries none (a page quadsyn did not write, or any other file)."""
    end = head.find("</head>")
    m = _MARKER.search(head if end < 0 else head[:end])
    return m.group(1) if m else None


def page(title: str, sections: list[str], kind: str = "page") -> str:
    return (f"<!doctype html><html><head><meta charset='utf-8'>{marker(kind)}"
            f"<title>{html.escape(title)}</title>"
            f"<style>{STYLE}</style></head><body><h1>{html.escape(title)}</h1>"
            + "\n".join(sections) + "</body></html>")


def text(s: str, cls: str = "note") -> str:
    return f"<p class='{cls}'>{html.escape(s)}</p>"
