"""mkdocs hook: the site's home page is README.md, with its links made site-relative.

README.md links into ``docs/`` from the repository's root; the site's pages live in
``docs/`` itself. So the home page (``docs/index.md``, a placeholder) is replaced by
the README with ``docs/`` dropped from its links and images, and ``CHANGELOG.md``
pointed at the site's changelog page: one source for both.
"""

from __future__ import annotations

import re
from pathlib import Path

_LINK = re.compile(r"\]\((docs/|CHANGELOG\.md)")


def _site_link(match: re.Match) -> str:
    return "](" + ("changelog.md" if match.group(1) == "CHANGELOG.md" else "")


def on_page_markdown(markdown, page, config, files):
    if page.file.src_uri != "index.md":
        return markdown
    readme = Path(config["config_file_path"]).parent / "README.md"
    return _LINK.sub(_site_link, readme.read_text(encoding="utf-8"))
