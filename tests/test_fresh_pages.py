"""No stale page (issue 9, item 5): a change to the library re-executes the pages.

A tiny book is built with the project's _config.yml (its execute section and
its local extensions, book/_ext/library_hash.py included), watching a small
module ``tinyconst`` instead of thzuur_lib (the real library cannot be edited
by a test).  Its one page glues ``tinyconst.VALUE`` and a token drawn at
execution time.  Three builds into the same ``_build``:

1. the first build shows VALUE = 1.25;
2. after a prose-only edit the page is re-read but not re-executed (the token
   is the same): the notebook cache still works;
3. after VALUE changes to 2.75 (page source untouched) the page shows 2.75
   and a new token: it was executed again.

About 30 s on the project's machine.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest
import yaml
from setups import MYST_HEADER, ROOT, book_config, build_book, write_book

pytestmark = pytest.mark.integration  # builds a tiny book with jupyter-book, several times

PAGE = MYST_HEADER + """
# Fresh

```{code-cell} ipython3
:tags: [remove-cell]
import uuid

from myst_nb import glue

import tinyconst

glue("value", tinyconst.VALUE, display=False)
glue("token", uuid.uuid4().hex, display=False)
```

The constant is {glue:text}`value`; execution token {glue:text}`token`.
"""


def _build(book: Path, lib: Path) -> str:
    return (build_book(book, timeout=300, pythonpath=lib) / "fresh.html").read_text()


def _glued(html: str) -> tuple[str, str]:
    m = re.search(r'The constant is <span class="pasted-text">([^<]*)</span>; execution token '
                  r'<span class="pasted-text">([0-9a-f]{32})</span>', html)
    assert m, "glued values not found in fresh.html"
    return m.group(1), m.group(2)


def test_project_config_keys_the_cache_on_the_library():
    cfg = yaml.safe_load((ROOT / "_config.yml").read_text())
    assert cfg["execute"]["execute_notebooks"] == "cache"
    assert "library_hash" in cfg["sphinx"]["local_extensions"]
    assert "library_hash_packages" not in cfg["sphinx"]["config"]  # the default: thzuur_lib
    sys.path.insert(0, str(ROOT / "book" / "_ext"))
    try:
        import library_hash as lh
    finally:
        sys.path.pop(0)
    assert lh.DEFAULT_PACKAGES == ("thzuur_lib",)
    assert lh.package_path("thzuur_lib") == ROOT / "thzuur_lib"
    assert re.fullmatch(r"[0-9a-f]{16}", lh.sources_hash(["thzuur_lib"]))


def test_changed_constant_reaches_the_page(tmp_path):
    lib, book = tmp_path / "lib", tmp_path / "book"
    lib.mkdir()
    book.mkdir()
    module = lib / "tinyconst.py"
    module.write_text("VALUE = 1.25\n")
    write_book(book, {"fresh": PAGE},
               config=book_config("    library_hash_packages: [tinyconst]"))

    value, token = _glued(_build(book, lib))
    assert value == "1.25"

    # a prose edit: the page is read again, its execution comes from the cache
    (book / "fresh.md").write_text(PAGE + "\nA new sentence.\n")
    html = _build(book, lib)
    assert "A new sentence." in html
    assert _glued(html) == ("1.25", token)

    # the library changes, the page does not: executed again, new number
    module.write_text("VALUE = 2.75\n")
    value3, token3 = _glued(_build(book, lib))
    assert value3 == "2.75" and token3 != token
