"""The built documentation site in a headless browser (`make test-docs`): every page renders and every
internal link and image resolves.

Usage: ``python tests/docs/check_site.py target/site``. Each page of the site (mkdocs' pages, and the
rustdoc index pages they link to) is loaded from disk by Chromium, which runs its scripts, and the DOM
it ends with is read: the page must have its title heading and Material's navigation, and every
``href``/``src`` inside the site must name a file that exists, an ``#anchor`` an element id of its
target page. Links out of the site (the repository, the paper) are not followed.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urldefrag, urlsplit

BROWSER = next((b for b in ("chromium", "chromium-browser", "google-chrome") if shutil.which(b)), None)


class Page(HTMLParser):
    """The links, ids and headings of one HTML document."""

    def __init__(self) -> None:
        super().__init__()
        self.links: list[str] = []
        self.ids: set[str] = set()
        self.tags: dict[str, int] = {}
        self.classes: set[str] = set()

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags[tag] = self.tags.get(tag, 0) + 1
        values = dict(attrs)
        if values.get("id"):
            self.ids.add(values["id"])
        if values.get("name"):
            self.ids.add(values["name"])
        self.classes.update((values.get("class") or "").split())
        for key in ("href", "src"):
            if values.get(key) and not (tag == "link" and key == "href" and values.get("rel") == "canonical"):
                self.links.append(values[key])


def parse(html: str) -> Page:
    page = Page()
    page.feed(html)
    return page


def render(path: Path) -> str:
    """The DOM of ``path`` after Chromium has loaded it and run its scripts."""
    args = [BROWSER, "--headless", "--no-sandbox", "--disable-gpu", "--virtual-time-budget=3000", "--dump-dom", path.as_uri()]
    return subprocess.run(args, capture_output=True, text=True, timeout=120, check=True).stdout


def target_of(page: Path, link: str, site: Path) -> tuple[Path, str] | None:
    """The file a link inside the site names and its fragment; None for a link out of the site."""
    parts = urlsplit(link)
    if parts.scheme or parts.netloc or link.startswith(("mailto:", "javascript:", "data:")):
        return None
    url, fragment = urldefrag(unquote(link))
    target = (page.parent / url).resolve() if url else page
    if target.is_dir():
        target = target / "index.html"
    return target, fragment


def main() -> int:
    site = Path(sys.argv[1]).resolve()
    if BROWSER is None:
        print("no headless browser: apt-get install chromium")
        return 1
    pages = sorted(p for p in site.rglob("*.html") if p.relative_to(site).parts[0] != "rust" and p.name != "404.html")
    pages += [site / "rust/trajscale/index.html", site / "rust/trajscale_scenario/index.html"]
    passed, failed = 0, []
    ids: dict[Path, set[str]] = {}
    for page in pages:
        if not page.is_file():
            failed.append(f"{page.relative_to(site)}: missing")
            continue
        dom = parse(render(page))
        rustdoc = "rust" in page.relative_to(site).parts[:1]
        rendered = dom.tags.get("h1", 0) >= 1 and (rustdoc or {"md-content", "md-nav"} <= dom.classes)
        problems = [] if rendered else ["did not render (no title heading or navigation)"]
        for link in dom.links if not rustdoc else []:
            found = target_of(page, link, site)
            if found is None:
                continue
            target, fragment = found
            if site not in target.parents or not target.is_file():
                problems.append(f"broken link {link}")
            elif fragment and target.suffix == ".html":
                if target not in ids:
                    ids[target] = dom.ids if target == page else parse(target.read_text(encoding="utf-8")).ids
                if fragment not in ids[target]:
                    problems.append(f"broken anchor {link}")
        name = page.relative_to(site)
        print(f"{'ok  ' if not problems else 'FAIL'} {name}" + "".join(f"\n       {p}" for p in problems), flush=True)
        if problems:
            failed.append(str(name))
        else:
            passed += 1
    print(f"docs site: {passed} passed, {len(failed)} failed")
    return 1 if failed or passed == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
