"""The report's Markdown (the subset :mod:`govjax.report.page` writes) as one self-contained
HTML page: figures embedded as base64 PNG, interactive charts drawn by plotly.js carried inline
(the page asks the network for nothing)."""

from __future__ import annotations

import base64
import html
import re

from .interactive import plotly_js

_CSS = """body{font-family:-apple-system,Segoe UI,Helvetica,Arial,sans-serif;max-width:1200px;
margin:2em auto;padding:0 1em;color:#222;line-height:1.45}
table{border-collapse:collapse;margin:0.5em 0;font-size:0.85em}
td,th{border:1px solid #ccc;padding:3px 7px;text-align:right}
td:first-child,th:first-child{text-align:left}
th{background:#f2f2f2}img{max-width:100%;border:1px solid #eee;margin:0.3em 0}
h1{border-bottom:2px solid #1f77b4}h2{border-bottom:1px solid #ddd;margin-top:1.6em}
table:not(.kv) td{white-space:nowrap}table.kv td{text-align:left}
ul.legend{font-size:0.85em;color:#444}.chart{min-height:400px}
.details{border:1px solid #ccc;background:#fafafa;padding:6px 10px;margin:4px 0 1em}
code{background:#f4f4f4;padding:0 3px}"""


def _inline(text: str) -> str:
    t = html.escape(text)
    t = re.sub(r"`(.+?)`", r"<code>\1</code>", t)
    t = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", t)
    t = re.sub(r"(?<![\w*])\*(?!\s)(.+?)(?<!\s)\*(?![\w*])", r"<i>\1</i>", t)
    return t


def _png(path: str) -> str:
    with open(path, "rb") as fh:
        return "data:image/png;base64," + base64.b64encode(fh.read()).decode()


def _table(rows: list) -> list:
    cells = [[c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", r.strip()[1:-1])]
             for r in rows]
    head, body = cells[0], cells[2:]
    out = ["<table>" if any(h for h in head) else "<table class='kv'>"]
    if any(h for h in head):
        out.append("<tr>" + "".join(f"<th>{_inline(h)}</th>" for h in head) + "</tr>")
    out += ["<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r) + "</tr>" for r in body]
    return out + ["</table>"]


def _block(ln: str, figs: dict, charts: dict) -> str:
    """One line that is not part of a table or a list."""
    m = re.match(r"^(#{1,4}) (.*)$", ln)
    if m:
        k = len(m.group(1))
        return f"<h{k}>{_inline(m.group(2))}</h{k}>"
    m = re.match(r"^@@html:(.+)@@$", ln)
    if m:
        name = m.group(1)
        static = (f"<div id='{name}-static'><img alt='{name} (static picture)' "
                  f"src='{_png(figs[name])}'></div>" if name in figs else "")
        return static + charts.get(name, "")
    m = re.match(r"^!\[(.*)\]\(@@(.+)@@\)$", ln)
    if m:
        return f'<img alt="{html.escape(m.group(1))}" src="{_png(figs[m.group(2)])}">'
    return f"<p>{_inline(ln)}</p>" if ln.strip() else ""


def html_page(md: str, figs: dict, charts: dict) -> str:
    """Markdown (the subset the report writes) to one HTML page with embedded PNGs; a line
    ``@@html:name@@`` becomes the interactive chart ``charts[name]`` (HTML), followed by its
    static picture ``figs[name]`` (shown where scripts do not run, e.g. in an e-mail; the
    chart hides it once drawn)."""
    out, lines, i = [], md.splitlines(), 0
    while i < len(lines):
        ln = lines[i]
        if ln.startswith("|") or ln.startswith("- "):
            mark = ln[0]
            rows = []
            while i < len(lines) and lines[i].startswith(mark) and lines[i].strip():
                rows.append(lines[i])
                i += 1
            out += (_table(rows) if mark == "|" else
                    ["<ul class='legend'>"] + [f"<li>{_inline(r[2:])}</li>" for r in rows]
                    + ["</ul>"])
            continue
        out.append(_block(ln, figs, charts))
        i += 1
    body = "\n".join(o for o in out if o)
    js = f"<script>{plotly_js()}</script>" if charts else ""
    return (f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>govjax report</title>"
            f"<style>{_CSS}</style>{js}</head><body>\n{body}\n</body></html>\n")
