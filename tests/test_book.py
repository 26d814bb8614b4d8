"""The book in a real browser: built from the committed notebooks and docs/ (``tools/build_book.py``),
every page opened in headless Chromium (Debian's ``chromium`` and ``chromium-driver``, through
Selenium). Each page loads without a console error, every image on it decodes to a non-zero size and
has alt text, and every internal link resolves; a page exists per notebook; the landing page shows
the verdict table as a table with README's rows; the animations reach the site whole.

    make browser-test     # this file alone (it builds the book first)
"""
from __future__ import annotations

import importlib.util
import re
import shutil
import struct
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM, DRIVER = shutil.which("chromium"), shutil.which("chromedriver")
INSTALL = "apt-get install chromium chromium-driver (Debian's; .ci/run installs them)"


def load_builder():
    spec = importlib.util.spec_from_file_location("build_book", ROOT / "tools" / "build_book.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def book(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("book") / "html"
    load_builder().build(out)
    return out


@pytest.fixture(scope="module")
def browser():
    assert CHROMIUM and DRIVER, f"the browser test needs Chromium and its driver: {INSTALL}"
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1400,1000"):
        options.add_argument(arg)
    options.binary_location = CHROMIUM
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(DRIVER), options=options)
    driver.set_page_load_timeout(60)
    yield driver
    driver.quit()


def pages(book: Path) -> list[Path]:
    return sorted(p for p in book.rglob("*.html") if "_static" not in p.parts and "_sources" not in p.parts)


# what the browser reports of a loaded page: its images and its links
PAGE_STATE = """
return {
  images: Array.from(document.images).map(i => ({src: i.currentSrc || i.src, complete: i.complete,
                                                   width: i.naturalWidth, height: i.naturalHeight, alt: i.alt})),
  links: Array.from(document.querySelectorAll('a[href]')).map(a => a.getAttribute('href')),
  ids: Array.from(document.querySelectorAll('[id]')).map(e => e.id),
};
"""


def local_target(page: Path, href: str) -> tuple[Path, str] | None:
    """The file and fragment an internal link points to (None: an external link or a script)."""
    parts = urlsplit(href)
    if parts.scheme in ("http", "https", "mailto", "javascript") or parts.netloc:
        return None
    target = page if not parts.path else (page.parent / unquote(parts.path)).resolve()
    return target, unquote(parts.fragment)


def page_problems(browser, book: Path, page: Path) -> list[str]:
    """What is wrong with one page as Chromium shows it: console errors, images that did not decode
    or have no alt text, internal links to a missing file or anchor."""
    browser.get_log("browser")  # what earlier pages logged is theirs
    browser.get(page.as_uri())
    state = browser.execute_script(PAGE_STATE)
    name = page.relative_to(book).as_posix()
    problems = [f"{name}: console error: {e['message']}" for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    for img in state["images"]:
        if not (img["complete"] and img["width"] > 0 and img["height"] > 0):
            problems.append(f"{name}: image did not decode: {img['src']}")
        if not img["alt"] or img["alt"].endswith(".png"):
            problems.append(f"{name}: image without alt text: {img['src']}")
    ids = set(state["ids"])
    for href in state["links"]:
        target = local_target(page, href)
        if target is None:
            continue
        path, fragment = target
        if not path.is_file():
            problems.append(f"{name}: link to a missing file: {href}")
        elif fragment and path == page and fragment not in ids:
            problems.append(f"{name}: link to a missing anchor: {href}")
    return problems


def test_every_page_loads_clean_with_its_images_decoded_and_its_links_resolving(book, browser):
    found = pages(book)
    assert len(found) >= 20, f"the book has only {len(found)} pages"
    problems = [p for page in found for p in page_problems(browser, book, page)]
    assert not problems, "\n".join(problems[:40])


def test_the_page_check_sees_a_broken_image_a_dead_link_and_a_script_error(book, browser, tmp_path):
    broken = tmp_path / "html"
    shutil.copytree(book, broken)
    page = broken / "notebooks" / "03_walker2d.html"
    html = page.read_text()
    image = re.search(r'src="(\.\./_images/[0-9a-f]+\.png)"', html).group(1)
    (page.parent / image).resolve().unlink()
    html = html.replace("</body>", '<a href="nowhere.html">x</a><script>throw new Error("planted")</script></body>')
    page.write_text(html)
    found = "\n".join(page_problems(browser, broken, page))
    assert f"image did not decode: {(page.parent / image).resolve().as_uri()}" in found
    assert f"link to a missing file: {image}" not in found  # an image is not a link
    assert "link to a missing file: nowhere.html" in found
    assert "console error" in found and "planted" in found


def test_a_page_per_notebook_titled_with_the_papers_numbers(book):
    notebooks = sorted(p.stem for p in (ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    built = {p.stem for p in (book / "notebooks").glob("*.html")}
    assert set(notebooks) <= built, f"no page for {sorted(set(notebooks) - built)}"
    index = (book / "index.html").read_text()
    for number, items in load_builder().paper_numbers().items():
        for item in items:  # the navigation names each figure and table where it is redrawn
            assert re.search(rf">{number} [^<]*{re.escape(item)}\b", index), (number, item)


def test_the_landing_page_shows_the_verdict_table_as_a_table(book, browser):
    browser.get((book / "index.html").as_uri())
    tables = browser.execute_script("""
      return Array.from(document.querySelectorAll('table')).map(t => ({
        head: Array.from(t.querySelectorAll('thead th')).map(th => th.innerText.trim()),
        rows: Array.from(t.querySelectorAll('tbody tr')).map(tr => Array.from(tr.cells).map(c => c.innerText.trim()))}));
    """)
    answer = next((t for t in tables if t["head"][:3] == ["section", "claim", "ours"]), None)
    assert answer is not None, f"no verdict table on the landing page; tables: {[t['head'] for t in tables]}"
    readme = (ROOT / "README.md").read_text()
    block = readme.split("tests/test_amendment.py checks it -->", 1)[1].split("<!-- answer: end -->", 1)[0]
    rows = [[c.strip() for c in line.strip().strip("|").split("|")] for line in block.splitlines()
            if line.startswith("| ") and not line.startswith("| section") and not line.startswith("| ---")]
    assert len(answer["rows"]) == len(rows) > 0
    assert [r[:3] for r in answer["rows"]] == [r[:3] for r in rows]


def apng_frames(path: Path) -> int:
    """Frames of an animated PNG (its ``acTL`` chunk), 1 for a still one."""
    data = path.read_bytes()
    at = data.find(b"acTL", 0, data.find(b"IDAT"))
    return struct.unpack(">I", data[at + 4: at + 8])[0] if at >= 0 else 1


def test_the_animations_reach_the_site_whole(book):
    import base64
    import json

    wanted = set()
    for nb in (ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"):
        for cell in json.loads(nb.read_text())["cells"]:
            for output in cell.get("outputs", []):
                png = output.get("data", {}).get("image/png")
                if png and b"acTL" in base64.b64decode(png)[:256]:
                    wanted.add(base64.b64decode(png))
    assert wanted, "the committed notebooks hold no animation"
    site = {p.read_bytes() for p in (book / "_images").glob("*.png")}
    assert wanted <= site, f"{len(wanted - site)} of {len(wanted)} animations are not in the site byte for byte"
    frames = [apng_frames(p) for p in (book / "_images").glob("*.png") if p.read_bytes() in wanted]
    assert min(frames) > 1, frames
