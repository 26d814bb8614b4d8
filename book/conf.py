"""Sphinx configuration of the book (``tools/build_book.py`` copies it beside the gathered sources)."""
project = "renaissance"
author = "the renaissance companion's authors"
copyright = "2026, " + author

extensions = ["myst_nb"]
nb_execution_mode = "off"  # the notebooks as committed: the book never re-executes them
nb_output_stderr = "show"
myst_enable_extensions = ["colon_fence"]
myst_heading_anchors = 3
source_suffix = {".md": "myst-nb", ".ipynb": "myst-nb"}
exclude_patterns = ["_build"]
smartquotes = False  # the text as written: the landing page's table is README's, character for character

html_theme = "sphinx_book_theme"
html_title = "Renaissance: the companion"
html_theme_options = {
    "show_toc_level": 2,
    "use_download_button": False,
    "use_fullscreen_button": False,
}
html_last_updated_fmt = None


# the theme's light mode from the start: with no stored choice (a fresh browser, a file:// page) it
# would otherwise log "invalid theme mode" as a console error
html_context = {"default_mode": "light"}
