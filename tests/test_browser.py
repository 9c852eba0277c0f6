"""The browser check (tools/browsercheck.py) on a tiny two-page site.

Needs Chromium at /usr/bin/chromium (Debian: ``apt-get install chromium``)
and ``pip install playwright``; without them these tests are skipped with one
line saying so (tests/conftest.py), unless THZUUR_REQUIRE_BROWSER=1 (set by
.ci/run), which makes them fail: CI never skips them.
"""
from __future__ import annotations

import base64
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from setups import ROOT, load_tool

bc = load_tool("browsercheck")

pytestmark = [pytest.mark.browser,  # skipped without Chromium, see conftest.py
              pytest.mark.integration]

MATHJAX = Path(__file__).resolve().parents[1] / "book" / "_static" / "mathjax"
WIDGETS = MATHJAX.parent / "widgets"  # RequireJS + @jupyter-widgets/html-manager, offline

# a 2x2 red PNG
PNG = base64.b64decode(
    "iVBORw0KGgoAAAANSUhEUgAAAAIAAAACCAIAAAD91JpzAAAAEklEQVR4nGP4z8DAwMDAxMDAAAAjXwMBs9Sa1gAAAABJRU5ErkJggg==")

PAGE = """<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>{title}</title>
<script>window.MathJax = {{tex: {{inlineMath: [['\\\\(', '\\\\)']]}}}};</script>
<script defer src="_static/mathjax/tex-chtml.js"></script>
</head><body>
<h1 id="top">{title}</h1>
<p>Inline math <span class="math notranslate nohighlight">\\(x^2 + \\frac{{a}}{{b}}\\)</span>.</p>
<div class="math notranslate nohighlight">\\[\\sum_{{n=1}}^N \\ln(1 + x_n)\\]</div>
<figure id="fig-1"><img src="{img}" alt="a picture">
<figcaption><p><span class="caption-number">Fig. 1 </span>A picture.</p></figcaption></figure>
<p id="section-2"><a href="{link}">other page</a> <a href="#top">top</a>
<a href="https://example.org/">external (not checked)</a></p>
</body></html>
"""


def make_site(root: Path, img: str = "_images/red.png", link: str = "b.html#section-2") -> Path:
    (root / "_static").mkdir(parents=True)
    mj = root / "_static" / "mathjax"
    (mj / "output" / "chtml" / "fonts").mkdir(parents=True)
    shutil.copy(MATHJAX / "tex-chtml.js", mj / "tex-chtml.js")
    shutil.copytree(MATHJAX / "output" / "chtml" / "fonts" / "woff-v2",
                    mj / "output" / "chtml" / "fonts" / "woff-v2")
    (root / "_images").mkdir()
    (root / "_images" / "red.png").write_bytes(PNG)
    (root / "a.html").write_text(PAGE.format(title="Page A", img=img, link=link))
    (root / "b.html").write_text(PAGE.format(title="Page B", img="_images/red.png",
                                             link="a.html#top"))
    return root


def make_bad_pages(site: Path) -> None:
    """Pages with one fault each, next to the good pages a.html and b.html."""
    (site / "bad_img.html").write_text(PAGE.format(title="Bad image", img="_images/missing.png",
                                                   link="a.html#top"))
    (site / "bad_link.html").write_text(PAGE.format(title="Bad link", img="_images/red.png",
                                                    link="nowhere.html"))
    (site / "bad_anchor.html").write_text(PAGE.format(title="Bad anchor", img="_images/red.png",
                                                      link="b.html#no-such"))
    js = PAGE.format(title="JS error", img="_images/red.png", link="a.html")
    js = js.replace("_static/mathjax/tex-chtml.js", "_static/no-mathjax/tex-chtml.js")
    (site / "bad_js.html").write_text(js.replace("</body>", "<script>undefinedFn();</script></body>"))
    # a cell output as myst-nb renders a warning on stderr (and, in a.html's prose, a word
    # such as "UserWarning:" outside any output is fine)
    warn = PAGE.format(title="Warning", img="_images/red.png", link="a.html#top").replace(
        "</body>", '<div class="cell_output docutils container"><div class="output stderr '
        'highlight-myst-ansi notranslate"><div class="highlight"><pre><span></span>'
        "/lib/bounds.py:12: RuntimeWarning: divide by zero encountered in divide\n  z = 1 / x\n"
        "</pre></div></div></div></body>")
    (site / "bad_warning.html").write_text(warn)


WIDGET_PAGE = """<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>Widgets</title>
<script type="application/vnd.jupyter.widget-state+json">{state}</script>
<script src="_static/{folder}/require.js"></script>
<script src="_static/{folder}/widgets-config.js"></script>
<script src="_static/{folder}/embed-amd.js"></script>
</head><body><h1 id="top">Widgets</h1>
<div><script type="application/vnd.jupyter.widget-view+json">{view}</script></div>
</body></html>
"""


def make_widget_pages(site: Path) -> None:
    """widgets.html (the book's offline widget manager), and two faulty pages:
    bad_widgets.html (no manager) and bad_external.html (asks another host)."""
    import json

    import ipywidgets as w
    from ipywidgets.embed import embed_data

    shutil.copytree(WIDGETS, site / "_static" / "widgets")
    data = embed_data(views=[w.VBox([w.FloatSlider(value=0.3, description="a_f"),
                                     w.HTML("<b>MSEE = 1.0 Mbit/J</b>")])])
    state, view = json.dumps(data["manager_state"]), json.dumps(data["view_specs"][0])
    (site / "widgets.html").write_text(WIDGET_PAGE.format(state=state, view=view, folder="widgets"))
    (site / "bad_widgets.html").write_text(WIDGET_PAGE.format(state=state, view=view,
                                                              folder="no-widgets"))
    ext = PAGE.format(title="External", img="_images/red.png", link="a.html#top")
    (site / "bad_external.html").write_text(
        ext.replace("</head>", '<script src="https://cdn.example.org/lib.js"></script></head>'))


