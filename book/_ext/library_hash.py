"""No stale page: re-execute the chapters after any change to the library.

The book executes its chapters with ``execute_notebooks: cache``
(jupyter-cache), which keys each notebook on its code cells only, and Sphinx
re-reads only the pages whose source changed.  Left alone, a change to
``thzuur_lib`` would therefore re-execute nothing: every page would keep the
numbers of the older library.  This extension closes both gaps:

* at start-up it hashes the sources of the watched packages (every ``.py``
  file of ``thzuur_lib``; set ``library_hash_packages`` in ``sphinx.config``
  to watch others) into the config value ``library_sources_hash``, declared
  with ``rebuild="env"``, so that Sphinx re-reads every page when the hash
  differs from the last build's;
* when a MyST notebook page is read (``source-read``), it appends a hidden
  code cell ``# library sources: <hash>`` (tag ``remove-cell``) to the text
  that myst-nb parses, so the hash is part of the code jupyter-cache keys on:
  a new hash is a cache miss and the page is executed again, while an
  unchanged library still reuses the cached execution (a prose edit, or the
  student edition, which shares the main build's cache).

The cell is appended at the end, so the line numbers of the page's own cells
in error messages do not move; the ``.ipynb`` downloads are converted from
the source files and do not contain it.  tests/test_fresh_pages.py builds a
tiny book twice to show a changed constant reaching the page.
"""
from __future__ import annotations

import hashlib
import importlib.util
from pathlib import Path

from sphinx.errors import ExtensionError

DEFAULT_PACKAGES = ("thzuur_lib",)
CELL_MARK = "# library sources:"


def package_path(name: str) -> Path:
    """The directory of package ``name`` (or the file of a single module), not importing it."""
    spec = importlib.util.find_spec(name)
    if spec is None:
        raise ExtensionError(f"library_hash: cannot find the package {name!r} to watch")
    locations = list(spec.submodule_search_locations or [])
    return Path(locations[0]) if locations else Path(spec.origin)


def sources_hash(packages) -> str:
    """SHA-256 (first 16 hex digits) of every ``.py`` file of ``packages``, by relative path."""
    h = hashlib.sha256()
    for name in packages:
        root = package_path(name)
        files = sorted(root.rglob("*.py")) if root.is_dir() else [root]
        for path in files:
            rel = path.relative_to(root.parent)
            h.update(str(rel).encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def hidden_cell(digest: str) -> str:
    return f"\n\n```{{code-cell}} ipython3\n:tags: [remove-cell]\n{CELL_MARK} {digest}\n```\n"


def _config_inited(app, config) -> None:
    config.library_sources_hash = sources_hash(config.library_hash_packages)


def _source_read(app, docname: str, source: list) -> None:
    from myst_nb.core.read import is_myst_markdown_notebook

    if not str(app.env.doc2path(docname)).endswith(".md"):
        return
    if is_myst_markdown_notebook(source[0]):
        source[0] = source[0].rstrip("\n") + hidden_cell(app.config.library_sources_hash)


def setup(app):
    app.add_config_value("library_hash_packages", list(DEFAULT_PACKAGES), "env")
    app.add_config_value("library_sources_hash", "", "env")
    app.connect("config-inited", _config_inited)
    app.connect("source-read", _source_read)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
