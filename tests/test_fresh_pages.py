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

import os
import re
import subprocess
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]

PAGE = """---
jupytext:
  text_representation:
    extension: .md
    format_name: myst
kernelspec:
  display_name: Python 3
  language: python
  name: python3
---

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


def _config_text() -> str:
    """The project's _config.yml, its paths made absolute, watching ``tinyconst``."""
    cfg = (ROOT / "_config.yml").read_text()
    cfg = cfg.replace("book/_static", str(ROOT / "book" / "_static"))
    cfg = cfg.replace("book/references.bib", str(ROOT / "book" / "references.bib"))
    cfg = re.sub(r": book/_ext\b", f": {ROOT / 'book' / '_ext'}", cfg)
    cfg, n = re.subn(r"^(  config:)$", r"\1\n    library_hash_packages: [tinyconst]", cfg,
                     count=1, flags=re.M)
    assert n == 1
    return cfg


def _build(book: Path, lib: Path) -> str:
    env = {k: v for k, v in os.environ.items() if not k.startswith("THZUUR_REPO")}
    env["PYTHONPATH"] = os.pathsep.join([str(lib)] + [p for p in [env.get("PYTHONPATH")] if p])
    jb = Path(sys.executable).with_name("jupyter-book")  # the venv's console script
    out = subprocess.run([str(jb), "build", str(book), "-W", "-n", "--keep-going"],
                         capture_output=True, text=True, timeout=300, env=env)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    return (book / "_build" / "html" / "fresh.html").read_text()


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
    (book / "_config.yml").write_text(_config_text())
    (book / "_toc.yml").write_text("format: jb-book\nroot: fresh\n")
    (book / "fresh.md").write_text(PAGE)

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