@pytest.fixture(scope="module")
def site_report(tmp_path_factory, chromium):
    """One browser run over the good and the bad pages (a browser launch is slow)."""
    site = make_site(tmp_path_factory.mktemp("site"))
    make_bad_pages(site)
    make_widget_pages(site)
    return bc.check_site(site, chromium=chromium, timeout_s=20)


def _subset(rep: bc.SiteReport, pages) -> bc.SiteReport:
    return bc.SiteReport(html_dir=rep.html_dir, pages=[p for p in rep.pages if p.page in pages])


def test_every_page_is_opened(site_report):
    assert sorted(p.page for p in site_report.pages) == sorted(
        ["a.html", "b.html", "bad_img.html", "bad_link.html", "bad_anchor.html", "bad_js.html",
         "bad_warning.html", "widgets.html", "bad_widgets.html", "bad_external.html"])
    assert not site_report.ok


def test_good_site_passes(site_report):
    rep = _subset(site_report, ["a.html", "b.html"])
    assert rep.ok, rep.summary()
    for p in rep.pages:
        assert p.n_math == 2 and p.n_typeset >= 2, p  # MathJax typeset offline
        assert p.n_images == 1
        assert not p.js_errors
    assert rep.external == {}  # links are not fetched; nothing left the machine


def test_broken_image_fails(site_report):
    rep = _subset(site_report, ["a.html", "b.html", "bad_img.html"])
    assert not rep.ok
    assert rep.failures and all(f.startswith("bad_img.html") for f in rep.failures), rep.summary()
    assert any("image" in f and "missing.png" in f for f in rep.failures)


def test_broken_link_fails(site_report):
    rep = _subset(site_report, ["a.html", "b.html", "bad_link.html"])
    assert not rep.ok
    assert any("nowhere.html does not exist" in f for f in rep.failures), rep.summary()
    rep = _subset(site_report, ["a.html", "b.html", "bad_anchor.html"])
    assert any("no anchor #no-such in b.html" in f for f in rep.failures), rep.summary()


def test_js_error_and_untypeset_math_fail(site_report):
    rep = _subset(site_report, ["bad_js.html"])
    fails = "\n".join(rep.failures)
    assert "MathJax did not load" in fails
    assert "undefinedFn" in fails
    assert "no-mathjax/tex-chtml.js" in fails  # the failed local request is named


def test_warning_in_a_cell_output_fails(site_report):
    rep = _subset(site_report, ["bad_warning.html"])
    assert not rep.ok
    assert rep.failures and all(f.startswith("bad_warning.html: output:") for f in rep.failures)
    assert any("RuntimeWarning: divide by zero" in f for f in rep.failures), rep.summary()


def test_offline_widgets_render(site_report):
    rep = _subset(site_report, ["widgets.html"])
    assert rep.ok, rep.summary()
    (page,) = rep.pages
    assert page.n_widgets == 1 and page.n_widgets_rendered == 1
    assert page.external == [] and not page.js_errors


def test_unrendered_widgets_fail(site_report):
    rep = _subset(site_report, ["bad_widgets.html"])
    assert any("1 of 1 stored widget view(s) not rendered" in f for f in rep.failures), rep.summary()


def test_outside_request_is_blocked_and_fails(site_report):
    rep = _subset(site_report, ["bad_external.html"])
    assert rep.failures == ["bad_external.html: external request https://cdn.example.org/lib.js "
                            "(blocked: the site must work offline)"], rep.summary()
    assert rep.external == {"https://cdn.example.org/lib.js": ["bad_external.html"]}
    lenient = bc.SiteReport(html_dir=rep.html_dir, pages=rep.pages, strict_external=False)
    assert lenient.ok and "note: blocked external request" in lenient.summary()


def test_cli_exit_codes(tmp_path, chromium):
    out = subprocess.run([sys.executable, str(ROOT / "tools" / "browsercheck.py"), str(tmp_path / "nope")],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and "not a directory" in out.stderr
    site = make_site(tmp_path / "site", img="_images/missing.png")
    (site / "b.html").unlink()
    out = subprocess.run([sys.executable, str(ROOT / "tools" / "browsercheck.py"), str(site),
                          "--chromium", chromium],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 1, out.stdout + out.stderr
    assert "missing.png" in out.stdout and "b.html does not exist" in out.stdout


def test_an_object_repr_on_a_page_fails(tmp_path):
    """A glued object shown through the wrong role (``{glue:text}`` for a ``Markdown``)
    puts its repr into the prose; the output check finds it without a browser."""
    page = tmp_path / "page.html"
    page.write_text("<html><body><p>Run from the same design, it took "
                    "&lt;IPython.core.display.Markdown object&gt; steps.</p></body></html>")
    assert any("repr" in f for f in bc._check_outputs(page))
    page.write_text("<html><body><p>it took the same steps; x &lt; y &gt; z</p>"
                    "<pre>from IPython.display import Markdown</pre></body></html>")
    assert bc._check_outputs(page) == []
