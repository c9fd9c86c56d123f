"""A small, strict HTML document builder for the accuracy report.

The report is one self-contained page: inline CSS, no scripts, no external resources (it must open
offline and from a file:// URL), images referenced by relative path next to it. Every piece of text
is escaped; a section is a title, prose paragraphs, figures and tables in the order they are added.
"""

from __future__ import annotations

import html
from dataclasses import dataclass, field
from numbers import Real
from pathlib import PurePosixPath

_STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 2rem auto;
       max-width: 1200px; padding: 0 1rem; color: #1d1d1f; background: #fbfbfb; line-height: 1.45; }
h1 { font-size: 1.8rem; margin-bottom: .2rem; }
h2 { border-bottom: 1px solid #ddd; padding-bottom: .2rem; margin-top: 2.5rem; }
p.lead { color: #555; margin-top: 0; }
figure { margin: 1rem 0; display: inline-block; vertical-align: top; max-width: 100%; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; background: #fff; }
figcaption { font-size: .9rem; color: #555; max-width: 640px; }
table { border-collapse: collapse; margin: 1rem 0; font-size: .88rem; }
th, td { border: 1px solid #ddd; padding: .25rem .55rem; text-align: right; }
th { background: #f0f0f0; }
td.text, th.text { text-align: left; }
tr.best td { background: #eaf6ea; }
code { background: #f0f0f0; padding: 0 .2rem; }
nav a { margin-right: .8rem; }
"""


def _format_cell(value) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, Real):
        value = float(value)
        if value == 0.0:
            return "0"
        if abs(value) >= 1e4 or abs(value) < 1e-3:
            return f"{value:.3e}"
        return f"{value:.4g}"
    return str(value)


@dataclass
class Section:
    """One titled part of the report."""

    title: str
    anchor: str
    parts: list[str] = field(default_factory=list)

    def paragraph(self, text: str) -> Section:
        """Add a paragraph of plain text (escaped)."""
        self.parts.append(f"<p>{html.escape(text)}</p>")
        return self

    def figure(self, relative_path: str, caption: str, width: int | None = None) -> Section:
        """Add an image stored next to the report at ``relative_path`` (POSIX separators)."""
        path = PurePosixPath(relative_path)
        if path.is_absolute() or ".." in path.parts:
            raise ValueError(f"report images must be relative paths inside the report folder: {relative_path}")
        size = f' width="{int(width)}"' if width else ""
        self.parts.append(
            f'<figure><img src="{html.escape(str(path))}" alt="{html.escape(caption)}"{size}>'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>"
        )
        return self

    def table(
        self, columns: list[str], rows: list[list], caption: str = "", highlight: set[int] | None = None
    ) -> Section:
        """Add a table; numbers are formatted to 4 significant digits, text cells left-aligned."""
        highlight = highlight or set()
        head = "".join(
            f'<th class="text">{html.escape(c)}</th>' if i == 0 else f"<th>{html.escape(c)}</th>"
            for i, c in enumerate(columns)
        )
        body = []
        for index, row in enumerate(rows):
            cells = "".join(
                f'<td class="{"" if isinstance(v, Real) else "text"}">{html.escape(_format_cell(v))}</td>' for v in row
            )
            css = ' class="best"' if index in highlight else ""
            body.append(f"<tr{css}>{cells}</tr>")
        caption_html = f"<caption>{html.escape(caption)}</caption>" if caption else ""
        self.parts.append(f"<table>{caption_html}<thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>")
        return self

    def code(self, text: str) -> Section:
        """Add a preformatted block (escaped)."""
        self.parts.append(f"<pre><code>{html.escape(text)}</code></pre>")
        return self


@dataclass
class Document:
    """The whole report page."""

    title: str
    subtitle: str = ""
    sections: list[Section] = field(default_factory=list)

    def section(self, title: str) -> Section:
        """Start a new section and return it."""
        anchor = "".join(ch if ch.isalnum() else "-" for ch in title.lower()).strip("-")
        section = Section(title, anchor)
        self.sections.append(section)
        return section

    def image_paths(self) -> list[str]:
        """Every image path the page references, in order (for checks)."""
        found = []
        for section in self.sections:
            for part in section.parts:
                if part.startswith('<figure><img src="'):
                    found.append(html.unescape(part.split('"')[1]))
        return found

    def render(self) -> str:
        """The page as a string (UTF-8 HTML5)."""
        nav = " ".join(f'<a href="#{s.anchor}">{html.escape(s.title)}</a>' for s in self.sections)
        body = "\n".join(
            f'<section id="{s.anchor}"><h2>{html.escape(s.title)}</h2>\n' + "\n".join(s.parts) + "</section>"
            for s in self.sections
        )
        subtitle = f'<p class="lead">{html.escape(self.subtitle)}</p>' if self.subtitle else ""
        return (
            '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f'<meta name="viewport" content="width=device-width, initial-scale=1">'
            f"<title>{html.escape(self.title)}</title><style>{_STYLE}</style></head>\n<body>"
            f"<h1>{html.escape(self.title)}</h1>{subtitle}<nav>{nav}</nav>\n{body}\n</body></html>\n"
        )
