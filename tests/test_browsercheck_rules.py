"""The layout rules of the browser check (tools/pagelayout.py) on small static pages.

One good page passes every rule; each bad page breaks exactly one rule and
fails on it alone.  The pages copy the markup that jupyter-book 1.x, myst-nb,
sphinx-proof and Sphinx emit (an ``article.bd-article`` column of 680 px,
``div.cell_input`` cells, ``details`` for ``hide-input``, ``figure`` /
``figcaption`` / ``caption-number``, ``xref`` for an unresolved reference), and
the book's own MathJax typesets the equations, so the widths are real.
"""
from __future__ import annotations

import pytest

from setups import ROOT, load_tool
from test_browser import make_site

bc = load_tool("browsercheck")
pl = bc.pagelayout

pytestmark = pytest.mark.browser  # skipped without Chromium, see conftest.py

PAGE = """<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>{title}</title>
<script>window.MathJax = {{tex: {{inlineMath: [['\\\\(', '\\\\)']]}}}};</script>
<script defer src="_static/mathjax/tex-chtml.js"></script>{head}
</head><body>
<header><img src="_images/red.png" alt="logo" width="200" height="40"></header>
<article class="bd-article" style="width: 680px; font-size: 16px">
<section id="top"><h1>{title}</h1>
{body}
</section></article></body></html>
"""


def cell(lines: list, hidden: bool = False) -> str:
    """A myst-nb code cell; ``hidden`` folds its input as ``hide-input`` does."""
    pre = ('<div class="cell_input docutils container"><div class="highlight-ipython3 notranslate">'
           '<div class="highlight"><pre><span></span>' + "\n".join(lines) + "\n</pre></div></div></div>")
    if hidden:
        pre = ('<details class="admonition hide above-input"><summary aria-label="Toggle hidden '
               'content"><p class="collapsed admonition-title">Show code cell source</p></summary>'
               + pre + "</details>")
    return f'<div class="cell docutils container">{pre}</div>'


def figure(caption: str | None = "A red square.", number: bool = True) -> str:
    img = '<img alt="fig" src="_images/red.png" width="300" height="200">'
    if caption is None:
        return f'<div class="cell_output docutils container">{img}</div>'
    num = '<span class="caption-number">Fig. 1 </span>' if number else ""
    return (f'<figure class="align-default" id="fig-red">{img}<figcaption><p>{num}'
            f'<span class="caption-text">{caption}</span></p></figcaption></figure>')


WIDE_TEX = " + ".join(f"a_{{{i}}} b_{{{i}}}" for i in range(1, 41))
NARROW = '<div class="math notranslate nohighlight">\\[x = \\sum_{n=1}^N \\ln(1 + y_n)\\]</div>'
WIDE = f'<div class="math notranslate nohighlight" id="equation-wide">\\[z = {WIDE_TEX}\\]</div>'
TABLE = ("<table class=\"table\"><tr>" + "".join(f"<td>column_{i}_value</td>" for i in range(30))
         + "</tr></table>")

GOOD = "\n".join([
    "<p>Prose with a dash - just one - and a list:</p>",
    '<ul class="simple"><li><p>one</p></li><li><p>two</p></li></ul>',
    cell([f"x{i} = {i}" for i in range(25)]),                       # 25 lines: allowed
    cell(['glue("a", 1, display=False)'] * 40, hidden=True),       # folded away
    cell(["import numpy as np", "# this line mentions nothing glued", "y = np.glue_free(1)"]),
    NARROW,
    f'<div style="overflow-x: auto">{WIDE}</div>',                 # wide, but scrolls
    f'<div class="pst-scrollable-table-container" style="overflow-x: auto">{TABLE}</div>',
    figure(),
    '<div class="cell_output"><div class="widget-subarea"><div class="jupyter-widgets">'
    '<img src="_images/red.png" width="400" height="300"></div></div></div>',
    '<p><img src="_images/red.png" width="16" height="16" alt="icon"> an icon</p>',
    '<div class="proof algorithm admonition" id="alg-1"><p class="admonition-title">'
    '<span class="caption-number">Algorithm 1 </span> (MSEE-Seq)</p></div>',
    '<p>See <a class="reference internal" href="#top"><span class="std std-ref">the top</span></a>'
    ' and <a class="reference internal" href="#alg-1">Algorithm 1</a>; glossary '
    '<a class="reference internal" href="#top"><span class="xref std std-term">MSEE</span></a>.</p>',
])

BAD = {  # page -> (body, the rule it breaks, a phrase of the failure)
    "bad_code.html": (cell([f"x{i} = {i}" for i in range(26)]), "code", "26 lines"),
    "bad_glue.html": (cell(["v = 2.0", 'glue("v", v, display=False)']), "glue", 'glue("v"'),
    "bad_math.html": (WIDE, "wide", "display equation"),
    "bad_table.html": (TABLE, "wide", "table"),
    "bad_list.html": ("<p>The runs: - MSEE-Seq converged - MSEE-MI converged - MASR-Seq did not</p>",
                      "lists", "MSEE-Seq"),
    "bad_list2.html": ("<p>- The highest flight power is 180 W. - C9 is slack at 300 W.</p>",
                       "lists", "C9 is slack"),
    "bad_rawmd.html": ("<p>| drop | MSEE | |---|---| | seed 0 | 49.04 |</p>", "rawmd", "seed 0"),
    "bad_rawmd2.html": ("<p>| users | C3 |\n|\u2014|\u2014|\n| UE1 | either |</p>", "rawmd", "UE1"),
    "bad_image.html": (figure(caption=None), "captions", "without a caption"),
    "bad_number.html": (figure(number=False), "captions", "without a number"),
    "bad_ref.html": ('<p>As in <span class="xref std std-ref">ch-nowhere</span>.</p>', "refs",
                     "ch-nowhere"),
    "bad_prf_ref.html": ('<p>By <code class="xref prf prf-ref docutils literal notranslate">'
                         '<span class="pre">lem-nowhere</span></code>.</p>', "refs", "lem-nowhere"),
    "bad_cite.html": ('<p>See <span class="bibtex-citation" id="id1">[]</span>.</p>', "refs",
                      "citation"),
}


