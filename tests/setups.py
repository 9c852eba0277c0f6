"""Shared set-ups of the tests: the small instances, the project's tools, a tiny book.

Module constants (for hypothesis strategies and ``parametrize``, which run
before fixtures exist); ``conftest.py`` offers the same as fixtures.
"""
from __future__ import annotations

import importlib.util
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import thzuur_lib as tl

ROOT = Path(__file__).resolve().parents[1]

#: The small instance: N = 25 slots, 2 users, a circle start that passes C13.
SMALL = tl.Params().replace(K=2, T=10.0, dt=0.4)
#: A small instance whose mission is too short for the circle: N = 20, the piriform start.
SMALL_PIRIFORM = tl.Params().replace(K=2, T=6.0, dt=0.3)
#: The network of ``reproduce``'s tiny mode (K = 3, dt = 0.2 s) at T = 7 s (piriform start).
TINY = tl.Params().replace(K=3, dt=0.2, T=7.0)


#: The front matter of a MyST notebook page (jupytext, the python3 kernel).
MYST_HEADER = """---
jupytext:
  text_representation:
    extension: .md
    format_name: myst
kernelspec:
  display_name: Python 3
  language: python
  name: python3
---
"""


def default_sigint() -> None:
    """``preexec_fn`` of a child process that must receive Ctrl-C: SIGINT back to its default.

    A process started with SIGINT ignored (a background job of a non-interactive
    shell, as a script or a CI runner may start pytest) passes the ignore on to
    its children, and Python keeps it, so a SIGINT sent to the child would
    never arrive.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def load_tool(name: str):
    """The project tool ``tools/<name>.py`` as a module (tools are not part of the package)."""
    key = f"thzuur_tools_{name}"
    if key not in sys.modules:
        spec = importlib.util.spec_from_file_location(key, ROOT / "tools" / f"{name}.py")
        mod = importlib.util.module_from_spec(spec)
        sys.modules[key] = mod
        spec.loader.exec_module(mod)
    return sys.modules[key]


def book_config(extra_config: str = "") -> str:
    """The project's ``_config.yml`` with its paths made absolute, for a book built elsewhere.

    ``extra_config`` is added under ``sphinx.config`` (one indented line per entry).
    """
    cfg = (ROOT / "_config.yml").read_text()
    cfg = cfg.replace("book/_static", str(ROOT / "book" / "_static"))
    cfg = cfg.replace("book/references.bib", str(ROOT / "book" / "references.bib"))
    cfg = re.sub(r": book/_ext\b", f": {ROOT / 'book' / '_ext'}", cfg)
    if extra_config:
        cfg, n = re.subn(r"^(  config:)$", lambda m: m.group(1) + "\n" + extra_config, cfg,
                         count=1, flags=re.M)
        assert n == 1
    return cfg


def write_book(folder: Path, pages: dict, config: str | None = None) -> Path:
    """A book in ``folder``: ``pages`` (name -> MyST text, the first is the root), the config."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "_config.yml").write_text(book_config() if config is None else config)
    (folder / "_toc.yml").write_text(f"format: jb-book\nroot: {next(iter(pages))}\n")
    for name, text in pages.items():
        (folder / f"{name}.md").write_text(text)
    return folder


def build_book(folder: Path, timeout: int = 600, pythonpath: Path | None = None) -> Path:
    """``jupyter-book build FOLDER -W -n --keep-going`` (must pass); the HTML folder."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("THZUUR_REPO")}
    if pythonpath is not None:
        env["PYTHONPATH"] = os.pathsep.join([str(pythonpath)]
                                            + [p for p in [env.get("PYTHONPATH")] if p])
    jb = Path(sys.executable).with_name("jupyter-book")  # the venv's console script
    out = subprocess.run([str(jb), "build", str(folder), "-W", "-n", "--keep-going"],
                         capture_output=True, text=True, timeout=timeout, env=env)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    return folder / "_build" / "html"
