"""The tree's references to its own docs: each `docs/NAME.md#anchor` (or, inside docs/, a
`NAME.md#anchor` link) names a heading of that page, and nothing cites a section by its number
or an issue by its number: headings are cited by their anchors, things by what they are.
Sections of outside specifications ("glTF 2.0 §3.6.2.3") are theirs to number."""

import pathlib
import re
import subprocess

ROOT = pathlib.Path(__file__).resolve().parents[1]
TEXT = {".rs", ".py", ".md", ".wgsl", ".toml", ".pyi", ".txt", ".sh"}
REFERENCE = re.compile(r"(?:docs/)?([a-z_]+\.md)#([A-Za-z0-9_\-]+)")
NUMBERED = re.compile(r"(?<!glTF 2\.0 )§\s*\d|\bissue \d+|\bhardening §", re.IGNORECASE)


def tracked_text() -> list[pathlib.Path]:
    listed = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    return [ROOT / name for name in listed if pathlib.Path(name).suffix in TEXT and (ROOT / name).is_file()]


def anchor(heading: str) -> str:
    """GitHub's anchor of a Markdown heading: lower case, punctuation dropped, spaces as hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def anchors(page: pathlib.Path) -> set[str]:
    return {anchor(line.lstrip("#")) for line in page.read_text().splitlines() if re.match(r"#{1,6} ", line)}


def test_every_reference_to_a_docs_heading_resolves():
    pages = {page.name: anchors(page) for page in (ROOT / "docs").glob("*.md")}
    pages["README.md"] = anchors(ROOT / "README.md")
    broken = []
    for path in tracked_text():
        if path == pathlib.Path(__file__):
            continue
        for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            for page, heading in REFERENCE.findall(line):
                if page in pages and heading not in pages[page]:
                    broken.append(f"{path.relative_to(ROOT)}:{number}: {page}#{heading}")
    assert broken == []


def test_nothing_cites_a_numbered_section_or_an_issue():
    found = [f"{path.relative_to(ROOT)}:{number}: {line.strip()[:100]}"
             for path in tracked_text() if path != pathlib.Path(__file__)
             for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1) if NUMBERED.search(line)]
    assert found == []


def test_the_anchor_rule_is_githubs():
    assert anchor("Sphere & Output") == "sphere--output"
    assert anchor("Matcap pixel and normal") == "matcap-pixel-and-normal"
    assert anchor("The GPU path against the CPU's") == "the-gpu-path-against-the-cpus"
