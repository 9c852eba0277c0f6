"""Check a built HTML site in a real (headless) browser.

``check_site(html_dir)`` serves ``html_dir`` on 127.0.0.1 (``http.server`` in
a thread, free port), opens **every** ``.html`` page in headless Chromium via
Playwright, and reports for each page:

* JavaScript errors (uncaught exceptions, ``console.error`` messages);
* math that MathJax did not typeset (a page with ``class="math"`` elements
  must have ``mjx-container`` elements and no ``mjx-merror``);
* images that do not load (``naturalWidth == 0`` after loading);
* internal links that do not resolve: the target file must exist and, for
  ``page.html#anchor`` or ``#anchor``, the anchor must be an ``id`` (or
  ``<a name>``) in the target page;
* stored ipywidgets views that the widget manager did not render (a page
  with ``application/vnd.jupyter.widget-view+json`` scripts must get a
  rendered ``.widget-subarea`` for each);
* Python warnings, tracebacks and stderr streams in cell outputs (a
  ``cell_output`` block holding ``SomethingWarning:``, ``Traceback (most
  recent call last)`` or an ``output stderr`` / ``traceback`` element): a
  reader must never meet them (``outputs``); so is a Python object's repr
  anywhere on the page (``<IPython.core.display.Markdown object>``: a glued
  object shown through the wrong role, ``{glue:text}`` for a ``Markdown``);
* the book's layout rules (``tools/pagelayout.py``, ``layout``): no visible
  code cell over 25 lines, no visible ``glue(`` line, no display equation or
  table wider than its column outside a scroll container, no collapsed list,
  no image without a numbered caption, no unresolved reference; with per-page
  counts (visible code and glue lines, figures, captions, pseudocode blocks,
  images), printed as a table (``SiteReport.counts_table``);
* requests to any host other than the local server, on every page: they are
  blocked (the site must work offline: the book ships its own MathJax and its
  own widget manager) and each is a failure (``external``).
  ``strict_external=False`` (``--allow-external``) lists them as notes only.

Command line::

    python tools/browsercheck.py _build/html [--chromium /usr/bin/chromium] [--no-layout]

exits 1 and lists the failures if any page fails; it prints the per-page
counts after the failures.  Pages are opened at 1280x900 (``VIEWPORT``).

Needs ``playwright`` (pip) and a Chromium binary (Debian: ``apt-get install
chromium``); Playwright's own browser download (``playwright install``) is
not used.
"""
from __future__ import annotations

import argparse
import contextlib
import functools
import http.server
import os
import re
import socket
import sys
import threading
import time
from dataclasses import dataclass, field
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urljoin, urlsplit


def _load_sibling(name: str):
    """``tools/<name>.py`` as a module (the tools are files, not a package)."""
    import importlib.util

    key = f"thzuur_tools_{name}"
    if key not in sys.modules:
        spec = importlib.util.spec_from_file_location(key, Path(__file__).with_name(f"{name}.py"))
        mod = importlib.util.module_from_spec(spec)
        sys.modules[key] = mod
        spec.loader.exec_module(mod)
    return sys.modules[key]


pagelayout = _load_sibling("pagelayout")

__all__ = ["PageReport", "SiteReport", "check_site", "main", "CHROMIUM_ARGS", "VIEWPORT"]

#: the reader's window: the layout rules are measured at this size
VIEWPORT = {"width": 1280, "height": 900}

CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]

_SKIP_SCHEMES = ("mailto:", "javascript:", "data:", "tel:", "ftp:")

_WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"

#: console.error messages that are known to be harmless, with the reason; they
#: are listed as notes, not failures
KNOWN_BENIGN = {
    "Got invalid theme mode": "pydata-sphinx-theme logs this on a reader's first visit "
                              "(no light/dark mode stored yet) and falls back to 'auto'",
}


