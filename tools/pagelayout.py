"""The book's layout rules, measured in a rendered page (used by ``tools/browsercheck.py``).

A page of the built book fails a rule when, in headless Chromium at
1280x900 and after MathJax has typeset it:

``code``
    a code cell's input is visible without a click (not folded away by
    ``hide-input``) and has more than :data:`MAX_CODE_LINES` lines;
``glue``
    a visible code cell's input has a ``glue(`` line (bookkeeping: a cell that
    glues belongs in a ``remove-cell``);
``wide``
    a display equation (``mjx-container[display=true]``) or a table is wider
    than its column and no element between it and the article scrolls
    horizontally (``overflow-x: auto`` or ``scroll``): it is clipped or runs
    into the margin.  Wide ones that do scroll are counted (``wide math``,
    ``wide tables``); with ``strict_math`` a display equation wider than its
    column fails even when it scrolls (the book's aim: no equation needs a
    scroll bar);
``lists``
    a paragraph holds several ``- `` items run together, starting like a list
    (at the paragraph's start, or after a colon or a full stop): a generated
    Markdown list that rendered as one paragraph;
``rawmd``
    a paragraph shows Markdown table syntax as text (two cells of a
    ``|---|---|`` separator row, or their smart-quoted ``|—|—|``): a
    generated table glued through an inline role, rendered as one paragraph
    instead of a table;
``captions``
    an image of the page's content is not inside a ``figure`` with a
    ``figcaption``, or the caption has no number (logos and icons, outside
    the article or at most 48 px, and the images of ipywidgets are not
    content images);
``refs``
    an unresolved cross-reference: Sphinx leaves an element of class
    ``xref`` outside any link (``{ref}``, ``{numref}``, ``{doc}``, ``{eq}``
    and sphinx-proof's ``{prf:ref}`` all do), sphinxcontrib-bibtex an empty
    citation ``[]``, and some roles a literal ``??``.

Code cells are measured as the page opens (a folded ``hide-input`` cell is
not visible); everything else with every fold open (folded cells, dropdown
solutions), since a reader who opens one meets what is inside.

Each page also gets counts: visible code lines and glue lines, the longest
visible cell, figures, captioned figures, pseudocode blocks (sphinx-proof's
``prf:algorithm``), content images, widget images, and the wide equations
and tables that do sit in a scroll container.
"""
from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["MAX_CODE_LINES", "RULES", "LAYOUT_JS", "Layout", "layout_from"]

#: longest code cell a reader may meet without a click
MAX_CODE_LINES = 25

#: rule name -> what a failure means
RULES = {
    "code": f"visible code cell over {MAX_CODE_LINES} lines",
    "glue": "visible glue( line in a code cell",
    "wide": "display equation or table wider than its column, no scroll container",
    "lists": "collapsed list (several '- ' items in one paragraph)",
    "rawmd": "raw Markdown table shown as text",
    "captions": "image without a numbered caption",
    "refs": "unresolved reference",
}

