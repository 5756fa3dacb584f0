"""The documents of the repository: every link resolves to a file of it, and the README is a front door."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
FENCE = re.compile(r"```.*?```", re.S)


def documents() -> list[Path]:
    """README.md and every Markdown page under docs/ (the generated result pages included)."""
    return [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def relative_links(text: str) -> list[str]:
    """The targets of the Markdown links and images outside code blocks that point into the repository."""
    targets = LINK.findall(FENCE.sub("", text))
    return [t for t in targets if not re.match(r"^[a-z][a-z0-9+.-]*:", t) and not t.startswith("#")]


def test_relative_links_finds_links_and_images_but_not_urls_anchors_or_code():
    text = "[a](x.md) ![b](img/p.png) [c](https://e.org) [d](#top) [e](y.md#part)\n```\n[f](code.md)\n```"
    assert relative_links(text) == ["x.md", "img/p.png", "y.md#part"]


def test_every_link_in_the_readme_and_docs_resolves_to_a_file_of_the_repository():
    broken = []
    for page in documents():
        for target in relative_links(page.read_text(encoding="utf-8")):
            path = (page.parent / target.split("#", 1)[0]).resolve()
            if not path.exists() or ROOT not in path.parents:
                broken.append(f"{page.relative_to(ROOT)}: {target}")
    assert broken == []


def test_the_readme_is_a_front_door_with_the_two_commands_on_its_first_screen():
    lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 300
    first = "\n".join(lines[:40])
    assert ".venv/bin/pip install -e '.[test]' && .venv/bin/icreate study" in first
    assert ".venv/bin/python -m pytest" in first


def test_no_file_of_the_project_cites_a_document_outside_the_repository():
    """Code, tests, data files and pages cite only what a user of the repository has."""
    outside = re.compile(r"\.\./shared|/work/shared|DESIGN\.md|reference-facts\.md|oracles\.md")
    bare_instruments = re.compile(r"(?<![/\w])instruments\.md")  # outside docs/, the page is docs/instruments.md
    suffixes = {".py", ".toml", ".md", ".cfg", ".txt", ".json"}
    skip = {".git", ".venv", "build", "icreate.egg-info"}
    found = []
    for path in ROOT.rglob("*"):
        if path.suffix not in suffixes or not path.is_file() or skip & set(path.relative_to(ROOT).parts):
            continue
        if path == Path(__file__).resolve():
            continue
        for number, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
            in_docs = path.parent == ROOT / "docs"
            if outside.search(line) or (not in_docs and bare_instruments.search(line)):
                found.append(f"{path.relative_to(ROOT)}:{number}")
    assert found == []