# ------------------------------------------------------------- static parse
class _Links(HTMLParser):
    """Collects hrefs of <a> and the ids / names of a page."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.hrefs: list[str] = []
        self.ids: set[str] = set()
        self.math = 0
        self.widget_views = 0

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if a.get("id"):
            self.ids.add(a["id"])
        if tag == "a":
            if a.get("name"):
                self.ids.add(a["name"])
            if a.get("href") is not None:
                self.hrefs.append(a["href"])
        cls = (a.get("class") or "").split()
        if "math" in cls:
            self.math += 1
        if tag == "script" and a.get("type") == _WIDGET_VIEW:
            self.widget_views += 1


_VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source",
         "track", "wbr"}
_OUTPUT_CLASSES = ("cell_output", "output_area")
_BAD_OUTPUT = re.compile(r"\b[A-Z]\w*Warning: |Traceback \(most recent call last\)")
#: An object's default repr as HTML shows it: ``<IPython.core.display.Markdown object>``,
#: ``<Figure size 640x480 with 1 Axes>``, ``<... object at 0x7f...>``
_REPR = re.compile(r"&lt;(?:[A-Za-z_][\w.]*\.\w+ object(?: at 0x[0-9a-f]+)?|Figure size [^&]*)&gt;")


class _Outputs(HTMLParser):
    """Text of each cell output block of a page, and its stderr / traceback elements."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack: list[str] = []
        self.inside: int | None = None
        self.buf: list[str] = []
        self.blocks: list[str] = []
        self.streams: list[str] = []
        self._stream: int | None = None
        self._sbuf: list[str] = []

    def handle_starttag(self, tag, attrs):
        if tag in _VOID:
            return
        cls = (dict(attrs).get("class") or "").split()
        self.stack.append(tag)
        if self.inside is None and any(c in cls for c in _OUTPUT_CLASSES):
            self.inside, self.buf = len(self.stack), []
        elif self.inside is not None and self._stream is None and (
                "stderr" in cls or "traceback" in cls):
            self._stream, self._sbuf = len(self.stack), []

    def handle_endtag(self, tag):
        if tag in _VOID or tag not in self.stack:
            return
        while self.stack and self.stack.pop() != tag:
            pass
        if self._stream is not None and len(self.stack) < self._stream:
            self.streams.append("".join(self._sbuf).strip())
            self._stream = None
        if self.inside is not None and len(self.stack) < self.inside:
            self.blocks.append("".join(self.buf))
            self.inside = None

    def handle_data(self, data):
        if self.inside is not None:
            self.buf.append(data)
        if self._stream is not None:
            self._sbuf.append(data)


def _check_outputs(page: Path) -> list[str]:
    """Warnings, tracebacks and stderr streams in the cell outputs of ``page``, and
    object reprs anywhere on it."""
    p = _Outputs()
    html = page.read_text(encoding="utf-8", errors="replace")
    p.feed(html)
    found = [f"stderr/traceback output: {t[:160]!r}" for t in p.streams]
    for text in p.blocks:
        for m in _BAD_OUTPUT.finditer(text):
            line_start = text.rfind("\n", 0, m.start()) + 1
            line_end = text.find("\n", m.end())
            line = text[line_start:line_end if line_end >= 0 else None].strip()
            found.append(f"warning or traceback in a cell output: {line[:160]!r}")
    for m in _REPR.finditer(html):
        found.append(f"an object's repr on the page: {m.group(0)[:160]!r}")
    return list(dict.fromkeys(found))


@functools.lru_cache(maxsize=None)
def _parse(path: str) -> _Links:
    p = _Links()
    p.feed(Path(path).read_text(encoding="utf-8", errors="replace"))
    return p


def _check_links(root: Path, page: Path) -> list[str]:
    """Internal links of ``page`` that do not resolve (files and anchors)."""
    failures = []
    rel_page = page.relative_to(root).as_posix()
    base = "http://site/" + rel_page
    for href in _parse(str(page)).hrefs:
        h = href.strip()
        if not h or h.lower().startswith(_SKIP_SCHEMES):
            continue
        url = urlsplit(urljoin(base, h))
        if url.scheme not in ("http", "https") or url.netloc != "site":
            continue  # external link: not checked offline
        target_rel = unquote(url.path.lstrip("/"))
        target = root / target_rel
        if target_rel == "" or url.path.endswith("/"):
            target = target / "index.html"
        try:
            target.resolve().relative_to(root.resolve())
        except ValueError:
            failures.append(f"link {href!r} leaves the site directory")
            continue
        if not target.exists():
            failures.append(f"link {href!r}: {target.relative_to(root).as_posix()} does not exist")
            continue
        frag = unquote(url.fragment)
        if frag and target.suffix in (".html", ".htm") and frag not in _parse(str(target)).ids:
            failures.append(f"link {href!r}: no anchor #{frag} in {target.relative_to(root).as_posix()}")
    return failures