LAYOUT_JS = r"""
() => {
  const root = document.querySelector('article.bd-article') || document.querySelector('main')
               || document.querySelector('[role="main"]') || document.body;
  const visible = el => (el.checkVisibility ? el.checkVisibility({checkVisibilityCSS: true})
                                            : el.getClientRects().length > 0);
  const snippet = (s, n = 100) => s.replace(/\s+/g, ' ').trim().slice(0, n);
  const out = {cells: [], wide: [], scrolled: [], lists: [], rawmd: [], images: [], widget_images: 0,
               figures: 0, captioned: 0, algorithms: 0, refs: []};

  // code cells: myst-nb's div.cell_input; folded (hide-input) ones are not visible
  for (const inp of root.querySelectorAll('div.cell_input')) {
    if (!visible(inp)) continue;
    const pre = inp.querySelector('pre');
    if (!pre) continue;
    const lines = pre.textContent.replace(/\n+$/, '').split('\n');
    out.cells.push({lines: lines.length, first: snippet(lines[0], 60),
                    glue: lines.filter(l => /(^|[^\w.])glue\s*\(/.test(l)).map(l => snippet(l, 90))});
  }

  // the rest is measured with every fold open (hide-input cells, dropdown solutions):
  // a reader who opens one meets what is inside
  root.querySelectorAll('details').forEach(d => { d.open = true; });
  root.querySelectorAll('.toggle-hidden').forEach(e => e.classList.remove('toggle-hidden'));

  // wide display math and tables: is the content wider than its column, and does
  // something between it and the article scroll?
  const blockOf = el => {
    for (let a = el.parentElement; a && a !== document.body; a = a.parentElement) {
      const d = getComputedStyle(a).display;
      if (['block', 'flow-root', 'list-item', 'table-cell', 'flex', 'grid'].includes(d)) return a;
    }
    return root;
  };
  const scrolls = (el) => {
    for (let a = el; a && a !== root && a !== document.body; a = a.parentElement) {
      const o = getComputedStyle(a).overflowX;
      if (o === 'auto' || o === 'scroll') return true;
    }
    return false;
  };
  const measure = (content, box, what, text) => {
    const need = Math.max(content.getBoundingClientRect().width, content.scrollWidth);
    const cs = getComputedStyle(box);
    const avail = box.clientWidth - parseFloat(cs.paddingLeft) - parseFloat(cs.paddingRight);
    if (need <= avail + 1) return;
    const item = {what: what, need: Math.round(need), avail: Math.round(avail), text: text};
    if (scrolls(content)) { out.scrolled.push(item); return; }
    out.wide.push(item);
  };
  for (const mj of root.querySelectorAll('mjx-container[display="true"]')) {
    if (!visible(mj)) continue;
    const m = mj.querySelector('mjx-math') || mj;
    const holder = mj.closest('.math') || mj;
    const tex = (holder.getAttribute('id') || '') + ' ' +
                ((mj.querySelector('mjx-assistive-mml') || mj).textContent || '');
    measure(m, getComputedStyle(mj).display === 'block' ? mj : blockOf(mj), 'display equation',
            snippet(tex, 80));
  }
  for (const t of root.querySelectorAll('table')) {
    if (!visible(t) || t.closest('mjx-container')) continue;
    measure(t, blockOf(t), 'table', snippet(t.textContent, 80));
  }

  // collapsed lists: several "- " items in one paragraph (math and code left out)
  for (const p of root.querySelectorAll('p')) {
    if (p.closest('pre, code, script')) continue;
    const c = p.cloneNode(true);
    c.querySelectorAll('mjx-container, .math, code, script').forEach(e => e.remove());
    const t = c.textContent.replace(/\s+/g, ' ').trim();
    // several "- " items, and the run starts like a list: at the paragraph's start or
    // after a colon or a sentence's end (a dash inside a sentence - like this - is prose)
    const items = (t.match(/(?:^|\s)- (?=\S)/g) || []).length;
    const listy = /^- \S/.test(t) || /[:.;!?]\s+- \S/.test(t);
    if (items >= 2 && listy) out.lists.push(snippet(t, 120));
    // a Markdown table that rendered as text: two cells of its separator row, |---|---|
    // (Sphinx's smart quotes turn "---" into an em dash, "--" into an en dash)
    if (/\|\s*:?(?:-{3,}|[\u2013\u2014]-*):?\s*\|\s*:?(?:-{3,}|[\u2013\u2014]-*):?\s*\|/.test(t))
      out.rawmd.push(snippet(t, 120));
  }

  // images: content images need a figure with a numbered caption
  for (const img of root.querySelectorAll('img')) {
    if (img.closest('.widget-subarea, .jupyter-widgets, .jupyter-widget, .widget-image')) {
      out.widget_images += 1; continue;
    }
    // an icon is shown small; an image in a folded part has no box, so its own size counts
    const box = img.getBoundingClientRect();
    const w = box.width || img.naturalWidth, h = box.height || img.naturalHeight;
    if (w > 0 && h > 0 && w <= 48 && h <= 48) continue;
    if (img.closest('.logo, .navbar-brand, nav, header, footer')) continue;
    const fig = img.closest('figure');
    const cap = fig && fig.querySelector('figcaption');
    const src = (img.getAttribute('src') || '').split('/').pop().slice(0, 60);
    out.images.push({src: src, caption: !!(cap && cap.textContent.trim()),
                     number: !!(cap && cap.querySelector('.caption-number'))});
  }
  out.figures = root.querySelectorAll('figure').length;
  out.captioned = Array.from(root.querySelectorAll('figure'))
                       .filter(f => { const c = f.querySelector('figcaption');
                                      return c && c.textContent.trim(); }).length;
  out.algorithms = root.querySelectorAll('div.proof.algorithm').length;

  // unresolved references
  for (const x of root.querySelectorAll('.xref')) {
    if (!x.closest('a')) out.refs.push(snippet(x.textContent, 60) + ' (' + x.className.split(' ')
                                       .filter(c => c !== 'xref' && c !== 'docutils' && c !== 'literal'
                                               && c !== 'notranslate').join(' ') + ')');
  }
  for (const c of root.querySelectorAll('.bibtex-citation')) {
    if (!c.closest('a') && !c.querySelector('a')) out.refs.push('citation ' + snippet(c.textContent, 40));
  }
  const walker = document.createTreeWalker(root, NodeFilter.SHOW_TEXT, {acceptNode: n =>
      n.parentElement.closest('pre, code, script, style, mjx-container, .cell_output')
        ? NodeFilter.FILTER_REJECT : NodeFilter.FILTER_ACCEPT});
  for (let n = walker.nextNode(); n; n = walker.nextNode()) {
    if (/\?\?/.test(n.textContent)) out.refs.push('"??" in ' + snippet(n.parentElement.textContent, 60));
  }
  return out;
}
"""


