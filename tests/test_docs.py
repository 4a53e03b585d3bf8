"""The docs hold together: every relative link and picture in README.md and docs/*.md points
at a file that exists, and the README stays a short front page."""

from __future__ import annotations

import re
from pathlib import Path
from urllib.parse import unquote

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
README_MOST_LINES = 300

FENCE = re.compile(r"^ *(```|~~~).*?^ *\1", re.M | re.S)
INLINE_CODE = re.compile(r"`[^`\n]*`")
LINK = re.compile(r"!?\[[^\]\n]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
# A file of docs/ named anywhere in the text (prose, inline code, code blocks): `docs/tone.png`.
DOCS_FILE = re.compile(r"(?<![\w./-])docs/[\w./-]*\w\.(?:png|gif|mp4|toml|md)\b")
EXTERNAL = ("http://", "https://", "mailto:")


def link_targets(text: str) -> list[str]:
    """The targets of the page's Markdown links and images, outside code."""
    prose = INLINE_CODE.sub("", FENCE.sub("", text))
    return LINK.findall(prose)


def broken_links(page: Path, root: Path = ROOT) -> list[str]:
    """Each relative link or image of `page` whose file is missing (relative to the page's
    folder, a trailing #anchor stripped), and each docs/ file the page names that is missing
    (relative to the repository root)."""
    text = page.read_text(encoding="utf-8")
    missing: dict[Path, str] = {}
    for target in link_targets(text):
        if target.startswith(EXTERNAL) or target.startswith("#"):
            continue
        path = (page.parent / unquote(target.split("#", 1)[0])).resolve()
        if not path.exists():
            missing.setdefault(path, f"{page.name}: the link ({target}) leads nowhere: {path} does not exist")
    for name in sorted(set(DOCS_FILE.findall(text))):
        path = (root / name).resolve()
        if not path.exists():
            missing.setdefault(path, f"{page.name}: names {name}, which does not exist")
    return list(missing.values())


def test_the_pages_are_there():
    names = {page.name for page in PAGES}
    assert {"README.md", "architecture.md", "styles.md", "scenes.md", "accuracy.md"} <= names, names


@pytest.mark.parametrize("page", PAGES, ids=[str(p.relative_to(ROOT)) for p in PAGES])
def test_every_link_and_picture_exists(page):
    broken = broken_links(page)
    assert not broken, "\n".join(broken)


def test_the_readme_is_short():
    lines = (ROOT / "README.md").read_text(encoding="utf-8").count("\n")
    assert lines <= README_MOST_LINES, f"README.md: {lines} lines, at most {README_MOST_LINES}; move detail to docs/"


def test_the_readme_shows_pictures_and_links_every_page():
    targets = {t.split("#", 1)[0] for t in link_targets((ROOT / "README.md").read_text(encoding="utf-8"))}
    assert any(t.endswith((".png", ".gif")) for t in targets), "the README shows no picture"
    for page in PAGES[1:]:
        assert f"docs/{page.name}" in targets, f"the README does not link docs/{page.name}"


def test_the_check_catches_what_it_is_for(tmp_path):
    """A broken link, a broken picture, an anchor on a missing page and a docs/ file named in
    code are reported; external links, anchors, existing files and links inside code are not."""
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "there.png").write_bytes(b"")
    (tmp_path / "other.md").write_text("# Other\n")
    page = tmp_path / "page.md"
    page.write_text(
        "![ok](docs/there.png) [ok](other.md#other) [ok](#here) [ok](https://example.org/x.md)\n"
        "![missing](docs/gone.png) [missing](nowhere.md) [missing anchor page](gone.md#part)\n"
        "`[in code](not_checked.md)` and `vkhatch render docs/absent.toml`\n"
        "```\n[in a block](not_checked_either.md)\n```\n"
    )
    broken = broken_links(page, root=tmp_path)
    assert len(broken) == 4, broken
    for name in ("docs/gone.png", "nowhere.md", "gone.md#part", "docs/absent.toml"):
        assert any(name in line for line in broken), (name, broken)
