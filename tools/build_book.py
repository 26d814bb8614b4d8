"""The book of the companion: the executed notebooks and ``docs/`` as one static HTML site.

    .venv/bin/python tools/build_book.py [OUT]     # default _build/book (what `make book` runs)

Sphinx with MyST-NB (``book/conf.py``). The notebooks are read as committed, outputs and all, and
never re-executed (``nb_execution_mode = "off"``): the book shows what ``make reproduce`` wrote. The
sources are gathered into ``OUT/../book-src``: the landing page (``index.md``: README's answer, so
the verdict table is the same generated block the README carries), one page per notebook, whose
title in the navigation carries the paper's section and its figure and table numbers (read from
``docs/notebooks.md``'s table, the one place that maps them), and ``docs/``. Any Sphinx warning
fails the build (``-W``), so a broken link or a missing image is an error, not a page.
"""
from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SECTIONS = {  # notebook -> the paper's section it redraws (navigation titles)
    "00_your_task": "your own task (a template)",
    "01_mnist": "Sec. IV-A, MNIST",
    "02_reacher": "Sec. IV-B, Reacher",
    "03_walker2d": "Sec. IV-C, Walker2d",
    "04_halfcheetah": "Sec. IV-C, HalfCheetah",
    "05_fetchreach": "Sec. IV-D, FetchReach",
    "06_paper": "the paper as a whole",
    "07_one_shot": "beyond the paper: one-shot fusion",
    "08_skilled_parents": "beyond the paper: parents that walk",
}
DOCS = ["verdicts", "published-protocol", "notebooks", "reproducibility", "fusion", "command-line", "trainers",
        "layout", "mutation", "book"]


def paper_numbers() -> dict[str, list[str]]:
    """``{notebook number: ["Fig. 7", "Table IV", ...]}`` from docs/notebooks.md's figure table."""
    out: dict[str, list[str]] = {}
    text = (ROOT / "docs" / "notebooks.md").read_text()
    for paper, _, where in re.findall(r"^\| ((?:Figs?|Tables?)\.? [^|]+) \| ([^|]+) \| ([^|]+) \|$", text, flags=re.M):
        items = expand(paper.strip())
        for span in re.findall(r"(?<![\w.])(\d\d)(?:-(\d\d))?(?=[, ])", where):
            first, last = int(span[0]), int(span[1] or span[0])
            for n in range(first, last + 1):
                out.setdefault(f"{n:02d}", []).extend(i for i in items if i not in out.get(f"{n:02d}", []))
    return out


def expand(paper: str) -> list[str]:
    """"Figs. 7, 8" -> ["Fig. 7", "Fig. 8"]; "Tables IV, V" -> ["Table IV", "Table V"]."""
    kind, numbers = paper.split(" ", 1)
    singular = "Fig." if kind.startswith("Fig") else "Table"
    return [f"{singular} {n.strip()}" for n in numbers.split(",")]


def landing() -> str:
    """The landing page: the README's title paragraph and its answer (the generated block)."""
    readme = (ROOT / "README.md").read_text()
    intro = readme.split("\n## ", 1)[0].split("\n", 1)[1].strip()
    answer = readme.split("## What the paper claims and what we found", 1)[1].split("\n## ", 1)[0]
    return (f"# Renaissance: the companion\n\n{intro}\n\n## What the paper claims and what we found\n{answer}\n"
            "Start with [the paper as a whole](notebooks/06_paper.ipynb), or a section in the navigation: each "
            "page is an executed notebook, shown as committed.\n")


def toctree(caption: str, entries: list[str]) -> str:
    return "\n".join([f"```{{toctree}}", f":caption: {caption}", ":maxdepth: 1", "", *entries, "```", ""])


def gather(src: Path) -> None:
    if src.exists():
        shutil.rmtree(src)
    (src / "notebooks").mkdir(parents=True)
    (src / "docs").mkdir()
    shutil.copy(ROOT / "book" / "conf.py", src / "conf.py")
    numbers = paper_numbers()
    notebooks = sorted(p.stem for p in (ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    missing = sorted(set(notebooks) ^ set(SECTIONS))
    if missing:
        raise SystemExit(f"tools/build_book.py: notebooks and SECTIONS disagree on {missing}")
    entries = []
    for name in notebooks:
        shutil.copy(ROOT / "notebooks" / f"{name}.ipynb", src / "notebooks" / f"{name}.ipynb")
        found = numbers.get(name[:2], [])
        entries.append(f"{name[:2]} {SECTIONS[name]}{': ' + ', '.join(found) if found else ''} <notebooks/{name}>")
    for doc in DOCS:
        shutil.copy(ROOT / "docs" / f"{doc}.md", src / "docs" / f"{doc}.md")
    index = landing() + "\n" + toctree("The paper, section by section", entries) + "\n" + toctree(
        "Reference", [f"docs/{d}" for d in DOCS])
    (src / "index.md").write_text(index)


def is_animation(path: Path) -> bool:
    """An animated PNG (the renders' animations): its ``acTL`` chunk comes before the image data."""
    head = path.read_bytes()[:4096]
    return path.suffix == ".png" and b"acTL" in head.split(b"IDAT", 1)[0]


def describe_images(out: Path) -> int:
    """Alt text for the notebooks' output images, which carry none (MyST-NB writes the file path):
    "Figure k of "<heading>"" or "Animation k of "<heading>"", after the section heading above it,
    so a screen reader says what the image belongs to. Returns how many it described."""
    from bs4 import BeautifulSoup

    described = 0
    for page in sorted(out.rglob("*.html")):
        soup = BeautifulSoup(page.read_text(), "html.parser")
        counts: dict[str, int] = {}
        changed = False
        for img in soup.select("article img"):
            src = img.get("src", "")
            if img.get("alt") and img["alt"] != src:
                continue
            heading = img.find_previous(["h1", "h2", "h3"])
            title = heading.get_text(" ", strip=True).rstrip("#").strip() if heading else page.stem
            kind = "Animation" if is_animation((page.parent / src).resolve()) else "Figure"
            counts[title] = counts.get(title, 0) + 1
            img["alt"] = f"{kind} {counts[title]} of \u201c{title}\u201d"
            changed, described = True, described + 1
        if changed:
            page.write_text(str(soup))
    return described


def build(out: Path) -> None:
    src = out.parent / "book-src"
    gather(src)
    cmd = [sys.executable, "-m", "sphinx", "-b", "html", "-W", "--keep-going", "-q", "-j", "1", str(src), str(out)]
    result = subprocess.run(cmd, cwd=ROOT)
    if result.returncode:
        raise SystemExit(f"the book did not build (sphinx exit {result.returncode}); its warnings are above")
    describe_images(out)
    print(f"the book is in {out}/index.html")


if __name__ == "__main__":
    build(Path(sys.argv[1]).resolve() if len(sys.argv) > 1 else ROOT / "_build" / "book")
