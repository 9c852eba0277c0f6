"""The browser check (thzuur_lib.browsercheck) on a tiny two-page site.

Needs Chromium at /usr/bin/chromium (Debian: ``apt-get install chromium``)
and ``pip install playwright``; without them these tests FAIL (on purpose:
CI installs both).
"""
from __future__ import annotations

import base64
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from thzuur_lib import browsercheck as bc

CHROMIUM = "/usr/bin/chromium"
MATHJAX = Path(__file__).resolve().parents[1] / "book" / "_static" / "mathjax"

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
<img src="{img}" alt="a picture">
<p id="section-2"><a href="{link}">other page</a> <a href="#top">top</a>
<a href="https://example.org/">external (not checked)</a></p>
</body></html>
"""


def _require_browser():
    if not Path(CHROMIUM).exists():
        pytest.fail(f"Chromium is missing at {CHROMIUM}: install it (`apt-get install chromium`); "
                    "the browser check needs it", pytrace=False)
    try:
        import playwright  # noqa: F401
    except ImportError:
        pytest.fail("playwright is missing: `pip install playwright` (no `playwright install` "
                    "needed: the system Chromium is used)", pytrace=False)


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


@pytest.fixture(scope="module")
def site_report(tmp_path_factory):
    """One browser run over the good and the bad pages (a browser launch is slow)."""
    _require_browser()
    site = make_site(tmp_path_factory.mktemp("site"))
    make_bad_pages(site)
    return bc.check_site(site, chromium=CHROMIUM, timeout_s=20)


def _subset(rep: bc.SiteReport, pages) -> bc.SiteReport:
    return bc.SiteReport(html_dir=rep.html_dir, pages=[p for p in rep.pages if p.page in pages])


def test_every_page_is_opened(site_report):
    assert sorted(p.page for p in site_report.pages) == sorted(
        ["a.html", "b.html", "bad_img.html", "bad_link.html", "bad_anchor.html", "bad_js.html"])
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


def test_cli_exit_codes(tmp_path):
    _require_browser()
    out = subprocess.run([sys.executable, "-m", "thzuur_lib.browsercheck", str(tmp_path / "nope")],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and "not a directory" in out.stderr
    site = make_site(tmp_path / "site", img="_images/missing.png")
    (site / "b.html").unlink()
    out = subprocess.run([sys.executable, "-m", "thzuur_lib.browsercheck", str(site)],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 1, out.stdout + out.stderr
    assert "missing.png" in out.stdout and "b.html does not exist" in out.stdout
