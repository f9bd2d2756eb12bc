"""The repository documents itself: no file points outside it, and every relative link resolves.

A maintainer has only this repository: the wire formats, the tag, the DiaSpec subset, the map and
the style are in ``docs/``, the test data in ``tests/fixtures/``. So no file of README.md,
docs/, ardrone_gcs/, tests/ or benchmarks/ may name the sibling folder the first build was
written against, and every relative link (``[text](path)``, ``[ref]: path``) and every
backquoted ``*.md`` path in README.md and docs/*.md must name a file of the repository.
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCANNED = ("README.md", "docs", "ardrone_gcs", "tests", "benchmarks")
SKIP_DIRS = {"__pycache__", ".pytest_cache", ".mypy_cache", ".ruff_cache"}
#: built by concatenation so that this file does not match itself
_SIBLING = "sha" + "red"
FORBIDDEN = tuple(s.encode() for s in (
    "../" + _SIBLING, _SIBLING + "/spec", _SIBLING + "/fixtures", _SIBLING + "/ARCHITECTURE"))

_INLINE_LINK = re.compile(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
_REF_LINK = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s+.*)?$", re.MULTILINE)
_MD_PATH = re.compile(r"`([\w./-]+\.md)`")
_EXTERNAL = re.compile(r"^(?:[a-zA-Z][a-zA-Z0-9+.-]*:|//|#)")


def scanned_files(root: Path) -> list[Path]:
    """Every file under the scanned paths of ``root`` (caches left out)."""
    out: list[Path] = []
    for name in SCANNED:
        p = root / name
        if p.is_file():
            out.append(p)
        elif p.is_dir():
            out.extend(f for f in sorted(p.rglob("*"))
                       if f.is_file() and not SKIP_DIRS.intersection(f.relative_to(root).parts)
                       and f.suffix != ".pyc")
    return out


def outside_mentions(root: Path) -> list[str]:
    """``path:line: pattern`` for every mention of the sibling folder in the scanned files."""
    problems = []
    for f in scanned_files(root):
        data = f.read_bytes()
        for pattern in FORBIDDEN:
            start = 0
            while (i := data.find(pattern, start)) >= 0:
                line = data.count(b"\n", 0, i) + 1
                problems.append(f"{f.relative_to(root)}:{line}: {pattern.decode()}")
                start = i + 1
    return problems


def doc_files(root: Path) -> list[Path]:
    """README.md and docs/*.md."""
    return [p for p in [root / "README.md", *sorted((root / "docs").glob("*.md"))] if p.is_file()]


def _targets(text: str) -> list[tuple[int, str, bool]]:
    """(line, target, is_link) of the links and backquoted .md paths of a Markdown text."""
    found = []
    for m in _INLINE_LINK.finditer(text):
        found.append((text.count("\n", 0, m.start()) + 1, m.group(1), True))
    for m in _REF_LINK.finditer(text):
        found.append((text.count("\n", 0, m.start()) + 1, m.group(1), True))
    for m in _MD_PATH.finditer(text):
        found.append((text.count("\n", 0, m.start()) + 1, m.group(1), False))
    return found


def broken_links(root: Path) -> list[str]:
    """``path:line: target`` for every relative link or .md path that names no repository file.

    A link resolves from its file's folder; a backquoted path from the file's folder or from the
    repository root (README and docs name files as ``docs/x.md`` and as ``x.md``).
    """
    problems = []
    top = root.resolve()
    for f in doc_files(root):
        for line, target, is_link in _targets(f.read_text(encoding="utf-8")):
            if _EXTERNAL.match(target):
                continue
            path = target.split("#", 1)[0].split("?", 1)[0]
            if not path:
                continue
            bases = (f.parent,) if is_link else (f.parent, root)
            ok = False
            for base in bases:
                p = (base / path).resolve()
                if (p == top or top in p.parents) and p.exists():
                    ok = True
                    break
            if not ok:
                problems.append(f"{f.relative_to(root)}:{line}: {target}")
    return problems


def test_no_file_points_outside_the_repository() -> None:
    """No scanned file names the sibling folder (its specs, fixtures or map)."""
    assert outside_mentions(ROOT) == []


def test_every_relative_link_resolves() -> None:
    """Every relative link and backquoted .md path in README.md and docs/*.md names a repo file."""
    assert broken_links(ROOT) == []


def test_the_documents_exist() -> None:
    """The in-repository references the code cites are there and are not empty."""
    for name in ("architecture.md", "protocol.md", "tags.md", "diaspec.md", "style.md", "DESIGN.md"):
        assert (ROOT / "docs" / name).stat().st_size > 1000, name
    assert (ROOT / "tests" / "fixtures" / "README.md").is_file()


def _sections(doc: Path) -> set[str]:
    """The section numbers of a Markdown document's headings ("## 3. x", "### 3.6 y", "#### 3.6.1 z")."""
    return set(re.findall(r"^#+ (\d+(?:\.\d+)*)\.? ", doc.read_text(encoding="utf-8"), re.MULTILINE))


def test_every_section_citation_resolves() -> None:
    """A comment's "spec 4.8" names a section of docs/protocol.md, "diaspec.md section 3.4" one of
    docs/diaspec.md (the documents keep their numbers so that these stay true)."""
    protocol, diaspec = _sections(ROOT / "docs" / "protocol.md"), _sections(ROOT / "docs" / "diaspec.md")
    cite = re.compile(r"\bspec (?:section )?(\d+(?:\.\d+)*)(?:-(\d+(?:\.\d+)*))?")
    cite_dia = re.compile(r"diaspec\.md section (\d+(?:\.\d+)*)")
    bad = []
    for f in scanned_files(ROOT):
        if f.suffix not in (".py", ".md"):
            continue
        text = f.read_text(encoding="utf-8", errors="replace")
        for pattern, known in ((cite, protocol), (cite_dia, diaspec)):
            for m in pattern.finditer(text):
                for number in filter(None, m.groups()):
                    if number not in known:
                        bad.append(f"{f.relative_to(ROOT)}:{text.count(chr(10), 0, m.start()) + 1}: {m.group(0)}")
    assert bad == []


def test_the_checks_find_what_they_look_for(tmp_path: Path) -> None:
    """A planted mention and a broken link are reported with their file and line."""
    (tmp_path / "docs").mkdir()
    (tmp_path / "tests").mkdir()
    (tmp_path / "docs" / "a.md").write_text("# A\n\nsee [b](b.md), [c](c.md#top) and `d.md`\n",
                                            encoding="utf-8")
    (tmp_path / "docs" / "b.md").write_text("[up](../README.md) [web](https://example.org/x.md)\n",
                                            encoding="utf-8")
    (tmp_path / "README.md").write_text("[a](docs/a.md) `docs/b.md` [out](../elsewhere.md)\n",
                                        encoding="utf-8")
    (tmp_path / "tests" / "t.py").write_text('"""x"""\n# spec: ' + "../" + _SIBLING + "/x\n",
                                             encoding="utf-8")
    assert broken_links(tmp_path) == ["README.md:1: ../elsewhere.md", "docs/a.md:3: c.md#top",
                                      "docs/a.md:3: d.md"]
    assert outside_mentions(tmp_path) == ["tests/t.py:2: ../" + _SIBLING]
