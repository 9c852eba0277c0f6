"""An ``.ipynb`` of every chapter in the page's download menu.

sphinx-book-theme lists ``.ipynb`` in the download dropdown when the page
context has ``ipynb_source`` (a path under ``_sources``); for MyST Markdown
notebooks it only does so when launch buttons are configured, and then it
copies the executed notebook.  This extension converts each chapter's MyST
source with jupytext at build time (no outputs: the reader runs it) to
``_sources/<page>.ipynb`` and sets ``ipynb_source`` for every page that is a
notebook (a jupytext header with a ``kernelspec``).

With ``hide_solutions = True`` (the student edition) the notebook leaves out
the ``{solution}`` blocks of the Markdown cells and the code cells tagged
``remove-cell`` (the hidden cells that compute the solutions).

``myst_to_notebook(path, hide_solutions=False)`` is the conversion itself;
tests/test_notebooks.py uses it.
"""
from __future__ import annotations

import re
from pathlib import Path

_FENCE = re.compile(r"^(?P<fence>`{3,}|:{3,})\s*\{solution\}")


def _strip_solutions(text: str) -> str:
    """Markdown without its ``{solution}`` directive blocks (``` or ::: fences)."""
    out, lines, i = [], text.split("\n"), 0
    while i < len(lines):
        m = _FENCE.match(lines[i].lstrip())
        if not m:
            out.append(lines[i])
            i += 1
            continue
        fence = m.group("fence")
        close = re.compile(rf"^{re.escape(fence[0])}{{{len(fence)},}}\s*$")
        i += 1
        while i < len(lines) and not close.match(lines[i].strip()):
            i += 1
        i += 1  # the closing fence
    return re.sub(r"\n{3,}", "\n\n", "\n".join(out)).strip("\n")


def is_notebook_source(path) -> bool:
    """A MyST Markdown notebook: a jupytext header that names a kernel."""
    path = Path(path)
    if path.suffix != ".md" or not path.exists():
        return False
    head = path.read_text(encoding="utf-8")[:2000]
    return head.startswith("---") and "jupytext:" in head and "kernelspec:" in head


def myst_to_notebook(path, hide_solutions: bool = False):
    """The chapter at ``path`` (MyST Markdown) as an nbformat v4 notebook, no outputs."""
    import jupytext
    import nbformat

    nb = jupytext.read(str(path), fmt="md:myst")
    nb.metadata.pop("jupytext", None)
    if hide_solutions:
        cells = []
        for cell in nb.cells:
            if cell.cell_type == "code" and "remove-cell" in cell.metadata.get("tags", []):
                continue
            if cell.cell_type == "markdown":
                cell.source = _strip_solutions(cell.source)
                if not cell.source.strip():
                    continue
            cells.append(cell)
        nb.cells = cells
    _, nb = nbformat.validator.normalize(nb)  # adds cell ids where missing
    nb = nbformat.from_dict(nb)
    nbformat.validate(nb)
    return nb


def _notebook_pages(app):
    for docname in sorted(app.env.found_docs):
        src = Path(app.env.doc2path(docname))
        if is_notebook_source(src):
            yield docname, src


def _write(app, docname: str, src: Path) -> None:
    import nbformat

    nb = myst_to_notebook(src, hide_solutions=bool(getattr(app.config, "hide_solutions", False)))
    dest = Path(app.outdir) / "_sources" / f"{docname}.ipynb"
    dest.parent.mkdir(parents=True, exist_ok=True)
    text = nbformat.writes(nb) + "\n"
    if not dest.exists() or dest.read_text(encoding="utf-8") != text:
        dest.write_text(text, encoding="utf-8")


def _page_context(app, pagename, templatename, context, doctree):
    if app.builder.format != "html" or doctree is None:
        return
    src = Path(app.env.doc2path(pagename))
    if is_notebook_source(src):
        _write(app, pagename, src)
        context["ipynb_source"] = f"{pagename}.ipynb"


def _build_finished(app, exception):
    # again at the end: sphinx-book-theme's launch buttons (when a repository URL
    # is set) copy the executed notebook over ours while writing each page
    if exception is None and app.builder.format == "html":
        for docname, src in _notebook_pages(app):
            _write(app, docname, src)


def setup(app):
    # before sphinx-book-theme's header buttons (priority 501) read ipynb_source
    app.connect("html-page-context", _page_context, priority=500)
    app.connect("build-finished", _build_finished)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