# --------------------------------------------------------------- reporting
@dataclass
class PageReport:
    """What went wrong on one page (empty lists when nothing did)."""

    page: str
    js_errors: list = field(default_factory=list)
    math: list = field(default_factory=list)
    images: list = field(default_factory=list)
    links: list = field(default_factory=list)
    widgets: list = field(default_factory=list)
    outputs: list = field(default_factory=list)
    external: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    layout: object = None  # pagelayout.Layout, or None when the layout rules did not run
    n_math: int = 0
    n_typeset: int = 0
    n_images: int = 0
    n_widgets: int = 0
    n_widgets_rendered: int = 0
    seconds: float = 0.0

    @property
    def failures(self) -> list:
        return ([f"JS error: {e}" for e in self.js_errors] + [f"math: {e}" for e in self.math]
                + [f"image: {e}" for e in self.images] + [f"link: {e}" for e in self.links]
                + [f"widgets: {e}" for e in self.widgets]
                + [f"output: {e}" for e in self.outputs]
                + (self.layout.failures() if self.layout is not None else []))

    @property
    def ok(self) -> bool:
        return not self.failures


@dataclass
class SiteReport:
    """All pages of a site."""

    html_dir: str
    pages: list = field(default_factory=list)
    strict_external: bool = True
    seconds: float = 0.0

    @property
    def failures(self) -> list:
        out = []
        for p in self.pages:
            out += [f"{p.page}: {f}" for f in p.failures]
            if self.strict_external:
                out += [f"{p.page}: external request {u} (blocked: the site must work offline)"
                        for u in p.external]
        return out

    @property
    def ok(self) -> bool:
        return not self.failures

    @property
    def external(self) -> dict:
        """``{url: [pages]}`` of blocked requests to other hosts."""
        ext: dict = {}
        for p in self.pages:
            for u in p.external:
                ext.setdefault(u, []).append(p.page)
        return ext

    def summary(self) -> str:
        n_math = sum(p.n_math > 0 for p in self.pages)
        n_img = sum(p.n_images for p in self.pages)
        n_wid = sum(p.n_widgets for p in self.pages)
        n_ext = sum(len(p.external) for p in self.pages)
        lines = [f"browser check of {self.html_dir}: {len(self.pages)} pages, "
                 f"{n_math} with math, {n_img} images, {n_wid} widget views, "
                 f"{n_ext} outside request(s), {self.seconds:.1f} s: "
                 + ("OK" if self.ok else f"{len(self.failures)} FAILURE(S)")]
        lines += [f"  FAIL {f}" for f in self.failures]
        benign = sorted({n for p in self.pages for n in p.notes})
        lines += [f"  note: known harmless console message {n!r}" for n in benign]
        if not self.strict_external:
            for u, pages in sorted(self.external.items()):
                lines.append(f"  note: blocked external request {u} ({len(pages)} page(s), "
                             f"e.g. {pages[0]})")
        return "\n".join(lines)

    __str__ = summary

    def counts_table(self) -> str:
        """Per-page counts of the layout rules, one row per page and a total row, and
        the number of pages failing each rule."""
        pages = [p for p in self.pages if p.layout is not None]
        if not pages:
            return ""
        keys = list(pages[0].layout.counts())
        w = max(len(p.page) for p in pages + [PageReport(page="total")])
        head = f"{'page':<{w}}" + "".join(f"{k:>{max(len(k), 4) + 2}}" for k in keys) + "  failing rules"
        rows = [head]
        for p in pages:
            c = p.layout.counts()
            bad = ", ".join(f"{r} {len(getattr(p.layout, r))}" for r in pagelayout.RULES
                            if getattr(p.layout, r))
            rows.append(f"{p.page:<{w}}" + "".join(f"{c[k]:>{max(len(k), 4) + 2}}" for k in keys)
                        + f"  {bad or '-'}")
        tot = {k: (max if k == "longest cell" else sum)(p.layout.counts()[k] for p in pages)
               for k in keys}
        rows.append(f"{'total':<{w}}" + "".join(f"{tot[k]:>{max(len(k), 4) + 2}}" for k in keys))
        for rule, what in pagelayout.RULES.items():
            failing = [p.page for p in pages if getattr(p.layout, rule)]
            n = sum(len(getattr(p.layout, rule)) for p in pages)
            rows.append(f"rule {rule} ({what}): {n} failure(s) on {len(failing)} page(s)"
                        + (f": {', '.join(failing)}" if failing else ""))
        return "\n".join(rows)


