"""Every file the code, tests and docs cite exists in the repository; nothing cites the old spec folder."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
#: A repository path written in prose or a comment: docs/…md, benchmarks/….py, crates/…, python/…, tests/…, examples/…
CITED = re.compile(r"(?<![\w/.-])((?:docs|benchmarks|crates|python|tests|examples)/[\w./-]+\.(?:md|py|rs|toml|hpp|h|cpp|c|png))(?!\w)")
TEXT_SUFFIXES = {".md", ".py", ".rs", ".toml", ".h", ".hpp", ".c", ".cpp", ".pyi", ".txt", ".cmake"}


def tracked_text_files() -> list[Path]:
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    return [ROOT / f for f in out.splitlines() if Path(f).suffix in TEXT_SUFFIXES and (ROOT / f).is_file()]


def resolves(citing: Path, cited: str) -> bool:
    """A citation is relative to the repository root or to a folder above the citing file (a crate's own README)."""
    return any((folder / cited).exists() for folder in [citing.parent, *citing.parent.parents] if ROOT in [folder, *folder.parents])


def test_no_reference_to_files_outside_the_repository():
    offenders = [
        f"{path.relative_to(ROOT)}:{n}"
        for path in tracked_text_files()
        if path.name != Path(__file__).name
        for n, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1)
        if re.search(r"\bspec/|\bSTYLE\.md|\.\./shared", line)
    ]
    assert offenders == []


def test_every_cited_repository_file_exists():
    missing = sorted(
        f"{path.relative_to(ROOT)} cites {cited}"
        for path in tracked_text_files()
        for cited in CITED.findall(path.read_text(encoding="utf-8", errors="replace"))
        if not resolves(path, cited)
    )
    assert missing == []
