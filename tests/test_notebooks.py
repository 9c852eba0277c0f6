"""The chapters' .ipynb downloads (book/_ext/notebook_downloads.py) and the
repository links (book/_ext/repo_links.py).

Each chapter of _toc.yml that is a notebook is converted exactly as the book
build converts it, checked as nbformat v4, and executed top to bottom in a
fresh kernel (as a reader who downloads it would), from book/ as the book
build does.  Which chapters execute: all except the results chapter
(book/results), which runs the five schemes over the figure sweeps (minutes
even in its reduced mode) and is executed by the book build in CI anyway, and
book/results_local_optima, which reads those runs; they are converted and validated
here like the others.  The others take 1 to 30 s
each on the project's machine (about 3 min in all, measured 2026-12-14).

A tiny book built with the project's _config.yml checks that the download
menu offers the .ipynb, that the widget manager is served locally, and that no
repository or launch link appears without THZUUR_REPO_URL.
"""
from __future__ import annotations

import re
import sys

import nbformat
import pytest
import yaml
from setups import MYST_HEADER, ROOT, build_book, load_tool, write_book
sys.path.insert(0, str(ROOT / "book" / "_ext"))

import notebook_downloads as nd  # noqa: E402
import repo_links  # noqa: E402

NOT_EXECUTED = {"book/results": "runs the five schemes over the sweeps (minutes); the book build "
                                "in CI executes it",
                "book/results_local_optima": "reads the results chapter's runs (minutes from an empty "
                                     "cache) and adds a dozen; the book build in CI executes it"}


def _toc_files() -> list[str]:
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    files = [toc["root"]]
    for part in toc.get("parts", []):
        files += [c["file"] for c in part.get("chapters", [])]
    return files


CHAPTERS = [f for f in _toc_files() if nd.is_notebook_source(ROOT / f"{f}.md")]


def test_every_code_chapter_is_a_notebook():
    assert len(CHAPTERS) >= 15
    for f in _toc_files():
        src = (ROOT / f"{f}.md").read_text()
        if "```{code-cell}" in src:
            assert f in CHAPTERS, f"{f} has code cells but no jupytext/kernelspec header"


@pytest.mark.parametrize("chapter", CHAPTERS)
def test_download_is_a_valid_notebook(chapter):
    src = ROOT / f"{chapter}.md"
    nb = nd.myst_to_notebook(src)
    nbformat.validate(nb)
    assert nb.nbformat == 4 and nb.metadata.kernelspec.name == "python3"
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert len(code) == src.read_text().count("```{code-cell}")
    assert all(not c.outputs and c.execution_count is None for c in code)
    text = nbformat.writes(nb)
    assert "```{code-cell}" not in text and "jupytext" not in nb.metadata
    assert nbformat.reads(text, as_version=4) == nb


def test_student_download_leaves_out_solutions():
    src = ROOT / "book" / "exercises.md"
    full, student = nd.myst_to_notebook(src), nd.myst_to_notebook(src, hide_solutions=True)
    full_text, student_text = nbformat.writes(full), nbformat.writes(student)
    assert "{solution}" in full_text and "{solution}" not in student_text
    assert full_text.count("{exercise}") == student_text.count("{exercise}") > 0
    assert not any("remove-cell" in c.metadata.get("tags", []) for c in student.cells)
    nbformat.validate(student)


def test_strip_solutions_handles_both_fences():
    md = ("Text.\n\n```{exercise}\n:label: e1\nDo it.\n```\n\n````{solution} e1\n:class: dropdown\n"
          "```python\nx = 1\n```\n````\n\n:::{solution} e1\nhidden\n:::\n\nAfter.")
    out = nd._strip_solutions(md)
    assert "{exercise}" in out and "Do it." in out and "After." in out
    assert "solution" not in out and "x = 1" not in out and "hidden" not in out