# ------------------------------------------------------------------ server
class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):  # keep test output clean
        pass


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def _serve(directory: Path):
    handler = functools.partial(_QuietHandler, directory=str(directory))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", _free_port()), handler)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{httpd.server_address[1]}/"
    finally:
        httpd.shutdown()
        httpd.server_close()
        thread.join(timeout=5)


# ------------------------------------------------------------------ browser
_IMAGES_JS = """
async () => {
  const imgs = Array.from(document.images);
  for (const img of imgs) { img.loading = 'eager'; }
  await Promise.all(imgs.map(img => img.complete ? null : new Promise(r => {
      img.addEventListener('load', r, {once: true});
      img.addEventListener('error', r, {once: true});
      setTimeout(r, 5000); })));
  return imgs.map(img => ({src: img.getAttribute('src') || '', ok: img.complete && img.naturalWidth > 0}));
}
"""

_MATH_JS = """
async (timeoutMs) => {
  // called after the load event: deferred scripts (Sphinx loads MathJax with
  // defer) have run, so a missing MathJax.startup after a short grace means
  // MathJax never loaded
  const t0 = Date.now();
  while (!(window.MathJax && MathJax.startup && MathJax.startup.promise)) {
    if (Date.now() - t0 > Math.min(timeoutMs, 1500)) return {loaded: false};
    await new Promise(r => setTimeout(r, 50));
  }
  await Promise.race([MathJax.startup.promise, new Promise(r => setTimeout(r, timeoutMs))]);
  const maths = Array.from(document.querySelectorAll('.math'));
  const untyped = maths.filter(el => !el.querySelector('mjx-container') && el.tagName !== 'MJX-CONTAINER')
                       .map(el => el.textContent.trim().slice(0, 80));
  const errs = Array.from(document.querySelectorAll('mjx-merror'))
                    .map(el => (el.getAttribute('data-mjx-error') || el.textContent).slice(0, 120));
  return {loaded: true, containers: document.querySelectorAll('mjx-container').length,
          untyped: untyped, errors: errs};
}
"""


_WIDGETS_JS = """
async ([timeoutMs, mime]) => {
  // @jupyter-widgets/html-manager renders each stored view (a <script> of
  // type widget-view+json) into a div.widget-subarea inserted before it,
  // after the window's load event
  const t0 = Date.now();
  const count = () => {
    const views = Array.from(document.querySelectorAll(`script[type="${mime}"]`));
    const done = views.filter(v => {
      const prev = v.previousElementSibling;
      return prev && prev.classList.contains('widget-subarea') && prev.querySelector('.jupyter-widgets');
    });
    return {views: views.length, rendered: done.length};
  };
  let c = count();
  while (c.rendered < c.views && Date.now() - t0 < timeoutMs) {
    await new Promise(r => setTimeout(r, 100));
    c = count();
  }
  return c;
}
"""


def _launch(chromium: str):
    if not Path(chromium).exists():
        raise FileNotFoundError(
            f"no Chromium at {chromium}: install it (Debian/Ubuntu: `apt-get install chromium`) "
            "or pass --chromium PATH; Playwright's own download (`playwright install`) is not used")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError as exc:
        raise ImportError("the browser check needs Playwright: `pip install playwright`") from exc
    pw = sync_playwright().start()
    try:
        browser = pw.chromium.launch(executable_path=chromium, args=CHROMIUM_ARGS, headless=True)
    except Exception:
        pw.stop()
        raise
    return pw, browser


