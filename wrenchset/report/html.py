"""A self-contained HTML page: everything embedded, nothing fetched.

Images are embedded as base64 ``data:`` URIs and plotly's JavaScript is
written into the page once, so the file opens offline, from a mail
attachment, in any browser.
"""

from __future__ import annotations

import base64
import html
import re
from dataclasses import dataclass, field
from pathlib import Path
from string import Template

__all__ = ["Section", "write_html", "markdown_to_html"]

_PAGE = Template("""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="wrenchset">
<title>$title</title>
<style>
body { font-family: system-ui, sans-serif; margin: 0 auto; max-width: 1180px; padding: 1em 2em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1em; }
td, th { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
tr:nth-child(even) td { background: #f6f6f6; }
.maps { display: flex; flex-wrap: wrap; gap: 8px; }
.maps img { width: 370px; border: 1px solid #ddd; }
.view { border: 1px solid #ddd; margin: 0.5em 0 1.5em; }
code { background: #f2f2f2; padding: 0 0.2em; }
.notes { color: #8a4b00; }
footer { color: #777; font-size: 0.85em; margin-top: 2em; }
</style>
$scripts
</head>
<body>
$summary
$notes
$sections
<h2>Files</h2>
<ul>$files</ul>
<footer>Made by wrenchset. Heavy cables by Irvine's parabolic model (Gouttefarde et al. 2011).</footer>
</body>
</html>
""")


@dataclass
class Section:
    """A part of the page: a heading, PNG images and plotly figures."""

    title: str
    images: list[Path] = field(default_factory=list)
    figures: list = field(default_factory=list)


def _inline(text: str) -> str:
    return re.sub(r"`([^`]+)`", r"<code>\1</code>", html.escape(text, quote=False))


def markdown_to_html(md: str) -> str:
    """The small Markdown of ``summary.md`` (headings, paragraphs, tables) as HTML."""
    out: list[str] = []
    rows: list[list[str]] = []

    def flush():
        if rows:
            body = "".join("<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r) + "</tr>" for r in rows
                           if any(c.strip() for c in r))
            out.append(f"<table>{body}</table>")
            rows.clear()

    for line in md.splitlines():
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if not all(set(c) <= set("-: ") for c in cells):
                rows.append(cells)
            continue
        flush()
        if line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            out.append(f"<h{level}>{_inline(line.lstrip('#').strip())}</h{level}>")
        elif line.strip():
            out.append(f"<p>{_inline(line)}</p>")
    flush()
    return "\n".join(out)


def _image(path: Path) -> str:
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    alt = html.escape(Path(path).stem)
    return f'<img alt="{alt}" title="{alt}" src="data:image/png;base64,{data}">'


def write_html(path: str | Path, *, title: str, summary_md: str, sections: list[Section], files: list[str],
               notes: list[str] = ()) -> Path:
    """Write the page to ``path``; plotly.js is embedded when a section has figures."""
    has_figures = any(s.figures for s in sections)
    scripts = ""
    if has_figures:
        from plotly.offline import get_plotlyjs

        scripts = f'<script type="text/javascript">{get_plotlyjs()}</script>'
    parts = []
    count = 0
    for s in sections:
        parts.append(f"<h2>{html.escape(s.title)}</h2>")
        if s.images:
            parts.append('<div class="maps">' + "".join(_image(p) for p in s.images) + "</div>")
        for fig in s.figures:
            count += 1
            parts.append('<div class="view">' + fig.to_html(full_html=False, include_plotlyjs=False,
                                                             div_id=f"view-{count}",
                                                             config={"displaylogo": False}) + "</div>")
    note_html = ("<ul class=\"notes\">" + "".join(f"<li>{html.escape(n)}</li>" for n in notes) + "</ul>"
                 if notes else "")
    page = _PAGE.substitute(title=html.escape(title), scripts=scripts, summary=markdown_to_html(summary_md),
                            notes=note_html, sections="\n".join(parts),
                            files="".join(f"<li><code>{html.escape(f)}</code></li>" for f in files))
    path = Path(path)
    path.write_text(page, encoding="utf-8")
    return path
