"""The front door and the site's pages: short, linked, in the nav, no issue numbers."""

from __future__ import annotations

import re
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"


def _nav_files(nav) -> set[str]:
    if isinstance(nav, str):
        return {nav}
    if isinstance(nav, list):
        return set().union(*(_nav_files(item) for item in nav))
    if isinstance(nav, dict):
        return set().union(*(_nav_files(v) for v in nav.values()))
    return set()


def test_the_readme_is_at_most_200_lines():
    lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 200, f"README.md has {len(lines)} lines"


def test_every_page_of_docs_is_in_the_site_nav_and_every_nav_entry_exists():
    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text(encoding="utf-8"))
    nav = _nav_files(config["nav"])
    pages = {p.relative_to(DOCS).as_posix() for p in DOCS.rglob("*.md")}
    pages -= {p for p in pages if p.startswith("_")}
    assert pages <= nav, f"pages missing from the nav: {sorted(pages - nav)}"
    missing = [f for f in nav if not (DOCS / f).is_file()]
    assert not missing, f"nav entries without a file: {missing}"


def test_the_readme_links_point_at_files_that_exist():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    targets = re.findall(r"\]\(([^)#\s]+)\)", text)
    assert targets, "no links found"
    missing = [t for t in targets if not (ROOT / t).exists()]
    assert not missing, f"README links to missing files: {missing}"


def test_no_issue_numbers_in_code_docs_or_comments():
    pattern = re.compile(r"\bissues? ?#?[0-9]+", re.IGNORECASE)
    roots = ["src", "workflow", "config", "scripts", "docs", "profiles"]
    files = [ROOT / "README.md", ROOT / "CHANGELOG.md", ROOT / "Snakefile"]
    for r in roots:
        files += [p for p in (ROOT / r).rglob("*") if p.is_file()]
    suffixes = {".py", ".md", ".yaml", ".yml", ".smk", ".rst", ""}
    hits = []
    for f in files:
        generated = "__pycache__" in f.parts or any(
            part.endswith(".egg-info") for part in f.parts
        )
        if f.suffix not in suffixes or generated:
            continue
        for i, line in enumerate(f.read_text(encoding="utf-8").splitlines(), 1):
            if pattern.search(line):
                hits.append(f"{f.relative_to(ROOT)}:{i}: {line.strip()}")
    assert not hits, "\n".join(hits)