def _check_page(context, base_url: str, root: Path, page_path: Path, timeout_s: float,
                rep: PageReport | None = None, layout: bool = True,
                strict_math: bool = False) -> PageReport:
    rel = page_path.relative_to(root).as_posix()
    rep = PageReport(page=rel) if rep is None else rep
    t0 = time.perf_counter()
    page = context.new_page()
    local = base_url.rstrip("/")

    def on_console(msg):
        if msg.type != "error":
            return
        url = (msg.location or {}).get("url", "") if hasattr(msg, "location") else ""
        if url and not url.startswith(local):
            return  # a blocked external resource, listed under `external`
        if "net::ERR_FAILED" in msg.text and any(u in msg.text for u in rep.external):
            return
        for pattern in KNOWN_BENIGN:
            if pattern in msg.text:
                rep.notes.append(msg.text)
                return
        rep.js_errors.append(msg.text)

    page.on("console", on_console)
    page.on("pageerror", lambda exc: rep.js_errors.append(f"uncaught {exc}"))

    def on_request_failed(req):
        if req.url.startswith(local) and not req.url.endswith("favicon.ico"):
            rep.js_errors.append(f"failed to load {req.url[len(local):]}: {req.failure}")

    page.on("requestfailed", on_request_failed)
    try:
        page.goto(base_url + rel, wait_until="load", timeout=timeout_s * 1000)
        try:
            page.wait_for_load_state("networkidle", timeout=timeout_s * 1000)
        except Exception:
            pass
        imgs = page.evaluate(_IMAGES_JS)
        rep.n_images = len(imgs)
        rep.images = [f"{i['src']} did not load (naturalWidth 0)" for i in imgs if not i["ok"]]
        rep.n_math = _parse(str(page_path)).math
        if rep.n_math:
            res = page.evaluate(_MATH_JS, timeout_s * 1000)
            if not res["loaded"]:
                rep.math.append(f"{rep.n_math} math element(s) but MathJax did not load")
            else:
                rep.n_typeset = res["containers"]
                if res["containers"] == 0:
                    rep.math.append(f"{rep.n_math} math element(s) but no mjx-container: not typeset")
                rep.math += [f"not typeset: {t!r}" for t in res["untyped"][:5]]
                rep.math += [f"MathJax error: {e!r}" for e in res["errors"][:5]]
        if _parse(str(page_path)).widget_views:
            res = page.evaluate(_WIDGETS_JS, [min(timeout_s, 5) * 1000, _WIDGET_VIEW])
            rep.n_widgets, rep.n_widgets_rendered = res["views"], res["rendered"]
            if res["rendered"] < res["views"]:
                rep.widgets.append(f"{res['views'] - res['rendered']} of {res['views']} stored "
                                   "widget view(s) not rendered (is the widget manager loaded?)")
        page.wait_for_timeout(50)
        if layout:  # after MathJax and the widgets: the page as the reader sees it
            rep.layout = pagelayout.layout_from(page.evaluate(pagelayout.LAYOUT_JS),
                                                strict_math=strict_math)
    except Exception as exc:
        rep.js_errors.append(f"could not check the page: {type(exc).__name__}: {exc}")
    finally:
        page.close()
    rep.links = _check_links(root, page_path)
    rep.outputs = _check_outputs(page_path)
    rep.seconds = time.perf_counter() - t0
    return rep


