"""Every relative link of the documentation resolves, and the README stays short.

The README is the first screens a reader sees; the rest lives in pages under
docs/ that link to each other, to figures and to bench results. Moving text
between pages breaks links silently (a path that was right from the root is
wrong from docs/), so each relative link target of every Markdown file in the
repository root and in docs/ must exist relative to that file.
"""

from __future__ import annotations

import re
from pathlib import Path
from urllib.parse import unquote

import pytest
from rosproc import REPO

README_MAX_LINES = 250

FENCE = re.compile(r"^(```|~~~).*?^\1", re.MULTILINE | re.DOTALL)
CODE_SPAN = re.compile(r"(`+)(?:(?!\1).)+?\1", re.DOTALL)
# [text](target) and ![alt](target), with an optional "title"; the text may span lines
INLINE = re.compile(r"!?\[(?:[^\[\]]|\[[^\[\]]*\])*\]\(\s*(<[^>]*>|[^\s)]+)(?:\s+\"[^\"]*\")?\s*\)")
REFERENCE = re.compile(r"^ {0,3}\[[^\]]+\]:\s*(<[^>]*>|\S+)", re.MULTILINE)
EXTERNAL = re.compile(r"^(?:[a-z][a-z0-9+.-]*:|//)", re.IGNORECASE)  # http:, https:, mailto:, ...


def markdown_files() -> list[Path]:
    return sorted([*REPO.glob("*.md"), *(REPO / "docs").rglob("*.md")])


def link_targets(text: str) -> list[str]:
    """The link and image targets of a Markdown text, code blocks and code spans left out."""
    prose = CODE_SPAN.sub("", FENCE.sub("", text))
    targets = [m.group(1) for m in INLINE.finditer(prose)] + [m.group(1) for m in REFERENCE.finditer(prose)]
    return [t[1:-1] if t.startswith("<") and t.endswith(">") else t for t in targets]


def relative_path(target: str) -> str | None:
    """The file part of a relative link; None for external and pure #anchor links."""
    if EXTERNAL.match(target) or target.startswith("#"):
        return None
    return unquote(target.split("#", 1)[0])


def test_the_link_parser_sees_links_and_skips_what_is_no_file() -> None:
    text = (
        'See [a](docs/a.md#part), ![fig](figures/x.png "title") and [b\nc](<b c.md>).\n'
        "[web](https://example.org) [mail](mailto:x@example.org) [here](#here) `[code](no.md)`\n"
        "```\n[block](no.md)\n```\n[ref]: ../bench/results\n"
    )
    targets = link_targets(text)
    assert targets == ["docs/a.md#part", "figures/x.png", "b c.md", "https://example.org",
                       "mailto:x@example.org", "#here", "../bench/results"]
    assert [relative_path(t) for t in targets] == ["docs/a.md", "figures/x.png", "b c.md", None, None, None,
                                                   "../bench/results"]


@pytest.mark.parametrize("page", markdown_files(), ids=lambda p: str(p.relative_to(REPO)))
def test_every_relative_link_resolves(page: Path) -> None:
    paths = [p for p in map(relative_path, link_targets(page.read_text(encoding="utf-8"))) if p]
    broken = [p for p in paths if not (page.parent / p).exists()]
    assert not broken, f"{page.relative_to(REPO)}: links to missing files: {broken}"


def test_every_docs_page_is_on_the_readme_map() -> None:
    readme = REPO / "README.md"
    linked = {(readme.parent / p).resolve() for p in map(relative_path, link_targets(readme.read_text())) if p}
    pages = sorted((REPO / "docs").glob("*.md"))
    assert pages, "docs/ holds the documentation pages"
    assert [p.name for p in pages if p.resolve() not in linked] == []


def test_readme_is_at_most_250_lines() -> None:
    lines = (REPO / "README.md").read_text(encoding="utf-8").count("\n")
    assert lines <= README_MAX_LINES, f"README.md has {lines} lines; move detail into a page under docs/"