@pytest.fixture(scope="module")
def rules_report(tmp_path_factory, chromium):
    site = make_site(tmp_path_factory.mktemp("rules"))
    (site / "_static" / "layout.css").write_text((ROOT / "book" / "_static" / "layout.css").read_text())
    pages = {"good.html": PAGE.format(title="Good", head="", body=GOOD)}
    for name, (body, _rule, _phrase) in BAD.items():
        pages[name] = PAGE.format(title=name, head="", body=body)
    # the book's CSS gives the same wide equation and a wide output table a scroll container
    css = '\n<link rel="stylesheet" href="_static/layout.css">'
    pages["css_math.html"] = PAGE.format(title="CSS", head=css, body=WIDE + "\n"
                                         + f'<div class="cell_output">{TABLE}</div>')
    for name, html in pages.items():
        (site / name).write_text(html)
    rep = bc.check_site(site, chromium=chromium, timeout_s=20, pages=sorted(pages))
    return {p.page: p for p in rep.pages}, rep


def test_good_page_passes_every_rule_and_is_counted(rules_report):
    pages, _ = rules_report
    good = pages["good.html"]
    assert good.ok, good.failures
    lay = good.layout
    assert lay.code_lines == 25 + 3 and lay.longest_cell == 25 and lay.glue_lines == 0
    assert (lay.figures, lay.captioned, lay.pseudocode) == (1, 1, 1)
    assert lay.images == 1 and lay.widget_images == 1  # the logo and the icon are no content
    assert (lay.wide_math, lay.wide_tables) == (1, 1)  # both sit in scroll containers
    assert good.n_typeset >= 2


@pytest.mark.parametrize("name", sorted(BAD))
def test_each_bad_page_fails_its_rule_alone(rules_report, name):
    pages, _ = rules_report
    _body, rule, phrase = BAD[name]
    page = pages[name]
    assert not page.ok
    assert all(f.startswith(f"{rule}: ") for f in page.failures), page.failures
    assert any(phrase in f for f in page.failures), page.failures
    assert len(getattr(page.layout, rule)) == 1


def test_wide_failure_says_how_wide(rules_report):
    pages, _ = rules_report
    (msg,) = pages["bad_math.html"].layout.wide
    need, avail = (int(w) for w in __import__("re").findall(r"(\d+) px", msg))
    assert need > avail and 600 <= avail <= 680, msg


def test_the_book_css_gives_wide_math_and_tables_a_scroll_container(rules_report):
    pages, _ = rules_report
    page = pages["css_math.html"]
    assert page.ok, page.failures
    assert (page.layout.wide_math, page.layout.wide_tables) == (1, 1)


def test_counts_table_lists_every_page_and_the_failing_rules(rules_report):
    _, rep = rules_report
    table = rep.counts_table()
    for name in ["good.html", *BAD]:
        assert any(line.startswith(name) for line in table.splitlines()), name
    assert "rule code (visible code cell over 25 lines): 1 failure(s) on 1 page(s): bad_code.html" in table
    assert "rule refs (unresolved reference): 3 failure(s) on 3 page(s)" in table
    assert "rule lists (collapsed list (several '- ' items in one paragraph)): 2 failure(s)" in table
    good_row = next(line for line in table.splitlines() if line.startswith("good.html"))
    assert good_row.rstrip().endswith("-")


def test_strict_math_fails_a_wide_equation_that_scrolls(tmp_path, chromium):
    site = make_site(tmp_path / "site")
    (site / "scroll.html").write_text(PAGE.format(title="Scroll", head="",
                                                  body=f'<div style="overflow-x: auto">{WIDE}</div>'))
    lenient = bc.check_site(site, chromium=chromium, timeout_s=20, pages=["scroll.html"])
    assert lenient.ok and lenient.pages[0].layout.wide_math == 1
    strict = bc.check_site(site, chromium=chromium, timeout_s=20, pages=["scroll.html"],
                           strict_math=True)
    (fail,) = strict.failures
    assert fail.startswith("scroll.html: wide: display equation") and "it scrolls" in fail


def test_a_fold_is_measured_open(tmp_path, chromium):
    """An equation in a dropdown solution is measured as the reader who opens it sees it,
    while a folded code cell does not count as visible code."""
    site = make_site(tmp_path / "site")
    body = ('<div class="solution dropdown admonition toggle toggle-hidden" id="sol">'
            '<p class="admonition-title">Solution</p><section>' + WIDE + "</section></div>"
            '<style>.toggle-hidden > :not(.admonition-title) {display: none}</style>'
            + cell(["x = 1"] * 30, hidden=True))
    (site / "fold.html").write_text(PAGE.format(title="Fold", head="", body=body))
    rep = bc.check_site(site, chromium=chromium, timeout_s=20, pages=["fold.html"])
    (page,) = rep.pages
    assert page.layout.code_lines == 0
    assert len(page.layout.wide) == 1 and not page.ok


def test_layout_rules_can_be_skipped(tmp_path, chromium):
    site = make_site(tmp_path / "site")
    (site / "bad.html").write_text(PAGE.format(title="Bad", head="", body=BAD["bad_glue.html"][0]))
    rep = bc.check_site(site, chromium=chromium, timeout_s=20, pages=["bad.html"], layout=False)
    assert rep.ok and rep.pages[0].layout is None and rep.counts_table() == ""