def check_site(html_dir, chromium: str = "/usr/bin/chromium", timeout_s: float = 30.0,
               strict_external: bool = True, pages: list | None = None,
               progress: bool = False, layout: bool = True,
               strict_math: bool = False) -> SiteReport:
    """Open every ``.html`` page of ``html_dir`` in headless Chromium and check it.

    Parameters
    ----------
    html_dir : str or Path
        The built site (e.g. ``_build/html``).
    chromium : str
        Path of the Chromium executable.
    timeout_s : float
        Per page: load and MathJax typesetting, s.
    strict_external : bool
        Count blocked requests to other hosts as failures (the default);
        ``False`` lists them as notes.
    pages : list of str, optional
        Only these pages (relative paths); default: every ``.html`` file.
    progress : bool
        Print one line per page.
    layout : bool
        Apply the layout rules of ``tools/pagelayout.py`` (the default) and
        count what they measure.
    strict_math : bool
        A display equation wider than its column fails even when it scrolls
        inside a scroll container (by default it is only counted).

    Returns
    -------
    SiteReport
        ``.ok``, ``.failures`` (list of str), ``.summary()``.
    """
    root = Path(html_dir).resolve()
    if not root.is_dir():
        raise FileNotFoundError(f"{html_dir} is not a directory")
    _parse.cache_clear()
    files = ([root / p for p in pages] if pages is not None else
             sorted(p for p in root.rglob("*.html") if "_static" not in p.relative_to(root).parts))
    report = SiteReport(html_dir=str(html_dir), strict_external=strict_external)
    t0 = time.perf_counter()
    pw, browser = _launch(chromium)
    try:
        with _serve(root) as base_url:
            context = browser.new_context(service_workers="block", viewport=VIEWPORT)
            local = base_url.rstrip("/")
            current: dict = {"rep": None}

            def router(route):
                url = route.request.url
                if url.startswith(local):
                    route.continue_()
                else:
                    if current["rep"] is not None:
                        current["rep"].external.append(url)
                    route.abort("blockedbyclient")

            context.route("**/*", router)
            for f in files:
                rep = PageReport(page=f.relative_to(root).as_posix())
                current["rep"] = rep  # the router fills rep.external
                _check_page(context, base_url, root, f, timeout_s, rep, layout=layout,
                            strict_math=strict_math)
                rep.external = sorted(set(rep.external))
                report.pages.append(rep)
                if progress:
                    print(f"{'ok  ' if rep.ok else 'FAIL'} {rep.page} ({rep.seconds:.1f} s)",
                          flush=True)
            context.close()
    finally:
        browser.close()
        pw.stop()
    report.seconds = time.perf_counter() - t0
    return report


def main(argv: list | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python tools/browsercheck.py",
                                 description="Open every page of a built site in headless "
                                             "Chromium: JS errors, math, images, internal links, "
                                             "widgets, requests outside the site, and the book's "
                                             "layout rules.")
    ap.add_argument("html_dir", help="built site, e.g. _build/html")
    ap.add_argument("--chromium", default=os.environ.get("CHROMIUM", "/usr/bin/chromium"))
    ap.add_argument("--timeout", type=float, default=30.0, help="per page, s")
    ap.add_argument("--allow-external", action="store_true",
                    help="list requests to hosts other than the local server as notes "
                         "(default: each one is a failure)")
    ap.add_argument("--strict-external", action="store_true",
                    help=argparse.SUPPRESS)  # the default now; kept for old command lines
    ap.add_argument("--no-layout", action="store_true",
                    help="skip the layout rules (long or glue code cells, wide equations and "
                         "tables, collapsed lists, uncaptioned images, unresolved references)")
    ap.add_argument("--strict-math", action="store_true",
                    help="fail a display equation wider than its column even when it scrolls "
                         "(by default such equations are only counted, as 'wide math')")
    ap.add_argument("-v", "--verbose", action="store_true", help="one line per page")
    args = ap.parse_args(argv)
    try:
        rep = check_site(args.html_dir, chromium=args.chromium, timeout_s=args.timeout,
                         strict_external=not args.allow_external, progress=args.verbose,
                         layout=not args.no_layout, strict_math=args.strict_math)
    except (FileNotFoundError, ImportError) as exc:
        print(f"browser check: {exc}", file=sys.stderr)
        return 2
    print(rep.summary())
    table = rep.counts_table()
    if table:
        print("\nper-page counts (layout rules, at 1280x900):\n" + table)
    return 0 if rep.ok else 1


if __name__ == "__main__":
    sys.exit(main())
