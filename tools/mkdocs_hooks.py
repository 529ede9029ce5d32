"""mkdocs hooks (mkdocs.yml): the README is the site's home page, and a link to a repository file
that is not a page of the site (a source file, an example, a script) becomes a link to that file in the repository."""

from __future__ import annotations

import os
import posixpath
import re
from pathlib import Path

from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
#: A relative link target in Markdown (`](target)`) or HTML (`src="target"`, `href="target"`).
LINK = re.compile(r"(?P<lead>\]\(|(?:src|href)=\")(?P<target>(?![a-z]+:|#|/)[^)\"#\s]+)")


def on_files(files, config):
    """Adds README.md as index.md."""
    files.append(File.generated(config, "index.md", abs_src_path=str(ROOT / "README.md")))
    return files


def on_page_markdown(markdown, page, config, files):
    """Rewrites each relative link from where the page's source sits in the repository (the README
    at the root, the others in docs/) to where it sits in the site."""
    source = ROOT / "README.md" if page.file.src_uri == "index.md" else DOCS / page.file.src_uri
    site_folder = (DOCS / page.file.src_uri).parent
    repository = config["repo_url"].rstrip("/")

    def rewrite(match: re.Match) -> str:
        target = Path(os.path.normpath(source.parent / match["target"]))
        if not target.exists() or ROOT not in target.parents:
            return match[0]  # mkdocs reports it (strict: an error)
        page_file = files.get_file_from_path(target.relative_to(DOCS).as_posix()) if DOCS in target.parents else None
        if page_file is not None and not page_file.inclusion.is_excluded():
            return match["lead"] + posixpath.relpath(target.as_posix(), site_folder.as_posix())
        kind = "tree" if target.is_dir() else "blob"
        return f"{match['lead']}{repository}/{kind}/main/{target.relative_to(ROOT).as_posix()}"

    return LINK.sub(rewrite, markdown)
