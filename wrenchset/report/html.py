"""A self-contained HTML page: everything embedded, nothing fetched.

Images are embedded as base64 ``data:`` URIs, so the file opens offline,
from a mail attachment, in any browser.  plotly's JavaScript (4.8 MB) is
embedded once, gzip-compressed (about 1.9 MB in base64), and unpacked by the
browser's own ``DecompressionStream`` (Chrome 80, Firefox 113, Safari 16.4
and later) before the interactive views are drawn from their embedded JSON;
a browser without it shows a note in place of each view, and the images.
"""

from __future__ import annotations

import base64
import gzip
import html
import logging
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from string import Template

from .._files import write_text
from .._optional import require

__all__ = ["Section", "write_html", "page_html", "sections_html", "markdown_to_html", "packed_plotlyjs"]

log = logging.getLogger(__name__)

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
$loader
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


#: Unpacks plotly.js, runs it, then draws every view from its JSON.
_LOADER = """<script>
(async () => {
  const views = Array.from(document.querySelectorAll('script.wrenchset-figure'));
  const say = (text) => views.forEach(v => { v.parentElement.querySelector('.view-note').textContent = text; });
  if (typeof DecompressionStream === 'undefined') {
    say('This browser cannot unpack the embedded 3-D viewer (it needs DecompressionStream: Chrome 80, '
        + 'Firefox 113, Safari 16.4 or newer). The maps above are complete.');
    return;
  }
  const packed = Uint8Array.from(atob(document.getElementById('plotly-gzip').textContent.trim()),
                                 c => c.charCodeAt(0));
  const stream = new Blob([packed]).stream().pipeThrough(new DecompressionStream('gzip'));
  const code = document.createElement('script');
  code.textContent = await new Response(stream).text();
  document.head.appendChild(code);
  for (const v of views) {
    const spec = JSON.parse(v.textContent);
    const div = document.getElementById(v.dataset.view);
    v.parentElement.querySelector('.view-note').remove();
    await Plotly.newPlot(div, spec.data, spec.layout, {displaylogo: false, responsive: true});
  }
})();
</script>"""


def packed_plotlyjs(cache: str | Path | None = None) -> str:
    """plotly.js, gzip-compressed (reproducibly: no time stamp) and base64-encoded.

    Parameters
    ----------
    cache
        A folder where the packed text is kept, in a file named by plotly's
        version and the size of its ``plotly.min.js``, and read back by
        later calls, so that plotly.js is compressed once per version of
        plotly.  A folder that cannot be written only costs the packing each
        time.
    """
    plotly = require("plotly", "report", "the report's interactive views")

    name = None
    if cache is not None:
        source = Path(str(plotly.__file__)).parent / "package_data" / "plotly.min.js"
        try:
            name = Path(cache) / f"plotly-{plotly.__version__}-{source.stat().st_size}.js.gz.b64"
            return name.read_text(encoding="ascii")
        except (OSError, UnicodeDecodeError):
            pass
    from plotly.offline import get_plotlyjs

    packed = base64.b64encode(gzip.compress(get_plotlyjs().encode("utf-8"), compresslevel=9, mtime=0)).decode("ascii")
    if name is not None:
        try:
            write_text(name, packed)
        except OSError as exc:
            log.debug("cannot keep the packed plotly.js in %s: %s", name, exc)
    return packed


def _figure(fig, div_id: str) -> str:
    """A view's div and its figure as JSON ("</" escaped so that it cannot close the script)."""
    spec = fig.to_json().replace("</", "<\\/")
    height = fig.layout.height or 450
    return (f'<div class="view"><p class="view-note">Drawing the 3-D view...</p>'
            f'<div id="{div_id}" style="height:{height}px"></div>'
            f'<script type="application/json" class="wrenchset-figure" data-view="{div_id}">{spec}</script></div>')


def sections_html(sections: list[Section]) -> str:
    """The sections of the page as HTML: images embedded, each figure as its JSON view."""
    parts = []
    count = 0
    for s in sections:
        parts.append(f"<h2>{html.escape(s.title)}</h2>")
        if s.images:
            parts.append('<div class="maps">' + "".join(_image(p) for p in s.images) + "</div>")
        for fig in s.figures:
            count += 1
            parts.append(_figure(fig, f"view-{count}"))
    return "\n".join(parts)


def page_html(*, title: str, summary_md: str, body: str, files: list[str], notes: Sequence[str] = (),
              plotlyjs: str | None = None) -> str:
    """The whole page around sections already made (:func:`sections_html`).

    ``plotlyjs`` is :func:`packed_plotlyjs`, given when the sections hold
    figures, None when they do not.
    """
    scripts = loader = ""
    if plotlyjs is not None:
        scripts = f'<script id="plotly-gzip" type="application/octet-stream">{plotlyjs}</script>'
        loader = _LOADER
    note_html = ("<ul class=\"notes\">" + "".join(f"<li>{html.escape(n)}</li>" for n in notes) + "</ul>"
                 if notes else "")
    return _PAGE.substitute(title=html.escape(title), scripts=scripts, summary=markdown_to_html(summary_md),
                            notes=note_html, sections=body, loader=loader,
                            files="".join(f"<li><code>{html.escape(f)}</code></li>" for f in files))


def write_html(path: str | Path, *, title: str, summary_md: str, sections: list[Section], files: list[str],
               notes: Sequence[str] = ()) -> Path:
    """Write the page to ``path`` atomically; plotly.js is embedded (compressed) when a section has figures."""
    plotlyjs = packed_plotlyjs() if any(s.figures for s in sections) else None
    page = page_html(title=title, summary_md=summary_md, body=sections_html(sections), files=files, notes=notes,
                     plotlyjs=plotlyjs)
    return write_text(path, page)
