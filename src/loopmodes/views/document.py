"""A tiny two-format document: blocks (headings, paragraphs, tables, images, ...)
rendered both as Markdown (images as relative links) and as self-contained HTML (images
inlined as data URIs, no script, no external URL). `loopmodes.views.report` writes its
report with it.
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Callable
from pathlib import Path


class Document:
    """Blocks rendered both as Markdown (relative links) and HTML (images inlined).

    Parameters
    ----------
    folder : pathlib.Path
        Where the Markdown file goes: its image links are relative to it.
    """

    def __init__(self, folder: Path):
        self.folder = folder
        self.blocks: list[tuple[str, tuple]] = []

    def heading(self, level: int, text: str) -> None:
        self.blocks.append(("heading", (level, text)))

    def paragraph(self, text: str) -> None:
        self.blocks.append(("paragraph", (text,)))

    def notice(self, text: str) -> None:
        self.blocks.append(("notice", (text,)))

    def link(self, text: str, target: str) -> None:
        self.blocks.append(("link", (text, target)))

    def table(self, rows: list[list[str]]) -> None:
        self.blocks.append(("table", (rows,)))

    def bullets(self, items: list[str]) -> None:
        self.blocks.append(("bullets", (items,)))

    def image(self, path: Path, caption: str) -> None:
        self.blocks.append(("image", (path, caption)))

    def preformatted(self, text: str) -> None:
        self.blocks.append(("pre", (text,)))

    def markdown(self) -> str:
        """The document as Markdown: images linked relative to ``folder``."""
        out = []
        for kind, args in self.blocks:
            if kind == "image":
                out.append(self._markdown_image(*args))
            else:
                out.append(_MARKDOWN[kind](*args))
        return "\n\n".join(out) + "\n"

    def _markdown_image(self, path: Path, caption: str) -> str:
        rel = path.relative_to(self.folder).as_posix()
        return f"![{caption}]({rel})\n\n*{caption}*"

    def html(self, title: str) -> str:
        """The document as one self-contained HTML page with the given title."""
        body = [_HTML[kind](*args) for kind, args in self.blocks]
        e = html.escape
        return (
            '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
            '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
            f'<link rel="icon" href="data:,">\n<title>{e(title)}</title>\n'
            f"<style>{_CSS}</style>\n</head>\n<body>\n<main>\n"
            + "\n".join(body)
            + "\n</main>\n</body>\n</html>\n"
        )


def _markdown_table(rows: list[list[str]]) -> str:
    """A Markdown table, the first row its header (``|`` in a cell escaped)."""
    rows = [[c.replace("|", "\\|") for c in r] for r in rows]
    lines = ["| " + " | ".join(rows[0]) + " |", "|" + "---|" * len(rows[0])]
    lines += ["| " + " | ".join(r) + " |" for r in rows[1:]]
    return "\n".join(lines)


_MARKDOWN: dict[str, Callable[..., str]] = {
    "heading": lambda level, text: "#" * level + " " + text,
    "paragraph": lambda text: text,
    "notice": lambda text: f"> **{text}**",
    "link": lambda text, target: f"[{text}]({target})",
    "table": _markdown_table,
    "bullets": lambda items: "\n".join(f"- {item}" for item in items),
    "pre": lambda text: "```\n" + text + "\n```",
}
"""Markdown of each kind of block but images (which need the document's folder)."""


def _html_table(rows: list[list[str]]) -> str:
    """An HTML table, the first row its header (``**bold**`` in a cell shown bold)."""
    e = html.escape
    head = "".join(f"<th>{e(c)}</th>" for c in rows[0])
    body = "".join(
        "<tr>" + "".join(f"<td>{_bold(e(c))}</td>" for c in r) + "</tr>" for r in rows[1:]
    )
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _html_image(path: Path, caption: str) -> str:
    """A figure with the image inlined and its caption."""
    e = html.escape
    return (
        f'<figure><img src="{_data_uri(path)}" alt="{e(caption)}">'
        f"<figcaption>{e(caption)}</figcaption></figure>"
    )


_HTML: dict[str, Callable[..., str]] = {
    "heading": lambda level, text: f"<h{level}>{html.escape(text)}</h{level}>",
    "paragraph": lambda text: f"<p>{_code(html.escape(text))}</p>",
    "notice": lambda text: f'<p class="notice">{html.escape(text)}</p>',
    "link": lambda text, target: (
        f'<p class="viewer"><a href="{html.escape(target)}">{html.escape(text)}</a></p>'
    ),
    "table": _html_table,
    "bullets": lambda items: (
        "<ul>" + "".join(f"<li>{html.escape(i)}</li>" for i in items) + "</ul>"
    ),
    "image": _html_image,
    "pre": lambda text: f"<pre>{html.escape(text)}</pre>",
}
"""HTML of each kind of block."""


_CSS = """
body { margin: 0; background: #f6f6f4; color: #222;
  font: 15px/1.5 "DejaVu Sans", "Segoe UI", Helvetica, Arial, sans-serif; }
main { max-width: 980px; margin: 0 auto; padding: 18px 24px 60px; background: #fff; }
h1 { font-size: 24px; } h2 { font-size: 19px; margin-top: 34px; border-bottom: 1px solid #ddd; }
h3 { font-size: 16px; margin-top: 22px; }
table { border-collapse: collapse; margin: 10px 0; font-size: 13.5px; }
th, td { border: 1px solid #d6d6d6; padding: 3px 8px; text-align: left; }
th { background: #f0f0ee; }
figure { margin: 14px 0; } figure img { max-width: min(100%, 760px); border: 1px solid #e4e4e4; }
figcaption { color: #555; font-size: 13px; }
.notice { border-left: 5px solid #c0392b; background: #fbeeee; color: #7a1d14; padding: 6px 10px; }
.viewer a { font-weight: bold; }
code { background: #f2f2f2; padding: 0 3px; }
pre { background: #f6f6f6; padding: 8px; overflow-x: auto; font-size: 12.5px; }
"""


def _code(escaped: str) -> str:
    parts = escaped.split("`")
    return "".join(f"<code>{p}</code>" if k % 2 else _bold(p) for k, p in enumerate(parts))


def _bold(escaped: str) -> str:
    """Markdown's ``**text**`` as <strong> (the HTML shows what the Markdown means)."""
    return re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", escaped)


def _data_uri(path: Path) -> str:
    kind = {".png": "image/png", ".gif": "image/gif", ".svg": "image/svg+xml"}[path.suffix]
    return f"data:{kind};base64," + base64.b64encode(path.read_bytes()).decode("ascii")