@dataclass
class Layout:
    """The layout failures of one page, by rule, and its counts."""

    code: list = field(default_factory=list)
    glue: list = field(default_factory=list)
    wide: list = field(default_factory=list)
    lists: list = field(default_factory=list)
    rawmd: list = field(default_factory=list)
    captions: list = field(default_factory=list)
    refs: list = field(default_factory=list)
    code_lines: int = 0
    glue_lines: int = 0
    longest_cell: int = 0
    figures: int = 0
    captioned: int = 0
    pseudocode: int = 0
    images: int = 0
    widget_images: int = 0
    wide_math: int = 0
    wide_tables: int = 0

    def failures(self) -> list:
        """``'<rule>: <what>'`` for every failure, in the order of :data:`RULES`."""
        return [f"{rule}: {item}" for rule in RULES for item in getattr(self, rule)]

    def counts(self) -> dict:
        return {"code lines": self.code_lines, "glue lines": self.glue_lines,
                "longest cell": self.longest_cell, "figures": self.figures,
                "captioned": self.captioned, "pseudocode": self.pseudocode,
                "images": self.images, "widget images": self.widget_images,
                "wide math": self.wide_math, "wide tables": self.wide_tables}


def layout_from(res: dict, max_lines: int = MAX_CODE_LINES, strict_math: bool = False) -> Layout:
    """The :class:`Layout` of one page from what :data:`LAYOUT_JS` returned.

    ``strict_math``: a display equation wider than its column fails even when
    it sits in a scroll container."""
    lay = Layout()
    cells = res.get("cells", [])
    lay.code_lines = sum(c["lines"] for c in cells)
    lay.longest_cell = max((c["lines"] for c in cells), default=0)
    lay.code = [f"a visible code cell of {c['lines']} lines (at most {max_lines}), "
                f"starting {c['first']!r}" for c in cells if c["lines"] > max_lines]
    lay.glue = [f"visible glue line {g!r}" for c in cells for g in c["glue"]]
    lay.glue_lines = len(lay.glue)
    lay.wide = [f"{w['what']} {w['need']} px wide in a {w['avail']} px column, no scroll "
                f"container: {w['text']!r}" for w in res.get("wide", [])]
    scrolled = res.get("scrolled", [])
    lay.wide_math = sum(w["what"] == "display equation" for w in scrolled)
    lay.wide_tables = sum(w["what"] == "table" for w in scrolled)
    if strict_math:
        lay.wide += [f"display equation {w['need']} px wide in a {w['avail']} px column (it "
                     f"scrolls; split it): {w['text']!r}" for w in scrolled
                     if w["what"] == "display equation"]
    lay.lists = [f"paragraph with several '- ' items: {t!r}" for t in res.get("lists", [])]
    lay.rawmd = [f"paragraph with a Markdown table as text: {t!r}" for t in res.get("rawmd", [])]
    imgs = res.get("images", [])
    lay.images = len(imgs)
    lay.widget_images = int(res.get("widget_images", 0))
    lay.captions = ([f"image without a caption: {i['src']}" for i in imgs if not i["caption"]]
                    + [f"figure caption without a number: {i['src']}" for i in imgs
                       if i["caption"] and not i["number"]])
    lay.figures = int(res.get("figures", 0))
    lay.captioned = int(res.get("captioned", 0))
    lay.pseudocode = int(res.get("algorithms", 0))
    lay.refs = [f"unresolved reference {r}" for r in dict.fromkeys(res.get("refs", []))]
    return lay