@pytest.mark.integration  # each chapter's notebook in a kernel: 5 to 90 s each
@pytest.mark.parametrize("chapter", [c for c in CHAPTERS if c not in NOT_EXECUTED])
def test_download_runs_top_to_bottom(chapter):
    import nbclient

    src = ROOT / f"{chapter}.md"
    nb = nd.myst_to_notebook(src)
    client = nbclient.NotebookClient(nb, timeout=900, kernel_name="python3",
                                     resources={"metadata": {"path": str(src.parent)}})
    client.execute()  # raises CellExecutionError on the first failing cell
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs
              if o.output_type == "error"]
    assert not errors


# ---------------------------------------------------------------- repo links
def test_no_repository_named_in_the_configuration():
    for cfg in sorted(ROOT.glob("_config*.yml")):
        data = yaml.safe_load(cfg.read_text())
        assert not (data.get("repository") or {}).get("url"), cfg.name
        launch = data.get("launch_buttons") or {}
        assert not any(launch.get(k) for k in ("binderhub_url", "colab_url", "jupyterhub_url")), cfg
        ext = (data.get("sphinx") or {}).get("local_extensions") or {}
        assert {"repo_links", "notebook_downloads"} <= set(ext), cfg.name


def test_repo_links_only_with_a_url():
    none = repo_links.theme_options_for("", base={"launch_buttons": {"notebook_interface": "jupyterlab",
                                                                      "binderhub_url": "x"}})
    assert none["repository_url"] == "" and none["use_repository_button"] is False
    assert not any(v for k, v in none["launch_buttons"].items() if k.endswith("_url"))
    assert none["launch_buttons"]["notebook_interface"] == "jupyterlab"
    gh = repo_links.theme_options_for("https://github.com/OWNER/NAME.git/", branch="dev")
    assert gh["repository_url"] == "https://github.com/OWNER/NAME"
    assert gh["use_repository_button"] is True and gh["repository_branch"] == "dev"
    assert gh["launch_buttons"]["binderhub_url"] and gh["launch_buttons"]["colab_url"]
    gl = repo_links.theme_options_for("https://gitlab.com/OWNER/NAME")
    assert gl["launch_buttons"]["binderhub_url"] and not gl["launch_buttons"]["colab_url"]


# ---------------------------------------------------------- tiny book build
TINY_PAGE = MYST_HEADER + """
(ch-tiny)=
# Tiny

```{code-cell} ipython3
import ipywidgets as w
w.FloatSlider(value=0.3, description="a_f")
```
"""


@pytest.fixture(scope="module")
def tiny_book(tmp_path_factory):
    """A one-page book built with the project's _config.yml (its paths adjusted)."""
    return build_book(write_book(tmp_path_factory.mktemp("tinybook"), {"tiny": TINY_PAGE}))


@pytest.mark.integration  # builds a tiny book
def test_tiny_book_offers_the_notebook_and_no_dead_links(tiny_book):
    html = (tiny_book / "tiny.html").read_text()
    assert 'href="_sources/tiny.ipynb"' in html and "btn-download-notebook-button" in html
    nb = nbformat.read(tiny_book / "_sources" / "tiny.ipynb", as_version=4)
    nbformat.validate(nb)
    assert [c.cell_type for c in nb.cells] == ["markdown", "code"]
    # offline widget manager, no CDN
    scripts = re.findall(r'<script[^>]*\ssrc="([^"]+)"', html)
    assert [s for s in scripts if s.startswith(("http:", "https:", "//"))] == []
    assert any(s.startswith("_static/widgets/require.js") for s in scripts)
    assert any(s.startswith("_static/widgets/embed-amd.js") for s in scripts)
    assert "application/vnd.jupyter.widget-state+json" in html
    # no repository, no launch buttons
    for bad in ("github.com", "mybinder", "colab.research", "thzuur-book"):
        assert bad not in html, bad


@pytest.mark.browser
@pytest.mark.integration  # builds a tiny book, opens it in Chromium
def test_tiny_book_widgets_render_offline(tiny_book, chromium):
    rep = load_tool("browsercheck").check_site(tiny_book, chromium=chromium, pages=["tiny.html"], timeout_s=20)
    assert rep.ok, rep.summary()
    assert rep.pages[0].n_widgets == 1 and rep.pages[0].n_widgets_rendered == 1
    assert rep.external == {}
